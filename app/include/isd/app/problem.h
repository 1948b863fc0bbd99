// isd/app/problem.h — the design problem of `isd optimize`: the network file's objectives,
// constraints and baseline, the command line's --objective/--constraint/--baseline and the
// engineering shorthands, compiled (synth, GiNaC) into the optimiser's plain form (optim).
#pragma once

#include "isd/app/common.h"

#include "isd/optim/optimize.h"

#include <optional>
#include <string>
#include <vector>

namespace isd::cli {

struct ProblemOptions {
  std::vector<std::string> objectives;   ///< --objective (replace the file's)
  std::vector<std::string> constraints;  ///< --constraint (add to the file's)
  std::optional<std::string> baseline;   ///< --baseline NET
  std::vector<std::string> baseline_sets;
  std::optional<double> max_static_deflection, min_body_frequency, max_working_space;
  /// The problem's RMS method is the covariance: the baseline needs only its linearisation and is
  /// loaded with load_linear() (no compile).
  bool linear_baseline = false;
};

/// Fills pb.objectives, pb.problem_constraints, pb.outputs and the baseline (pb.baseline_model and
/// pb.baseline_params) for the loaded network. `baseline_desc` gets a line for the problem block.
/// Throws synth::Error (FILE:LINE:COL, or --objective:1:COL for options) or UsageError.
void build_design_problem(const Loaded& net, const ProblemOptions& o, optim::DesignProblem& pb,
                          std::string& baseline_desc);

/// The statements of a design problem, parsed against the network, with the baseline loaded: what
/// compile_problem() turns into the optimiser's form (once per model for `isd enumerate`).
struct ProblemStatements {
  std::vector<synth::ObjectiveStatement> objectives;
  std::vector<synth::ConstraintStatement> constraints;
  std::optional<Loaded> baseline;
  std::string baseline_desc;  ///< a line for the problem block
};
/// Parses the file's and the options' statements and loads the baseline. Throws as build_design_problem.
ProblemStatements parse_problem(const synth::Network& net, const ProblemOptions& o);
/// Compiles the statements for `model` (any model with the network's parameter and output names):
/// fills pb.objectives, pb.problem_constraints, pb.outputs and the baseline.
void compile_problem(const synth::Network& net, const Model& model, const ProblemStatements& st,
                     optim::DesignProblem& pb);

/// The problem block printed before the optimisation starts (text output).
std::string describe_problem(const optim::DesignProblem& pb, const std::string& baseline_desc,
                             const std::string& algorithm);

}  // namespace isd::cli
