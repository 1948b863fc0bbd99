// Shared plumbing of the `isd` subcommands: options every subcommand takes, loading a network with
// --set applied, the road from its options, exit statuses, and output helpers.
#pragma once

#include "isd/codegen/loader.h"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"
#include "isd/sim/signals.h"
#include "isd/support/progress.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::cli {

/// Exit statuses of the contract.
enum Exit : int { kOk = 0, kFailure = 1, kBadInput = 2 };

/// Bad usage or bad input: exit status 2. The message is printed as "isd: error: MESSAGE", or as
/// is when it already carries a FILE:LINE:COL prefix.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The options of the contract that every network subcommand takes.
struct CommonOptions {
  std::string network;
  std::vector<std::string> sets;
  std::optional<std::string> road_class;
  std::optional<double> speed, g0, f0, intensity_scale;
  std::optional<double> kappa;      ///< --kappa: the white-velocity road of the H2 literature
  std::vector<std::string> fills;   ///< --fill SLOT=FILE
  std::vector<std::string> inputs;  ///< --input "NAME NODE QUANTITY KIND …" (docs/inputs.md)
  bool json = false;
};

/// The UsageError for a parameter name the network does not have: "OPTION: network 'NET' has no
/// parameter 'NAME' (did you mean 'N'?)", or the list of its parameters when none is near.
[[noreturn]] void no_such_parameter(const std::string& option, const std::string& network, const std::string& name,
                                    const std::vector<std::string>& params);
std::vector<std::string> param_names(const synth::Network& n);

/// --fill SLOT=FILE texts as (slot, file) pairs; a malformed one is a UsageError.
std::vector<std::pair<std::string, std::string>> fill_pairs(const std::vector<std::string>& fills);

/// For subcommands that use only the shipped paper networks (calibrate, reproduce): --fill there is a
/// UsageError naming the subcommand (those networks have no slots).
void reject_fills(const CommonOptions& o, const std::string& subcommand);

/// For subcommands the road does not affect (derive, modes): the contract lets every subcommand take
/// the road options, so they are accepted, and a message on stderr says they change nothing.
void note_ignored_road_options(const CommonOptions& o, const std::string& subcommand);

/// Parses the network file at `path` and fills its slots (--fill): what `isd derive` and
/// `isd codegen` start from. Throws synth::Error / UsageError.
synth::Network parse_filled(const std::string& path, const std::vector<std::string>& fills);

/// Registers the network argument and the common options on a subcommand.
void add_common_options(CLI::App& sub, CommonOptions& o, bool with_network = true);

/// Every seed option takes 0 … 2^32 − 1: the GA's seeds (pagmo) are 32-bit `unsigned`, and one range
/// for all subcommands means a seed that works for one works for all. Anything else is a usage error.
constexpr unsigned long long kMaxSeed = 4294967295ULL;
/// Checks the text of a --seed before CLI11 converts it (a conversion alone would wrap "-1").
CLI::Validator seed_validator();
template <class T>
CLI::Option* add_seed_option(CLI::App& sub, T& seed, const std::string& help) {
  static_assert(sizeof(T) >= 4, "a seed variable must hold 32 bits");
  return sub.add_option("--seed", seed, help)->type_name("N")->check(seed_validator());
}

/// The GA's sizes, checked on their text before anything is allocated: --population 1 … 100000
/// and --generations 1 … 1000000 (a larger population is a memory error, not a search). Anything
/// else is a usage error naming the option and its range.
inline constexpr unsigned kMaxPopulation = 100000, kMaxGenerations = 1000000;
void add_ga_size_options(CLI::App& sub, std::optional<unsigned>& population, std::optional<unsigned>& generations,
                         const std::string& population_help, const std::string& generations_help);

/// The road of the common options (contract defaults where unset). Throws UsageError.
sim::RoadSpec road_from(const CommonOptions& o);

/// The network file for a path or shipped name; throws UsageError when there is none.
std::string resolve(const std::string& network);

/// The RMS method named by --method; an unknown name is a UsageError.
sim::RmsMethod rms_method(const std::string& name);

/// A loaded network with its parameter vector after --set.
struct Loaded {
  codegen::LoadedNetwork net;
  std::vector<double> params;
};

