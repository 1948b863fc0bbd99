// Options and helpers shared by the analyses of one design (cmd_analysis.cpp) and `isd sweep`
// (cmd_sweep.cpp).
#pragma once

#include "isd/sim/analysis.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace isd::cli {

/// Largest --points of freq and sweep (docs/cli.md): each point is a full analysis and a row of
/// output; a typo like 1e9 must be a usage error, not a run that ends out of memory.
constexpr int kMaxPoints = 100000;
void check_points(int points);

/// Simulation options shared by rms, simulate and sweep.
struct SimArgs {
  std::optional<double> duration, dt, transient;
  std::uint64_t seed = 1;
  std::string integrator = "auto";
  std::optional<double> rtol;
};
void add_sim_options(CLI::App& sub, SimArgs& s, bool duration_required);
sim::SimOptions sim_options(const SimArgs& s);

/// --integrator rk4|cvode|auto and --rtol (rms, simulate, sweep, optimize).
void add_integrator_options(CLI::App& sub, std::string& integrator, std::optional<double>& rtol);
/// Sets o.integrator and o.rtol from the options; UsageError when they are not valid.
void set_integrator(sim::SimOptions& o, const std::string& integrator, const std::optional<double>& rtol);

/// Exit status and stderr message for an analysis that did not produce numbers.
int report_status(sim::Status st, const std::string& what, const std::string& msg);

}  // namespace isd::cli
