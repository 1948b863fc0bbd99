// isd/optim/optimize.h — the seed paper's suspension design optimisation (docs/optimization.md).
//
// A design problem is a compiled model, a base parameter vector, the design variables (indices into
// that vector, with box bounds), a road, an RMS method, and objectives and constraints written in the
// expression language (expression.h; `objective NAME = EXPR`, `constraint EXPR <= EXPR` in network
// files). J is the first objective plus Weights::penalty (100) when any constraint is violated — the
// paper's rule. When a problem states no objectives, the paper's own problem is used:
//
//   J = 0.6·(0.6·rms(BA)/baseline(BA) + 0.4·rms(SWS)/baseline(SWS)) + 0.4·rms(DTL)/baseline(DTL)
//   subject to rms(OUT) <= baseline(OUT) for BA, SWS and DTL  (the paper's "no worse than passive")
//
// A design the model refuses, whose linearisation is unstable, or whose simulation diverges is never
// a NaN: it gets a finite infeasibility score ≥ 1000 (see kInfeasibleScore) and is counted.
//
// Algorithms: `paper-ga` = pagmo2 sga (population 60, 20 generations, crossover 0.8, mutation 0.2) on
// J; `nsga2` = pagmo2 nsga2 on the objectives (each plus the constraint penalty; with one objective,
// on the three ratios of the paper's outputs); either may be followed by `refine` (an augmented
// Lagrangian over Ceres bounded least squares, exact derivatives where available).
// Populations are scored in parallel with a deterministic split: results are bit-identical for any
// thread count.
#pragma once

#include "isd/model.hpp"
#include "isd/optim/expression.h"
#include "isd/optim/time_domain.h"
#include "isd/sim/analysis.h"
#include "isd/sim/hinf.h"
#include "isd/sim/road.h"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace isd::optim {

/// Scores of inadmissible / unstable / diverged / unsupported designs: kInfeasibleScore + a small
/// status-specific offset (so the GA still prefers "diverged" to "inadmissible"). Always finite.
inline constexpr double kInfeasibleScore = 1000.0;

/// The paper's weights and penalty.
struct Weights {
  double w1 = 0.6;         ///< comfort weight (appears twice, see the header comment)
  double w2 = 0.4;         ///< road-holding weight
  double penalty = 100.0;  ///< added when any RMS ratio exceeds 1
};

/// J and its parts for one design.
struct Objective {
  double J = 0.0;        ///< w1·J1 + w2·J2 + penalty
  double J1 = 0.0;       ///< w1·r_BA + w2·r_SWS
  double J2 = 0.0;       ///< r_DTL
  double penalty = 0.0;  ///< 0 or Weights::penalty
  bool worse_than_passive = false;
};

/// J from RMS values (BA, SWS, DTL) and the passive RMS in the same order. Throws
/// std::invalid_argument unless both have 3 positive finite entries (passive) / 3 entries (rms).
Objective paper_objective(const std::vector<double>& rms, const std::vector<double>& passive_rms,
                          const Weights& weights = {});
/// The same from the three ratios r = rms/passive.
Objective paper_objective_from_ratios(double r_ba, double r_sws, double r_dtl, const Weights& weights = {});

/// One design variable: an index into the model's parameter vector and its box bounds.
struct DesignVariable {
  std::string name;
  int index = -1;
  double lo = 0.0;
  double hi = 0.0;
};

/// The variables the model's `param … [LO, HI]` lines declare (param_lo/param_hi not NaN), in order.
std::vector<DesignVariable> variables_from_model_bounds(const Model& model);
/// A variable by parameter name; throws std::invalid_argument for an unknown name or lo > hi.
DesignVariable make_variable(const Model& model, const std::string& name, double lo, double hi);

/// Engineering constraints, all off by default (the paper has none): shorthands that the Scorer turns
/// into ProblemConstraints of the expression language (`m1*9.81/k1 <= M`, `sqrt(k1/m1)/(2*pi) >= HZ`,
/// `3*rms(SWS) <= M`), handled like every other constraint.
struct Constraints {
  std::optional<double> max_static_deflection_m;  ///< m1·g/k1 ≤ limit (parameters named m1, k1)
  std::optional<double> min_body_frequency_hz;    ///< √(k1/m1)/(2π) ≥ limit
  std::optional<double> max_working_space_m;      ///< 3·SWS_rms ≤ limit
  double gravity_m_per_s2 = 9.81;
  bool any() const { return max_static_deflection_m || min_body_frequency_hz || max_working_space_m; }
};

