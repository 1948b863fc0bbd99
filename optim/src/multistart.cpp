// The multi-start refinement of `isd optimize` (docs/optimization.md, "Multi-start refinement"):
// local solves from the best designs of the GA's distinct basins, then a final bounded Newton solve
// from the best one to the precision of the objective.
//
// Why a Newton method: refine() hands Ceres the single residual r0 = √(2(f − f_ref)), whose
// Gauss–Newton matrix ∇r0 ∇r0ᵀ has rank one, so Levenberg–Marquardt is steepest descent with a
// trust region — it crawls along curved valleys and stops on its function tolerance (or its
// iteration limit) far from the minimiser (#32: a large-mass TMD 38 % above its optimum, the
// literature strut at J 2.5265 where 2.3225 exists). Newton's method with the Hessian from
// differences of the (exact) gradient converges quadratically instead, to ~1e-12 in the normalised
// variables of a smooth minimum.
#include "isd/optim/optimize.h"
#include "isd/optim/refine_cost.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>

namespace isd::optim {

namespace {

// As refine(): the normalised variables stay ≥ kMargin (many lower bounds are singular points).
constexpr double kMargin = 1e-6;

// A bounded Newton method on the first objective in the normalised variables u ∈ [kMargin, 1]^n,
// over the designs that the analysis admits and that meet every constraint (a step that would
// violate one is shortened, so a constrained solve ends at the constraint instead of crossing it).
struct Newton {
  const Scorer& sc;
  const MultiStartOptions& o;
  RefineReport& rep;
  bool exact = false;

  size_t n() const { return sc.problem().variables.size(); }

  std::vector<double> to_x(const std::vector<double>& u) const {
    const auto& vars = sc.problem().variables;
    std::vector<double> x(vars.size());
    for (size_t i = 0; i < vars.size(); ++i)
      x[i] = vars[i].lo + std::clamp(u[i], kMargin, 1.0) * (vars[i].hi - vars[i].lo);
    return x;
  }
  std::vector<double> to_u(const std::vector<double>& x) const {
    const auto& vars = sc.problem().variables;
    std::vector<double> u(vars.size());
    for (size_t i = 0; i < vars.size(); ++i) {
      const double range = vars[i].hi - vars[i].lo;
      u[i] = range > 0 ? std::clamp((x[i] - vars[i].lo) / range, kMargin, 1.0) : kMargin;
    }
    return u;
  }

  // f at u; false when the design is refused or violates a constraint.
  bool value(const std::vector<double>& u, double& f) const {
    if (stop_requested()) return false;  // Ctrl-C: no further analysis (the solve then ends)
    ++rep.rms_evaluations;
    const Score s = sc.score(to_x(u));
    if (!s.feasible() || !s.constraints_satisfied || s.objectives.empty() || !std::isfinite(s.objectives[0]))
      return false;
    f = s.objectives[0];
    return true;
  }

  // ∇_u f at u (and f); false when it cannot be had.
  bool gradient(const std::vector<double>& u, double& f, std::vector<double>& g) const {
    const auto& vars = sc.problem().variables;
    const size_t N = n();
    g.assign(N, 0.0);
    ++rep.jacobian_evaluations;
    if (exact) {
      if (stop_requested()) return false;
      ++rep.rms_evaluations;
      const std::vector<double> x = to_x(u);
      std::vector<double> d_all;
      const Score s = sc.score_gradient_all(x, d_all);
      if (!s.feasible() || s.objectives.empty() || d_all.empty()) return false;
      f = s.objectives[0];
      const std::vector<double> gx = sc.expr_gradient(sc.objectives()[0].expr, x, s, d_all);
      for (size_t i = 0; i < N; ++i) g[i] = gx[i] * (vars[i].hi - vars[i].lo);
    } else {
      if (!value(u, f)) return false;
      for (size_t i = 0; i < N; ++i) {
        std::vector<double> a = u, b = u;
        a[i] = std::min(1.0, u[i] + o.difference_step);
        b[i] = std::max(kMargin, u[i] - o.difference_step);
        double fa = 0, fb = 0;
        if (!value(a, fa) || !value(b, fb)) return false;
        g[i] = (fa - fb) / (a[i] - b[i]);
      }
    }
    for (double v : g)
      if (!std::isfinite(v)) return false;
    return true;
  }

