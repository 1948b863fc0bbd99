// The refinement's exact derivatives (Lyapunov sensitivity): the analytic cost function's Jacobian
// against Ceres's central differences of the same residuals, the cases that fall back to numeric
// derivatives, and a refinement with exact derivatives against the numeric one from the same start.
#include "common.hpp"
#include "isd/generated/registry.h"
#include "isd/optim/refine_cost.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

using namespace isd;
using namespace isd::optim;

namespace {

Model gen(const char* name) {
  const isd_model* m = isd_generated_model(name);
  if (m == nullptr) throw std::runtime_error(std::string("generated/ has no ") + name);
  return Model(m);
}

/// The paper's linear series problem on the generated models (which provide linear_p), against the
/// calibrated passive baseline and road (docs/calibration.md), where the optimum is unpenalised.
DesignProblem series_problem() {
  DesignProblem P;
  P.model = gen("series_isd");
  P.base_params = test::with(P.model, P.model.defaults(), "eps", 0.0);
  P.base_params = test::with(P.model, P.base_params, "k3", 0.0);
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "b", 0, 300),
                 make_variable(P.model, "c", 0, 3000)};
  P.baseline_model = gen("passive");
  P.baseline_params = P.baseline_model.defaults();
  P.road.intensity_scale = 0.507;
  P.road.f0_hz = 1.26;
  return P;
}

struct Eval {
  bool ok = false;
  std::vector<double> r, J;
};

Eval evaluate(const ceres::CostFunction& f, const std::vector<double>& u) {
  const int nr = f.num_residuals(), n = static_cast<int>(u.size());
  Eval e;
  e.r.resize(static_cast<size_t>(nr));
  e.J.resize(static_cast<size_t>(nr * n));
  const double* params[] = {u.data()};
  double* jac[] = {e.J.data()};
  e.ok = f.Evaluate(params, e.r.data(), jac);
  return e;
}

TEST(RefineExact, AnalyticJacobianMatchesCeresCentralDifferences) {
  for (const char* network : {"series_isd", "parallel_isd"}) {
    DesignProblem P = series_problem();
    P.model = gen(network);
    P.base_params = test::with(P.model, test::with(P.model, P.model.defaults(), "eps", 0.0), "k3", 0.0);
    const Scorer scorer(P);
    RefineOptions o;
    ASSERT_TRUE(refine_uses_exact_derivatives(scorer, o));
    std::uint64_t n_exact = 0, n_numeric = 0;
    const std::unique_ptr<ceres::CostFunction> exact(make_refine_cost(scorer, o, true, &n_exact));
    const std::unique_ptr<ceres::CostFunction> numeric(make_refine_cost(scorer, o, false, &n_numeric));
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(0.1, 0.95);
    int points = 0;
    for (int t = 0; t < 12; ++t) {
      const std::vector<double> u{U(rng), U(rng), U(rng)};
      const Eval a = evaluate(*exact, u), b = evaluate(*numeric, u);
      ASSERT_EQ(a.ok, b.ok) << network << " point " << t;
      if (!a.ok) continue;
      ++points;
      for (size_t i = 0; i < a.r.size(); ++i) EXPECT_EQ(a.r[i], b.r[i]) << "residual " << i;
      double scale = 0;
      for (double v : a.J) scale = std::max(scale, std::fabs(v));
      ASSERT_GT(scale, 0);
      for (size_t i = 0; i < a.J.size(); ++i)
        // Central differences with step 1e-5 in u: truncation ≈ 1e-10, rounding ≈ 1e-16/1e-5.
        EXPECT_NEAR(a.J[i], b.J[i], 1e-5 * std::fabs(b.J[i]) + 1e-8 * scale)
            << network << " point " << t << " residual " << i / u.size() << " variable " << i % u.size();
    }
    EXPECT_GE(points, 10) << network;
    // One RMS analysis per exact evaluation; 2n + 1 per numeric Jacobian.
    EXPECT_EQ(n_exact, 12u);
    EXPECT_EQ(n_numeric, 12u * 7u);
  }
}