/// Everything needed to score a design.
struct DesignProblem {
  Model model;
  std::vector<double> base_params;        ///< full parameter vector; design variables overwrite entries
  std::vector<DesignVariable> variables;  ///< at least one
  sim::RoadSpec road;
  sim::RmsMethod method = sim::RmsMethod::Covariance;
  sim::SimOptions sim;  ///< simulation: every candidate uses sim.seed (common random numbers)
  sim::EqlOptions eql;
  /// The baseline ("passive") RMS, BA SWS DTL. If unset, computed from baseline_model/baseline_params
  /// under the same road and method (the CLI passes the passive network with its defaults).
  std::optional<std::vector<double>> baseline_rms;
  Model baseline_model;
  std::vector<double> baseline_params;
  std::vector<std::string> outputs{"BA", "SWS", "DTL"};  ///< outputs reported (and, for the paper's J, scored)
  Weights weights;
  Constraints constraints;
  /// The problem as data (expression.h). Empty: the paper's J on `outputs` (paper_objectives()) with its
  /// "no worse than the baseline" rule as the constraints rms(OUT) <= baseline(OUT) (paper_constraints()).
  /// ExprRef::Baseline indices go into Scorer::baseline_values(): the baseline model's outputs when
  /// baseline_model is given, else baseline_rms in `outputs` order.
  std::vector<ProblemObjective> objectives;
  std::vector<ProblemConstraint> problem_constraints;
  /// The run of peak(), vdv() and mean_square() (time_domain.h): used only when an expression has one.
  TimeDomainOptions time_domain;
};

/// The paper's J written in the expression language, on outputs BA, SWS, DTL of `model` and baseline
/// slots base_idx (into Scorer::baseline_values()).
ProblemObjective paper_objective_expr(const Model& model, const std::vector<std::string>& outputs,
                                      const std::vector<int>& base_idx, const Weights& w = {});
/// rms(OUT) <= baseline(OUT) for each of the outputs.
std::vector<ProblemConstraint> paper_constraints(const Model& model, const std::vector<std::string>& outputs,
                                                 const std::vector<int>& base_idx);

/// The score of one candidate.
struct Score {
  double J = 0.0;                   ///< objective (finite always); ≥ kInfeasibleScore when infeasible
  Objective parts;                  ///< the paper's J parts (feasible designs only)
  std::vector<double> ratios;       ///< r_BA, r_SWS, r_DTL (feasible designs only)
  std::vector<double> rms;          ///< the 3 scored RMS values (feasible designs only)
  std::vector<double> ci95;         ///< simulation only
  double constraint_penalty = 0.0;  ///< Weights::penalty when a constraint is violated, else 0
  std::vector<double> objectives;   ///< each objective's value (feasible designs only)
  std::vector<double> constraint_value, constraint_bound;  ///< LHS and RHS of each constraint
  std::vector<bool> satisfied;                             ///< per constraint
  bool constraints_satisfied = true;
  std::vector<double> all_rms;  ///< every model output (feasible designs only)
  /// [input][output]: each input's share of every output's variance (sim::RmsResult::input_variance;
  /// covariance of a several-input model, feasible designs only)
  std::vector<std::vector<double>> input_variance;
  /// The H∞ norms the expressions use (hinf(OUT[, IN])): per input channel (−1: the only input),
  /// every output's norm (sim::hinf; feasible designs only)
  std::vector<std::pair<int, std::vector<double>>> hinf;
  /// score_gradient_all only: d_hinf[j][k·n + i] = ∂hinf[j]_k/∂x_i (sim::hinf_gradient)
  std::vector<std::vector<double>> d_hinf;
  /// The time-domain measures, when an expression uses one (time_domain.h): peak, vdv, mean_square,
  /// each per model output (feasible designs only)
  std::vector<std::vector<double>> time_domain;
  sim::Status status = sim::Status::Ok;
  std::string message;  ///< why, when infeasible
  std::string reason;   ///< the analysis's named reason (e.g. "step-too-large"), if any
  bool feasible() const { return status == sim::Status::Ok; }
};