  // The Hessian's rows `free` by central differences of the gradient (symmetrised).
  bool hessian(const std::vector<double>& u, const std::vector<size_t>& free, Eigen::MatrixXd& H) const {
    const size_t k = free.size();
    H.setZero(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k));
    const double h = exact ? o.difference_step : 10.0 * o.difference_step;
    for (size_t c = 0; c < k; ++c) {
      const size_t i = free[c];
      std::vector<double> a = u, b = u, ga, gb;
      a[i] = std::min(1.0, u[i] + h);
      b[i] = std::max(kMargin, u[i] - h);
      double fa = 0, fb = 0;
      if (!gradient(a, fa, ga) || !gradient(b, fb, gb)) return false;
      for (size_t r = 0; r < k; ++r)
        H(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = (ga[free[r]] - gb[free[r]]) / (a[i] - b[i]);
    }
    H = 0.5 * (H + H.transpose()).eval();
    return H.allFinite();
  }

  struct Outcome {
    std::vector<double> u;
    double f = 0.0;
    int iterations = 0;
    bool converged = false;
    std::string why;
  };

  Outcome solve(const std::vector<double>& u0, int max_iterations, double tolerance) const {
    Outcome out;
    out.u = u0;
    std::vector<double> g;
    if (!gradient(out.u, out.f, g)) {
      out.why = "the start has no gradient (refused by the analysis)";
      return out;
    }
    if (!value(out.u, out.f)) {
      out.why = "the start violates a constraint";
      return out;
    }
    const size_t N = n();
    for (; out.iterations < max_iterations; ++out.iterations) {
      if (stop_requested()) {
        out.why = "interrupted";
        return out;
      }
      // Variables on a bound with the gradient pointing out of the box are held there.
      std::vector<size_t> free;
      for (size_t i = 0; i < N; ++i)
        if (!((out.u[i] <= kMargin && g[i] > 0) || (out.u[i] >= 1.0 && g[i] < 0))) free.push_back(i);
      if (free.empty()) {
        out.converged = true;
        out.why = "every variable on a bound with the gradient pointing out of the box";
        return out;
      }
      Eigen::MatrixXd H;
      if (!hessian(out.u, free, H)) {
        out.why = "the Hessian could not be evaluated (a difference step was refused)";
        return out;
      }
      // Modified Newton: the eigenvalues of H made positive (|λ|, floored), so the step descends.
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
      Eigen::VectorXd lam = es.eigenvalues().cwiseAbs();
      const double floor = std::max(1e-10 * lam.maxCoeff(), 1e-300);
      lam = lam.cwiseMax(floor);
      Eigen::VectorXd gf(static_cast<Eigen::Index>(free.size()));
      for (size_t c = 0; c < free.size(); ++c) gf(static_cast<Eigen::Index>(c)) = g[free[c]];
      const Eigen::VectorXd z = es.eigenvectors().transpose() * gf;
      const Eigen::VectorXd d = -(es.eigenvectors() * z.cwiseQuotient(lam));
      // ½ gᵀH⁻¹g: what the Newton step would gain on the quadratic model.
      const double predicted = 0.5 * z.cwiseAbs2().cwiseQuotient(lam).sum();
      const double scale = std::max(std::fabs(out.f), 1e-300);
      if (predicted <= tolerance * scale) {
        out.converged = true;
        out.why = "the Newton step predicts a decrease below " + fmt_tolerance(tolerance) + " of f";
        return out;
      }
      // Backtracking along the projected step (Armijo).
      bool accepted = false;
      std::vector<double> trial(N);
      double ft = 0.0;
      for (double t = 1.0; t > 1e-12; t *= 0.25) {
        trial = out.u;
        for (size_t c = 0; c < free.size(); ++c)
          trial[free[c]] = std::clamp(out.u[free[c]] + t * d(static_cast<Eigen::Index>(c)), kMargin, 1.0);
        double slope = 0.0;
        for (size_t i = 0; i < N; ++i) slope += g[i] * (trial[i] - out.u[i]);
        if (!(slope < 0)) continue;
        if (value(trial, ft) && ft <= out.f + 1e-4 * slope) {
          accepted = true;
          break;
        }
      }
      if (!accepted) {
        // No descent along the step at the precision of f: a minimum when the model's gain is
        // itself at rounding level, else (a constraint or a refused region in the way) a stop.
        out.converged = predicted <= 1e3 * tolerance * scale;
        out.why = out.converged ? "no descent left at the precision of f"
                                : "no step along the Newton direction is admissible (a constraint or a "
                                  "refused design in the way)";
        return out;
      }
      double f_new = 0.0;
      std::vector<double> g_new;
      if (!gradient(trial, f_new, g_new)) {
        out.u = trial, out.f = ft;
        out.why = "the gradient could not be evaluated at the new point";
        return out;
      }
      out.u = trial, out.f = ft, g = g_new;
    }
    out.why = "iteration limit (" + std::to_string(max_iterations) + ") reached";
    return out;
  }