TEST(RefineExact, ActiveConstraintJacobianMatchesToo) {
  // With multipliers λ > 0 every constraint residual max(0, λ + μ g) is active: the other branch of
  // the chain rule (through rms() and the constraint's expression), here with a shorthand too.
  DesignProblem P = series_problem();
  P.constraints.max_static_deflection_m = 0.1;
  const Scorer scorer(P);
  RefineOptions o;
  RefineState st = initial_refine_state(scorer, {10000, 150, 1500}, o);
  for (double& l : st.lambda) l = 1e3;
  std::uint64_t n1 = 0, n2 = 0;
  const std::unique_ptr<ceres::CostFunction> exact(make_refine_cost(scorer, o, true, &n1, st));
  const std::unique_ptr<ceres::CostFunction> numeric(make_refine_cost(scorer, o, false, &n2, st));
  const std::vector<double> u{0.5, 0.5, 0.2};
  const Eval a = evaluate(*exact, u), b = evaluate(*numeric, u);
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.r.size(), 5u);
  for (size_t k = 1; k < a.r.size(); ++k) ASSERT_GT(a.r[k], 0.0) << "constraint residual " << k << " inactive";
  double scale = 0;
  for (double v : a.J) scale = std::max(scale, std::fabs(v));
  for (size_t i = 0; i < a.J.size(); ++i) EXPECT_NEAR(a.J[i], b.J[i], 1e-5 * std::fabs(b.J[i]) + 1e-8 * scale) << i;
}

TEST(RefineExact, NumericWhereTheProblemHasNoExactDerivatives) {
  std::string why;
  {
    DesignProblem P = series_problem();
    P.method = sim::RmsMethod::EquivalentLinearization;
    EXPECT_FALSE(refine_uses_exact_derivatives(Scorer(P), {}, &why));
    EXPECT_NE(why.find("covariance"), std::string::npos) << why;
  }
  {
    DesignProblem P = test::paper_problem("series_isd");  // reference models: no linear_p
    EXPECT_FALSE(refine_uses_exact_derivatives(Scorer(P), {}, &why));
    EXPECT_NE(why.find("linear_p"), std::string::npos) << why;
  }
  {
    // Constraints keep their exact derivatives (they are expressions, not a jumping penalty).
    DesignProblem P = series_problem();
    P.constraints.min_body_frequency_hz = 1.0;
    EXPECT_TRUE(refine_uses_exact_derivatives(Scorer(P), {}, &why));
  }
  {
    RefineOptions o;
    o.exact_derivatives = false;
    EXPECT_FALSE(refine_uses_exact_derivatives(Scorer(series_problem()), o, &why));
  }
}

TEST(RefineExact, ExactRefinementIsNoWorseAndNeedsFewerEvaluations) {
  const DesignProblem P = series_problem();
  // The GA's best (what `isd optimize --refine` starts from) and four starts around the box. All
  // lie in the basin of the constrained optimum k1 ≈ 6 145, b = 300 (bound), c ≈ 1 271 with DTL on
  // the passive value. (Not every start does: from k1 15 000, b 150, c 1 500 the exact run ends in
  // the local minimum at k1 = 0, the numeric one in the global one — a matter of the path, not of
  // the derivatives.)
  GaOptions go;
  go.threads = 1;
  const OptimizeResult ga = optimize_paper_ga(P, go);
  const std::vector<std::vector<double>> starts = {
      ga.best_x, {8000, 280, 1300}, {6000, 250, 1100}, {25000, 60, 2500}, {10000, 200, 1200}};
  for (const auto& x0 : starts) {
    OptimizeResult a, b;
    a.best_x = b.best_x = x0;
    RefineOptions exact, numeric;
    numeric.exact_derivatives = false;
    const RefineReport ra = refine(P, a, exact), rb = refine(P, b, numeric);
    EXPECT_TRUE(ra.exact);
    EXPECT_EQ(ra.derivatives, "exact (Lyapunov sensitivity)");
    EXPECT_FALSE(rb.exact);
    ASSERT_TRUE(ra.accepted && rb.accepted) << ra.termination << " / " << rb.termination;
    EXPECT_LT(ra.final_J, 1.0) << "not an unpenalised design";
    EXPECT_LE(ra.final_J, rb.final_J * (1 + 1e-6))
        << "start " << x0[0] << ", " << x0[1] << ", " << x0[2] << ": " << a.best_x[0] << " " << a.best_x[1] << " "
        << a.best_x[2] << " vs " << b.best_x[0] << " " << b.best_x[1] << " " << b.best_x[2];
    EXPECT_LT(ra.rms_evaluations, rb.rms_evaluations);
    EXPECT_GT(ra.jacobian_evaluations, 0u);
  }
}

}  // namespace