/// Scores candidates of one DesignProblem. Construction validates the problem and computes the
/// baseline RMS (throws std::invalid_argument / std::runtime_error with a clear message); scoring
/// never throws for a bad design and never returns NaN.
class Scorer {
 public:
  explicit Scorer(DesignProblem problem);
  const DesignProblem& problem() const { return problem_; }
  const std::vector<double>& baseline_rms() const { return baseline_; }
  /// What ExprRef::Baseline indexes (see DesignProblem::objectives).
  const std::vector<double>& baseline_values() const { return baseline_values_; }
  /// The objectives and constraints actually solved (the paper's when the problem states none, plus
  /// the engineering shorthands).
  const std::vector<ProblemObjective>& objectives() const { return objectives_; }
  const std::vector<ProblemConstraint>& constraints() const { return constraints_; }
  /// The run of peak(), vdv() and mean_square() (null when the problem has none of them).
  const TimeDomainPlan* time_domain_plan() const { return td_plan_.get(); }
  /// Full parameter vector for design-variable values x (size = variables.size()).
  std::vector<double> params(const std::vector<double>& x) const;
  Score score(const std::vector<double>& x) const;
  /// Whether score_gradient() gives exact derivatives for this problem: the covariance method on a
  /// model with linear_p (ABI 3), and no rms() of a several-input model (hinf() is exact on any).
  /// Otherwise the reason, in `why` if given.
  bool has_exact_gradient(std::string* why = nullptr) const;
  /// score(x) (the same Score, bit for bit) and d_rms[k·n + i] = ∂rms_k/∂x_i of the three scored
  /// outputs by the design variables (3 × n, row-major) from sim::rms_covariance_gradient. d_rms is
  /// empty when the design is infeasible or has_exact_gradient() is false (then the Score says why).
  Score score_gradient(const std::vector<double>& x, std::vector<double>& d_rms) const;
  /// The same with d_all[k·n + i] = ∂rms_k/∂x_i for EVERY model output k (n_outputs × n).
  Score score_gradient_all(const std::vector<double>& x, std::vector<double>& d_all) const;
  /// ∂e/∂x_i (n entries) of an expression at a feasible design, by the chain rule through rms():
  /// Σ_slots ∂e/∂slot · ∂slot/∂x_i with d_all from score_gradient_all.
  std::vector<double> expr_gradient(const CompiledExpr& e, const std::vector<double>& x, const Score& s,
                                    const std::vector<double>& d_all) const;
  /// Scores many candidates on `threads` threads (0 = hardware concurrency). Work is split in
  /// fixed chunks independent of `threads` and every result lands in its own slot, so the output is
  /// bit-identical for any thread count. With the simulation method each chunk goes through
  /// sim::rms_simulation_batch on the common road realisation.
  std::vector<Score> score_all(const std::vector<std::vector<double>>& xs, unsigned threads) const;

 private:
  /// With `hg` (one per hinf_channels_) the norms and their derivatives come from there; without,
  /// finish computes the norms.
  Score finish(const std::vector<double>& x, const sim::RmsResult& r,
               const std::vector<sim::HinfGradient>* hg = nullptr) const;
  std::vector<int> hinf_channels_;  ///< the input channels of the hinf() slots (−1: the only input)
  /// The run of the time-domain slots (null when no expression has peak(), vdv() or mean_square()).
  std::shared_ptr<const TimeDomainPlan> td_plan_;
  /// No rms() slot and no stochastic input: the RMS analysis is not run (it has nothing to see).
  bool skip_rms_ = false;
  DesignProblem problem_;
  std::vector<int> out_idx_;
  std::vector<double> baseline_;
  std::vector<double> baseline_values_;
  std::vector<ProblemObjective> objectives_;
  std::vector<ProblemConstraint> constraints_;
  bool splits_inputs_ = false;  ///< some expression has rms(OUT, IN, ...)
  bool uses_rms_ = false;       ///< some expression has rms(...)
  bool paper_ = false;          // the paper's J (objectives not stated)
};

/// What the GA reports after each generation (the CLI prints it on stderr).
struct Progress {
  unsigned generation = 0;        ///< 0 = initial population
  std::uint64_t evaluations = 0;  ///< candidate scorings so far
  double best_J = 0.0;            ///< best J so far (NSGA-II: best paper J in the population)
};
using ProgressCallback = std::function<void(const Progress&)>;