  static std::string fmt_tolerance(double t) {
    std::ostringstream s;
    s << t;
    return s.str();
  }
};

// The better of two scored results: feasible (every constraint met) first, then the lower J.
bool better(const OptimizeResult& a, const OptimizeResult& b) {
  if (a.feasible != b.feasible) return a.feasible;
  return a.J < b.J;
}

}  // namespace

std::vector<std::vector<double>> basin_starts(const std::vector<DesignVariable>& vars,
                                              const std::vector<std::vector<double>>& archive_x,
                                              const std::vector<double>& archive_J, size_t count, double radius) {
  if (archive_x.size() != archive_J.size()) throw std::invalid_argument("basin_starts: archive sizes differ");
  std::vector<size_t> order(archive_x.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return archive_J[a] < archive_J[b]; });
  const size_t n = vars.size();
  const auto normalised = [&](const std::vector<double>& x) {
    std::vector<double> u(n);
    for (size_t i = 0; i < n; ++i) {
      const double range = vars[i].hi - vars[i].lo;
      u[i] = range > 0 ? (x[i] - vars[i].lo) / range : 0.0;
    }
    return u;
  };
  std::vector<std::vector<double>> kept, kept_u;
  for (size_t k : order) {
    if (kept.size() >= count) break;
    if (archive_x[k].size() != n || !std::isfinite(archive_J[k])) continue;
    const std::vector<double> u = normalised(archive_x[k]);
    bool near = false;
    for (const auto& v : kept_u) {
      double d2 = 0.0;
      for (size_t i = 0; i < n; ++i) d2 += (u[i] - v[i]) * (u[i] - v[i]);
      near = near || std::sqrt(d2 / static_cast<double>(std::max<size_t>(n, 1))) <= radius;
    }
    if (near) continue;
    kept.push_back(archive_x[k]);
    kept_u.push_back(u);
  }
  return kept;
}

