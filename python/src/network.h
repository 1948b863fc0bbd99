// isd.Network: a loaded network with its parameter values, and the analyses on it.
#pragma once

#include "isd/app/common.h"  // app/: Loaded, load(), road_from()

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace isd::python {

/// A folder removed with everything in it when the last network loaded from a string is gone.
struct TempDir {
  std::string path;
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

class Network {
 public:
  /// NET is a path or the name of a shipped network; `sets` {NAME: VALUE}; `fills` {SLOT: FILE}.
  Network(const std::string& net, const pybind11::dict& sets, const pybind11::dict& fills,
          std::shared_ptr<TempDir> temp = {}, std::vector<std::string> inputs = {});

  std::string name() const { return loaded_.net.model.name(); }
  const std::string& source() const { return source_; }
  pybind11::dict params() const;
  std::vector<std::string> states() const { return loaded_.net.model.state_names(); }
  std::vector<std::string> outputs() const { return loaded_.net.model.output_names(); }
  std::vector<std::string> inputs() const;

  pybind11::dict rms(const std::string& method, const pybind11::kwargs& kw) const;
  pybind11::dict freq(const pybind11::object& f_hz, const std::string& method, const pybind11::object& amplitude,
                      const pybind11::kwargs& kw) const;
  pybind11::dict simulate(double duration, double dt, unsigned long long seed, double transient, int decimate,
                          const std::string& integrator, double rtol, const pybind11::kwargs& kw) const;
  pybind11::tuple linear() const;
  /// As `isd hinf --json`: {network, from, linearised, hinf: {OUT: v}, frequency_hz: {OUT: f}, …}.
  pybind11::dict hinf(const pybind11::object& input, double tolerance, const pybind11::kwargs& kw) const;

  /// `isd SUBCOMMAND NET --set … --fill … OPTIONS… --json`: this network as the CLI sees it.
  pybind11::object cli(const std::string& subcommand, const std::vector<std::string>& options) const;

 private:
  std::string source_;
  std::vector<std::string> sets_, fills_;  ///< as --set NAME=VALUE and --fill SLOT=FILE
  std::vector<std::string> inputs_;        ///< as --input "…" (docs/inputs.md)
  /// The road of the keywords with the network's signal inputs at its parameters (isd/sim/signals.h).
  sim::RoadSpec road_for(const cli::CommonOptions& o) const {
    sim::RoadSpec r = cli::road_from(o);
    r.signals = cli::input_signals(loaded_.net.network, loaded_.params, r);
    return r;
  }
  std::shared_ptr<TempDir> temp_;
  /// Loaded for the linear answers (cli::load_linear: interpreted, no compile, unless built in).
  cli::Loaded loaded_;
  /// The compiled model, loaded the first time a simulation asks for it (same parameters).
  mutable std::optional<cli::Loaded> compiled_;
  const cli::Loaded& compiled() const;
};

/// A network from its text: written to a private temporary file (messages name it "<string>" when
/// the text does not parse), then loaded as a file.
Network load_string(const std::string& text, const pybind11::dict& sets, const pybind11::dict& fills);

}  // namespace isd::python