/// The paper's GA through pagmo2 `sga`. Mapping of the paper's settings (MATLAB-style GA):
/// crossover probability 0.8 → sga `cr` = 0.8 with "sbx" crossover (each selected pair is crossed
/// with probability cr); mutation probability 0.2 → sga `m` = 0.2, which pagmo applies PER GENE
/// (polynomial mutation), so with 3 genes a child is mutated somewhere with probability 1 − 0.8³ ≈ 0.49.
/// Set per_individual_mutation = true to use m = 1 − (1 − 0.2)^(1/n) instead (child-level 0.2).
struct GaOptions {
  unsigned population = 60;
  unsigned generations = 20;
  double crossover_probability = 0.8;
  double mutation_probability = 0.2;
  bool per_individual_mutation = false;
  double eta_c = 10.0;  ///< sbx distribution index
  double eta_m = 20.0;  ///< polynomial-mutation distribution index
  unsigned tournament_size = 2;
  unsigned seed = 1;
  unsigned threads = 0;  ///< 0 = std::thread::hardware_concurrency()
  ProgressCallback progress;
};

/// NSGA-II through pagmo2 `nsga2` on the three ratios (plus constraint penalties).
struct Nsga2Options {
  unsigned population = 60;  ///< must be a multiple of 4 and ≥ 8 (pagmo)
  unsigned generations = 20;
  double crossover_probability = 0.9;
  double eta_c = 15.0;
  double mutation_probability = -1.0;  ///< per gene; < 0 means 1/n
  double eta_m = 20.0;
  unsigned seed = 1;
  unsigned threads = 0;
  ProgressCallback progress;
};

/// Ceres refinement options.
struct RefineOptions {
  int max_iterations = 100;
  double max_solver_time_s = 10.0;
  int outer_iterations = 30;           ///< augmented-Lagrangian multiplier updates at most
  double constraint_tolerance = 1e-9;  ///< relative: |g|/scale at which a constraint counts as met
  double penalty_start = 10.0;         ///< initial augmented-Lagrangian penalty μ (on scaled constraints)
  double relative_step = 1e-5;         ///< central-difference step in normalised variables (u ∈ [0, 1])
  /// Use the exact Jacobian (Lyapunov sensitivity) where the problem allows it: covariance method,
  /// a model with linear_p. false: central differences always.
  bool exact_derivatives = true;
};

/// Where an optimum lies against its bounds.
struct BoundReport {
  std::string name;
  double value = 0.0, lo = 0.0, hi = 0.0;
  double position = 0.0;  ///< (value − lo)/(hi − lo)
  std::string note;       ///< e.g. "k1 at 0.3 % of its range above the lower bound", "interior"
};

/// What the refinement did.
struct RefineReport {
  bool ran = false;
  bool accepted = false;      ///< refined point kept (its true J did not increase)
  double initial_cost = 0.0;  ///< Ceres cost ½Σr² at the start
  double final_cost = 0.0;
  double initial_J = 0.0;
  double final_J = 0.0;        ///< true J (with penalty) of the returned point
  int outer_iterations = 0;    ///< augmented-Lagrangian multiplier updates
  double max_violation = 0.0;  ///< largest relative constraint violation at the end (0 = all met)
  int iterations = 0;
  std::string termination;  ///< Ceres termination type and message
  /// "exact (Lyapunov sensitivity)" or "numeric (central differences): WHY"
  std::string derivatives = "numeric (central differences)";
  bool exact = false;  ///< which of the two was used
  /// The local solve reached its tolerances: Ceres ended with CONVERGENCE (not the iteration or time
  /// limit, not a failed evaluation) and every constraint is met to RefineOptions::constraint_tolerance.
  bool converged = false;
  std::uint64_t rms_evaluations = 0;       ///< RMS analyses run (each finite-difference point counts)
  std::uint64_t jacobian_evaluations = 0;  ///< Jacobians Ceres asked for
  /// refine_multistart only: the starts refined (the best members of the GA's distinct basins) and
  /// the J each reached, in order (the first is the GA's best); the final solve is from the best.
  std::vector<std::vector<double>> start_x;
  std::vector<double> start_J;
  /// refine_multistart only: the final local solve (bounded Newton) ended because no descent was
  /// left at the precision of f (its predicted decrease below polish_tolerance·|f|), not at its
  /// iteration limit. Part of `converged`.
  std::string final_solve;
};

