// Ceres refinement of a GA optimum: bounded least squares whose squared residuals sum to J's smooth
// part, with the "not worse than passive" rule as a softplus barrier.
#include "isd/optim/optimize.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace isd::optim {

namespace {

// The refinement keeps u ≥ kMargin: many lower bounds are exactly 0 (k1 = 0 leaves the body
// unsupported, b = 0 makes the series branch singular), the smooth part of J often improves towards
// them, and a central difference there would step onto the singular point and fail the Jacobian.
constexpr double kMargin = 1e-6;

// softplus(z) = log(1 + e^z), evaluated without overflow.
double softplus(double z) { return z > 30.0 ? z : std::log1p(std::exp(z)); }

// Residuals in normalised variables u ∈ [0, 1]^n (x = lo + u·(hi − lo)), so that one step size
// suits k1 (N/m, ~1e4) and b (kg, ~1e2) alike:
//   r0 = √(w1·w1)·√r_BA, r1 = √(w1·w2)·√r_SWS, r2 = √w2·√r_DTL        Σ r0..2² = w1·J1 + w2·J2
//   r3+k = √μ·τ·softplus((ratio_k − 1)/τ)                              ≈ 0 inside, grows past 1
//   r6 = √(constraint penalty)                                          when constraints are on
// Returns false (Ceres backs off) for an infeasible point.
struct Residuals {
  const Scorer* scorer;
  RefineOptions options;
  int n_residuals;

  std::vector<double> to_x(const double* u) const {
    const auto& vars = scorer->problem().variables;
    std::vector<double> x(vars.size());
    for (size_t i = 0; i < vars.size(); ++i) {
      // Central differences step just outside the box at a bound: evaluate the projected point.
      const double ui = std::clamp(u[i], kMargin, 1.0);
      x[i] = vars[i].lo + ui * (vars[i].hi - vars[i].lo);
    }
    return x;
  }

  bool operator()(double const* const* params, double* r) const {
    const Score s = scorer->score(to_x(params[0]));
    if (!s.feasible()) return false;
    const Weights& w = scorer->problem().weights;
    r[0] = std::sqrt(w.w1 * w.w1 * s.ratios[0]);
    r[1] = std::sqrt(w.w1 * w.w2 * s.ratios[1]);
    r[2] = std::sqrt(w.w2 * s.ratios[2]);
    const double tau = options.barrier_width;
    for (int k = 0; k < 3; ++k)
      r[3 + k] = std::sqrt(options.barrier_weight) * tau * softplus((s.ratios[static_cast<size_t>(k)] - 1.0) / tau);
    if (n_residuals > 6) r[6] = std::sqrt(s.constraint_penalty);
    for (int k = 0; k < n_residuals; ++k)
      if (!std::isfinite(r[k])) return false;
    return true;
  }
};

}  // namespace

RefineReport refine(const DesignProblem& problem, OptimizeResult& result, const RefineOptions& o) {
  if (!(o.barrier_width > 0) || !(o.barrier_weight >= 0) || !(o.relative_step > 0))
    throw std::invalid_argument("refine: barrier width, barrier weight and step must be positive");
  const Scorer scorer(problem);
  const auto& vars = problem.variables;
  const size_t n = vars.size();
  if (result.best_x.size() != n) throw std::invalid_argument("refine: result does not belong to this problem");

  RefineReport rep;
  rep.ran = true;
  const Score start = scorer.score(result.best_x);
  rep.initial_J = start.J;
  rep.final_J = start.J;

  std::vector<double> u(n);
  for (size_t i = 0; i < n; ++i) {
    const double range = vars[i].hi - vars[i].lo;
    u[i] = range > 0 ? std::clamp((result.best_x[i] - vars[i].lo) / range, kMargin, 1.0) : kMargin;
  }

  const int n_res = problem.constraints.any() ? 7 : 6;
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = o.relative_step;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<Residuals, ceres::CENTRAL>(
      new Residuals{&scorer, o, n_res}, ceres::TAKE_OWNERSHIP, nd);
  cost->AddParameterBlock(static_cast<int>(n));
  cost->SetNumResiduals(n_res);

  ceres::Problem cp;
  cp.AddResidualBlock(cost, nullptr, u.data());
  for (size_t i = 0; i < n; ++i) {
    cp.SetParameterLowerBound(u.data(), static_cast<int>(i), kMargin);
    cp.SetParameterUpperBound(u.data(), static_cast<int>(i), 1.0);
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.max_solver_time_in_seconds = o.max_solver_time_s;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  {
    // Ceres reports a failed evaluation through glog at ERROR level as well as in the summary; the
    // summary's message goes into our report, so keep the duplicate off the user's stderr.
    const int saved = FLAGS_minloglevel;
    FLAGS_minloglevel = google::GLOG_FATAL;
    ceres::Solve(so, &cp, &summary);
    FLAGS_minloglevel = saved;
  }

  rep.initial_cost = summary.initial_cost;
  rep.final_cost = summary.final_cost;
  rep.iterations = static_cast<int>(summary.iterations.size() > 0 ? summary.iterations.size() - 1 : 0);
  rep.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " + summary.message;

  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = vars[i].lo + std::clamp(u[i], kMargin, 1.0) * (vars[i].hi - vars[i].lo);
  const Score end = scorer.score(x);
  // Keep the refined point only if the true J (with the hard penalty) did not get worse: the
  // barrier is a smooth stand-in and must not trade a penalty for a smaller smooth part.
  if (end.feasible() && end.J <= start.J && summary.IsSolutionUsable()) {
    rep.accepted = true;
    rep.final_J = end.J;
    result.best_x = x;
    result.best.clear();
    for (size_t i = 0; i < n; ++i) result.best[vars[i].name] = x[i];
    result.best_params = scorer.params(x);
    result.J = end.J;
    result.objective = end.parts;
    result.rms = end.rms;
    result.ci95 = end.ci95;
    result.decrease_percent.clear();
    for (size_t k = 0; k < end.rms.size(); ++k)
      result.decrease_percent.push_back(100.0 * (1.0 - end.rms[k] / scorer.baseline_rms()[k]));
    result.bounds = bound_report(vars, x);
  }
  result.refine = rep;
  return rep;
}

}  // namespace isd::optim
