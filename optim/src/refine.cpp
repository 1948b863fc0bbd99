// Ceres refinement of a GA optimum: bounded least squares whose squared residuals sum to J's smooth
// part, with the "not worse than passive" rule as a softplus barrier.
#include "isd/optim/optimize.h"
#include "isd/optim/refine_cost.h"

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

// softplus(z) = log(1 + e^z), evaluated without overflow; its derivative is the logistic function.
double softplus(double z) { return z > 30.0 ? z : std::log1p(std::exp(z)); }
double logistic(double z) { return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z)); }

constexpr const char* kExact = "exact (Lyapunov sensitivity)";
constexpr const char* kNumeric = "numeric (central differences)";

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
  std::uint64_t* evaluations;  // RMS analyses (Ceres evaluates on one thread)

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
    ++*evaluations;
    return residuals(scorer->score(to_x(params[0])), r);
  }

  bool residuals(const Score& s, double* r) const {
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

// The same residuals with their exact Jacobian, for the covariance method on a model with linear_p
// and no engineering constraints (the constraint penalty jumps by 100 where a constraint becomes
// active: no derivative there, so those problems stay numeric). Chain rule, with ρ_k = rms_k/rms_pass,k
// and G_ki = ∂rms_k/∂x_i from sim::rms_covariance_gradient (Lyapunov sensitivity):
//   ∂x_i/∂u_i = hi_i − lo_i,   ∂ρ_k/∂u_i = G_ki (hi_i − lo_i) / rms_pass,k,
//   r_k = √(c_k ρ_k) (c = w1², w1·w2, w2)   →  ∂r_k = c_k ∂ρ_k / (2 r_k),
//   r_3+k = √μ τ softplus((ρ_k − 1)/τ)     →  ∂r_3+k = √μ · logistic((ρ_k − 1)/τ) · ∂ρ_k.
// Inside the box the clamp u ↦ max(u, kMargin) is the identity (Ceres keeps u ≥ kMargin).
class ExactResiduals : public ceres::CostFunction {
 public:
  ExactResiduals(const Residuals& r, int n_variables) : r_(r), n_(n_variables) {
    set_num_residuals(r.n_residuals);
    mutable_parameter_block_sizes()->push_back(n_variables);
  }

  bool Evaluate(double const* const* params, double* res, double** jacobians) const override {
    if (jacobians == nullptr || jacobians[0] == nullptr) return r_(params, res);
    ++*r_.evaluations;
    const std::vector<double> x = r_.to_x(params[0]);
    std::vector<double> G;
    const Score s = r_.scorer->score_gradient(x, G);
    if (!r_.residuals(s, res)) return false;
    if (G.size() != static_cast<size_t>(3 * n_)) return false;
    const auto& vars = r_.scorer->problem().variables;
    const auto& base = r_.scorer->baseline_rms();
    const Weights& w = r_.scorer->problem().weights;
    const double c[3] = {w.w1 * w.w1, w.w1 * w.w2, w.w2};
    const double tau = r_.options.barrier_width, sqrt_mu = std::sqrt(r_.options.barrier_weight);
    double* J = jacobians[0];
    std::fill(J, J + static_cast<size_t>(r_.n_residuals * n_), 0.0);
    for (int k = 0; k < 3; ++k) {
      const double slope = logistic((s.ratios[static_cast<size_t>(k)] - 1.0) / tau);
      for (int i = 0; i < n_; ++i) {
        const double drho = G[static_cast<size_t>(k * n_ + i)] *
                            (vars[static_cast<size_t>(i)].hi - vars[static_cast<size_t>(i)].lo) / base[static_cast<size_t>(k)];
        J[k * n_ + i] = res[k] > 0 ? c[k] * drho / (2.0 * res[k]) : 0.0;
        J[(3 + k) * n_ + i] = sqrt_mu * slope * drho;
      }
    }
    for (int k = 0; k < r_.n_residuals * n_; ++k)
      if (!std::isfinite(J[k])) return false;
    return true;
  }

 private:
  Residuals r_;
  int n_;
};

}  // namespace

ceres::CostFunction* make_refine_cost(const Scorer& scorer, const RefineOptions& o, bool exact,
                                      std::uint64_t* evaluations) {
  const auto n = static_cast<int>(scorer.problem().variables.size());
  const int n_res = scorer.problem().constraints.any() ? 7 : 6;
  const Residuals res{&scorer, o, n_res, evaluations};
  if (exact) return new ExactResiduals(res, n);
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = o.relative_step;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<Residuals, ceres::CENTRAL>(new Residuals(res),
                                                                                   ceres::TAKE_OWNERSHIP, nd);
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(n_res);
  return cost;
}