/// One member of a Pareto front.
struct ParetoPoint {
  std::map<std::string, double> params;  ///< design variables
  std::vector<double> x;                 ///< design-variable values in DesignProblem::variables order
  std::vector<double> rms;               ///< BA, SWS, DTL
  std::vector<double> ratios;            ///< rms / passive
  double J = 0.0;                        ///< J (first objective + penalty) of this design
  std::vector<double> objectives;        ///< each objective of the problem
  /// Status ok and every constraint satisfied (the paper's "no worse than the baseline" included).
  /// A front holds infeasible members only when the final population has no feasible one.
  bool feasible = true;
  std::string reason;  ///< why not, when !feasible (see pareto_reason)
};

/// "" for a feasible design, else why not: the status and its message, which outputs are worse than
/// the baseline, or the engineering-constraint penalty. `category` (if given) gets the short key the
/// counts use: sim::to_string(status), "worse than baseline" or "engineering constraint".
std::string pareto_reason(const Score& s, const std::vector<std::string>& outputs, std::string* category = nullptr);

struct OptimizeResult {
  std::string algorithm;               ///< "paper-ga" or "nsga2"
  std::string method;                  ///< sim::to_string(method)
  std::map<std::string, double> best;  ///< design variables of the best design
  std::vector<double> best_x;          ///< the same in variable order
  std::vector<double> best_params;     ///< full parameter vector
  double J = 0.0;
  Objective objective;
  std::vector<std::string> objective_names;  ///< in problem order
  std::vector<double> objectives;            ///< of the best
  std::vector<std::string> constraint_texts;
  std::vector<double> constraint_value, constraint_bound;
  std::vector<bool> constraint_satisfied;
  bool feasible = true;              ///< the best satisfies every constraint
  std::vector<std::string> outputs;  ///< BA SWS DTL
  std::vector<double> rms;           ///< of the best
  std::vector<double> ci95;          ///< simulation only
  std::vector<double> passive_rms;
  std::vector<double> decrease_percent;  ///< 100·(1 − rms/passive) per output
  std::uint64_t evaluations = 0;
  std::uint64_t infeasible = 0;                             ///< scorings that were inadmissible/unstable/diverged
  std::map<std::string, std::uint64_t> infeasible_reasons;  ///< the same by sim::to_string(status)
  unsigned generations = 0;                                 ///< generations actually run
  std::vector<double> history;  ///< best J after each generation (index 0 = initial population)
  bool interrupted = false;
  std::vector<ParetoPoint> pareto;  ///< nsga2: the non-dominated front of the final population
  /// nsga2: members of the final population left off the front because they are infeasible, by
  /// pareto_reason category (the front itself is built from feasible members whenever one exists).
  std::map<std::string, std::uint64_t> pareto_dropped;
  unsigned final_population = 0;  ///< nsga2: size of the population the front was taken from
  RefineReport refine;
  std::vector<BoundReport> bounds;
  /// Every design the GA or NSGA-II scored, in scoring order (deterministic), with its J: where
  /// refine_multistart() picks its starts. Not part of the JSON.
  std::vector<std::vector<double>> archive_x;
  std::vector<double> archive_J;
  /// The run of peak(), vdv() and mean_square() when the problem has them (time_domain.h), else 0 and "".
  double time_domain_duration_s = 0.0, time_domain_dt_s = 0.0;
  std::string time_domain_how;
};

/// Thrown by the optimisers when no scored design was admissible (every one inadmissible, unstable,
/// diverged…): there is no design to report. what() is "no admissible design was found: " followed
/// by the number of evaluations and the count of each reason.
class NoAdmissibleDesign : public std::runtime_error {
 public:
  NoAdmissibleDesign(std::uint64_t evaluations, const std::map<std::string, std::uint64_t>& reasons);
};

/// Fill result's best design, J, objectives, constraints, RMS and bounds from a score of x.
void fill_result_from_score(OptimizeResult& result, const Scorer& scorer, const std::vector<double>& x, const Score& s);