RefineReport refine_multistart(const DesignProblem& problem, OptimizeResult& result, const MultiStartOptions& o) {
  if (!(o.basin_radius >= 0) || !(o.difference_step > 0 && o.difference_step < 0.1) || !(o.newton_tolerance > 0) ||
      !(o.polish_tolerance > 0) || o.newton_iterations < 1 || o.polish_iterations < 1)
    throw std::invalid_argument("refine_multistart: radius, step, tolerances and iterations must be positive");
  const Scorer scorer(problem);
  const auto& vars = problem.variables;
  const size_t n = vars.size();
  if (result.best_x.size() != n)
    throw std::invalid_argument("refine_multistart: result does not belong to this problem");
  const bool constrained = !scorer.constraints().empty();

  RefineReport rep;
  rep.ran = true;
  std::string why;
  rep.exact = refine_uses_exact_derivatives(scorer, o.refine, &why);
  rep.derivatives = rep.exact ? std::string("exact (Lyapunov sensitivity)") : "numeric (central differences): " + why;
  const Score first = scorer.score(result.best_x);
  rep.initial_J = first.J;
  rep.final_J = first.J;

  const size_t count = o.starts > 0 ? o.starts : std::min<size_t>(8, 2 + n);
  std::vector<std::vector<double>> starts =
      result.archive_x.empty() ? std::vector<std::vector<double>>{}
                               : basin_starts(vars, result.archive_x, result.archive_J, count, o.basin_radius);
  // The GA's best always leads (it is the archive's best unless the result was made otherwise).
  if (starts.empty() || starts.front() != result.best_x) {
    starts.insert(starts.begin(), result.best_x);
    if (starts.size() > count) starts.pop_back();
  }

  const Newton newton{scorer, o, rep, rep.exact};
  OptimizeResult base = result;  // what every start's result is filled into (without the archive)
  base.archive_x.clear();
  base.archive_J.clear();
  auto scored = [&](const std::vector<double>& x) {
    OptimizeResult r = base;
    fill_result_from_score(r, scorer, x, scorer.score(x));
    return r;
  };
  // Every start: the bounded Newton method inside the admissible region (it stops at a constraint
  // rather than crossing it).
  std::optional<OptimizeResult> best;
  bool best_converged = false;
  std::string best_termination;
  for (const auto& x0 : starts) {
    if (stop_requested()) break;
    OptimizeResult r = scored(x0);
    const Newton::Outcome out = newton.solve(newton.to_u(x0), o.newton_iterations, o.newton_tolerance);
    rep.iterations += out.iterations;
    const OptimizeResult rn = scored(newton.to_x(out.u));
    if (better(rn, r) || rn.J == r.J) r = rn;
    rep.start_x.push_back(x0);
    rep.start_J.push_back(r.J);
    if (!best || better(r, *best)) {
      best = r;
      best_converged = out.converged;
      best_termination = "Newton: " + out.why;
    }
  }
  if (!best) best = scored(result.best_x);
  // With constraints: the augmented Lagrangian (refine()) from the best start, which ends on an
  // active constraint instead of stopping short of it.
  if (constrained && !stop_requested()) {
    OptimizeResult r = *best;
    const RefineReport rr = refine(problem, r, o.refine);
    rep.iterations += rr.iterations;
    rep.outer_iterations += rr.outer_iterations;
    rep.rms_evaluations += rr.rms_evaluations;
    rep.jacobian_evaluations += rr.jacobian_evaluations;
    if (rr.accepted && !better(*best, r)) {
      best = r;
      best_converged = rr.converged;
      best_termination = rr.termination;
    } else {
      best_converged = best_converged && rr.converged;
    }
  }

  // The final solve from the best to the precision of f (constraints kept met).
  bool polish_converged = false;
  if (!stop_requested()) {
    const Newton::Outcome out = newton.solve(newton.to_u(best->best_x), o.polish_iterations, o.polish_tolerance);
    rep.iterations += out.iterations;
    const OptimizeResult rp = scored(newton.to_x(out.u));
    if (rp.feasible && rp.J <= best->J) best = rp;
    polish_converged = out.converged;
    rep.final_solve = out.why;
  }
  // Converged: the final solve reached its tolerance — or, with constraints, it was stopped by one
  // and the augmented Lagrangian from that start converged (its end lies on the constraint).
  rep.converged = !stop_requested() && (polish_converged || (constrained && best_converged));
  rep.termination = (polish_converged ? "final Newton solve: " + rep.final_solve
                                      : best_termination + "; final Newton solve: " + rep.final_solve);
  const Score end = scorer.score(best->best_x);
  if (end.feasible() && end.constraints_satisfied && end.J <= first.J) {
    rep.accepted = true;
    rep.final_J = end.J;
    fill_result_from_score(result, scorer, best->best_x, end);
  }
  if (stop_requested()) result.interrupted = true;
  result.refine = rep;
  return rep;
}

}  // namespace isd::optim