bool refine_uses_exact_derivatives(const Scorer& scorer, const RefineOptions& o, std::string* why) {
  if (!o.exact_derivatives) {
    if (why != nullptr) *why = "exact derivatives turned off (RefineOptions::exact_derivatives)";
    return false;
  }
  if (!scorer.has_exact_gradient(why)) return false;
  if (scorer.problem().constraints.any()) {
    if (why != nullptr)
      *why = "the engineering-constraint penalty is not differentiable (it jumps where a constraint becomes active)";
    return false;
  }
  return true;
}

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

  std::string why;
  rep.exact = refine_uses_exact_derivatives(scorer, o, &why);
  rep.derivatives = rep.exact ? std::string(kExact) : std::string(kNumeric) + ": " + why;
  ceres::CostFunction* cost = make_refine_cost(scorer, o, rep.exact, &rep.rms_evaluations);
  const int n_res = cost->num_residuals();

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
  // Ctrl-C (the process-wide stop flag) ends the solve after the current iteration; Ceres then
  // returns its best point so far, which is accepted below only if it is not worse.
  struct StopOnRequest : ceres::IterationCallback {
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      return stop_requested() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
    }
  } stop_on_request;
  so.callbacks.push_back(&stop_on_request);
  ceres::Solver::Summary summary;
  double elapsed = 0.0;
  auto solve = [&] {
    // Ceres reports a failed evaluation through glog at ERROR level as well as in the summary; the
    // summary's message goes into our report, so keep the duplicate off the user's stderr.
    const int saved = FLAGS_minloglevel;
    FLAGS_minloglevel = google::GLOG_FATAL;
    ceres::Solve(so, &cp, &summary);
    FLAGS_minloglevel = saved;
    rep.iterations += static_cast<int>(summary.iterations.size() > 0 ? summary.iterations.size() - 1 : 0);
    rep.jacobian_evaluations += static_cast<std::uint64_t>(std::max(summary.num_jacobian_evaluations, 0));
    elapsed += summary.total_time_in_seconds;
  };
  solve();
  rep.initial_cost = summary.initial_cost;
  // ∂(½Σr²)/∂u at the current u, from the cost function itself (all n components, fixed or not).
  auto gradient = [&] {
    std::vector<double> r(static_cast<size_t>(n_res)), J(static_cast<size_t>(n_res) * n), g;
    const double* params[] = {u.data()};
    double* jac[] = {J.data()};
    if (!cost->Evaluate(params, r.data(), jac)) return g;
    g.assign(n, 0.0);
    for (int k = 0; k < n_res; ++k)
      for (size_t i = 0; i < n; ++i) g[i] += J[static_cast<size_t>(k) * n + i] * r[static_cast<size_t>(k)];
    return g;
  };
  // Ceres projects each trust-region step onto the box. When the optimum has a variable on a bound
  // (b at 300 in the series layout) the step keeps pushing that variable outwards, the projected
  // step decreases the cost far less than the model predicts, the steps are rejected and the trust
  // region shrinks until the parameter tolerance stops the solve short of the optimum in the other
  // variables (with exact and numeric derivatives alike). So: an active set. Hold the variables
  // that sit on a bound with the gradient pointing out of the box, solve again, and repeat until
  // that set no longer changes (a variable whose gradient points back inside is released).
  std::vector<int> held;
  for (int pass = 0; pass < 4 && summary.IsSolutionUsable() && !stop_requested(); ++pass) {
    const std::vector<double> g = gradient();
    if (g.empty()) break;
    std::vector<int> active;
    for (size_t i = 0; i < n; ++i)
      if ((u[i] <= kMargin && g[i] > 0) || (u[i] >= 1.0 && g[i] < 0)) active.push_back(static_cast<int>(i));
    if (active == held || active.size() == n) break;
    held = active;
    cp.SetManifold(u.data(), held.empty() ? nullptr : new ceres::SubsetManifold(static_cast<int>(n), held));
    so.max_solver_time_in_seconds = std::max(0.0, o.max_solver_time_s - elapsed);
    solve();
  }

  rep.final_cost = summary.final_cost;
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
  if (stop_requested()) result.interrupted = true;
  result.refine = rep;
  return rep;
}

}  // namespace isd::optim