/// The paper's GA. Throws std::invalid_argument for bad options; returns best-so-far with
/// interrupted = true if request_stop() was called.
OptimizeResult optimize_paper_ga(const DesignProblem& problem, const GaOptions& options = {});
/// NSGA-II; best/J is the front member with the lowest paper J.
OptimizeResult optimize_nsga2(const DesignProblem& problem, const Nsga2Options& options = {});
/// Refines result.best_x: minimises the first objective subject to the constraints by an augmented
/// Lagrangian whose inner problems Ceres solves (bounded least squares; the variables' bounds are
/// Ceres bounds). Updates result (best, J, rms, objectives, constraints, bounds, refine) only when
/// the refined point satisfies every constraint and its true J does not increase. Returns
/// result.refine. Derivatives are exact (Lyapunov sensitivity, sim::rms_covariance_gradient, through
/// each expression's derivative programs) for the covariance method on a model with linear_p, central
/// differences otherwise (RefineReport::derivatives says which and why). Variables that end on a bound
/// with the gradient pointing outwards are held there and the solve repeated (an active set).
RefineReport refine(const DesignProblem& problem, OptimizeResult& result, const RefineOptions& options = {});

/// The multi-start refinement of `isd optimize` (docs/optimization.md, "Multi-start refinement").
struct MultiStartOptions {
  /// Starts to refine: 0 = by problem size, min(8, 2 + number of variables).
  unsigned starts = 0;
  /// Two archived designs closer than this (root-mean-square distance in the variables normalised
  /// to [0, 1] by their bounds) are taken for the same basin; each start is the best design of its
  /// basin, farther than this from every better start.
  double basin_radius = 0.05;
  /// A constrained problem: refine() (the augmented Lagrangian) with these options from the best
  /// start, between the starts' Newton solves and the final one. Also says whether derivatives are
  /// exact (RefineOptions::exact_derivatives).
  RefineOptions refine;
  int newton_iterations = 40;   ///< per start
  int polish_iterations = 100;  ///< the final solve
  /// A start's solve ends when the Newton step predicts a decrease below newton_tolerance·|f|; the
  /// final solve below polish_tolerance·|f| (the precision of f: ~1e-12 in the parameters' position
  /// squared, so 1e-6 in the parameters of a smooth optimum).
  double newton_tolerance = 1e-10;
  double polish_tolerance = 1e-15;
  /// Step in the normalised variables of the finite differences: Hessians (of the exact or numeric
  /// gradient) and numeric gradients.
  double difference_step = 1e-5;
};

/// The starts refine_multistart() takes from an archive (OptimizeResult::archive_x/archive_J): the
/// designs sorted by J (ties by archive order), each kept when it lies farther than basin_radius
/// from every kept one, the first `count` kept. Deterministic.
std::vector<std::vector<double>> basin_starts(const std::vector<DesignVariable>& vars,
                                              const std::vector<std::vector<double>>& archive_x,
                                              const std::vector<double>& archive_J, size_t count, double radius);

/// Multi-start refinement: from the best designs of the K best distinct basins of result's archive
/// (basin_starts; the GA's best first), a bounded Newton solve each on the first objective inside
/// the admissible region (it stops at a constraint rather than crossing it); with constraints,
/// refine() (augmented Lagrangian) from the best of them; then a final bounded Newton solve from
/// the best to polish_tolerance. Derivatives as refine(): exact where the problem
/// allows, central differences otherwise; the Hessian by differences of that gradient. Updates
/// result like refine() (only when the point meets every constraint and J does not increase).
RefineReport refine_multistart(const DesignProblem& problem, OptimizeResult& result,
                               const MultiStartOptions& options = {});

/// For each design's RMS ratios (or RMS; compare like with like), whether some front member is at
/// least as good in every objective and strictly better in one.
std::vector<bool> dominated_by_front(const std::vector<ParetoPoint>& front,
                                     const std::vector<std::vector<double>>& ratios);
/// a dominates b (minimisation).
bool dominates(const std::vector<double>& a, const std::vector<double>& b);

/// Bound report for values x of the problem's variables.
std::vector<BoundReport> bound_report(const std::vector<DesignVariable>& vars, const std::vector<double>& x);

/// Ask a running optimisation to stop after the current generation. Async-signal-safe (a lock-free
/// std::atomic<bool> store): call it from a SIGINT handler.
void request_stop() noexcept;
/// Clear the flag (each optimisation clears it when it starts).
void clear_stop() noexcept;
bool stop_requested() noexcept;

}  // namespace isd::optim