/// Loads (and if needed compiles) the network with its slots filled (--fill), applies --set NAME=VALUE, checks physical
/// sanity (positive masses, non-negative element coefficients) and warns on stderr about values outside a parameter's
/// optimisation bounds. Throws UsageError for bad input.
Loaded load(const std::string& network, const std::vector<std::string>& sets,
            const std::vector<std::string>& fills = {}, const std::vector<std::string>& inputs = {});
/// load() with the network, --set, --fill and --input of `o`.
Loaded load(const CommonOptions& o);
/// load() for an answer that needs only the linearisation (covariance RMS, linear frequency
/// responses and PSDs, modes, H∞, the state-space matrices): a network without a current built-in
/// table is interpreted instead of compiled (codegen::LoadOptions::interpret, docs/codegen.md), so
/// no compiler runs. Its model has no fused road kernels: time simulation uses load().
Loaded load_linear(const std::string& network, const std::vector<std::string>& sets,
                   const std::vector<std::string>& fills = {}, const std::vector<std::string>& inputs = {});
Loaded load_linear(const CommonOptions& o);

/// The road of the options with, for a network with signal inputs (`input` statements or --input),
/// every input as numbers at l.params and the road's speed (RoadSpec::signals, isd/sim/signals.h).
/// Throws UsageError (a table in distance at speed 0, …) or synth::Error.
sim::RoadSpec road_from(const CommonOptions& o, const Loaded& l);
/// For the subcommands that do not take signal inputs yet: a UsageError naming the subcommand when
/// `net` has some (an `input` statement or --input), so that no number is computed without them.
void refuse_signal_inputs(const synth::Network& net, const std::string& subcommand);
/// The signals of l's inputs at parameters p and the road's speed (null without signal inputs).
std::shared_ptr<const sim::InputSet> input_signals(const synth::Network& net, const std::vector<double>& p,
                                                   const sim::RoadSpec& road);

/// Applies --set assignments to a parameter vector of `net` (used for --baseline-set too).
/// NAME and VALUE of a --set NAME=VALUE, blanks around either trimmed ("k1 = 3000" works); a
/// missing name or value is a UsageError.
std::pair<std::string, std::string> split_set(const std::string& s);

void apply_sets(const codegen::LoadedNetwork& net, const std::vector<std::string>& sets, std::vector<double>& params);
void apply_sets(const synth::Network& net, const std::vector<std::string>& sets, std::vector<double>& params);

/// The shortest decimal that reads back as v, as an exact rational (0.1 → 1/10): parameter values
/// are doubles, the exact positive-real test wants rationals, and a value a user wrote as 0.1 means
/// 1/10.
GiNaC::ex exact_decimal(double v);

/// After a parse error: "unknown subcommand 'rsm': did you mean 'rms'?" or "unknown option
/// '--metod' of 'isd rms': did you mean '--method'?" when argv has such a word, else "".
std::string did_you_mean(const CLI::App& app, int argc, const char* const* argv);

/// A finite number given on the command line (strtod, whole text); `what` names the option in the
/// UsageError otherwise.
double number_option(const std::string& text, const std::string& what);

/// A status message on stderr ("isd: …").
void message(const std::string& text);
void warning(const std::string& text);

/// While alive, a simulation on this thread that runs longer than about two seconds says on stderr
/// how far it is, at most once a second ("isd: simulating 'passive', 100 s: 40 %"), and at its end
/// how long it took. A shorter run prints nothing (isd/support/progress.h).
class SimulationProgress {
 public:
  SimulationProgress(const std::string& network, double simulated_seconds);
  ~SimulationProgress();
  SimulationProgress(const SimulationProgress&) = delete;
  SimulationProgress& operator=(const SimulationProgress&) = delete;

 private:
  std::string what_;
  support::ProgressThrottle throttle_;
  support::ProgressScope scope_;
};

/// Prints JSON on stdout (2-space indent, newline). Non-finite numbers become null.
void print_json(const nlohmann::ordered_json& j);

/// Writes `text` to `path` through isd::support::write_file (mkstemp beside it, fsync, rename; an
/// existing target must be a regular file). Throws on failure.
void write_file_atomic(const std::string& path, const std::string& text);

/// JSON value of a double: null when not finite.
nlohmann::ordered_json number(double v);

/// Formats a double compactly for human-readable tables.
std::string fmt(double v, int significant = 6);

}  // namespace isd::cli
