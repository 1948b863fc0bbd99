// peak(), vdv() and mean_square() in design problems (issue #31, isd/optim/time_domain.h): the
// measures of a scored design against the passive quarter car's equations integrated here by an
// RK4 written for this test on a fine grid, an optimum with a peak constraint against a dense scan
// of that reference, the numeric Jacobian of the refinement against a finer (Richardson) central
// difference, and the refusals (no deterministic input, a step RK4 cannot take, a run too long).
#include "common.hpp"
#include "isd/optim/refine_cost.h"
#include "isd/optim/time_domain.h"
#include "isd/sim/signals.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace isd::optim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The bump: 0.1 m high, 0.2 s long, starting at 0.1 s; the run is 3 s.
constexpr double kHeight = 0.1, kLength = 0.2, kAt = 0.1, kRun = 3.0;

// The passive quarter car written out: m1 ẍ1 = −k1(x1 − x2) − c(ẋ1 − ẋ2),
// m2 ẍ2 = k1(x1 − x2) + c(ẋ1 − ẋ2) − k2(x2 − q), q the half-sine bump; BA = ẍ1, SWS = x1 − x2.
struct Car {
  double m1 = 320, m2 = 45, k2 = 190000, k1 = 20000, c = 1500;
};
struct Measures {
  double peak_ba = 0, peak_sws = 0, vdv_ba = 0, ms_ba = 0;
};

double bump(double t) { return t < kAt || t > kAt + kLength ? 0.0 : kHeight * std::sin(kPi * (t - kAt) / kLength); }

// Classical RK4 at step h (kAt and kAt + kLength on the grid, so no step straddles a kink), every
// step sampled; ∫ by the trapezoidal rule.
Measures reference_run(const Car& car, double h, double run = kRun) {
  double x[4] = {0, 0, 0, 0};
  const auto f = [&](double t, const double* s, double* d) {
    const double fs = car.k1 * (s[0] - s[2]) + car.c * (s[1] - s[3]);
    d[0] = s[1];
    d[1] = -fs / car.m1;
    d[2] = s[3];
    d[3] = (fs - car.k2 * (s[2] - bump(t))) / car.m2;
  };
  const auto ba = [&](const double* s) { return -(car.k1 * (s[0] - s[2]) + car.c * (s[1] - s[3])) / car.m1; };
  const long n = std::lround(run / h);
  Measures m;
  double s2 = 0, s4 = 0, prev2 = 0, prev4 = 0;
  for (long i = 0; i <= n; ++i) {
    const double a = ba(x), a2 = a * a;
    m.peak_ba = std::max(m.peak_ba, std::fabs(a));
    m.peak_sws = std::max(m.peak_sws, std::fabs(x[0] - x[2]));
    if (i > 0) s2 += 0.5 * h * (prev2 + a2), s4 += 0.5 * h * (prev4 + a2 * a2);
    prev2 = a2, prev4 = a2 * a2;
    if (i == n) break;
    const double t = static_cast<double>(i) * h;
    double k1[4], k2[4], k3[4], k4[4], y[4];
    // Stages read the bump just inside the step (its slope jumps at the ends).
    f(t + 1e-12, x, k1);
    for (int j = 0; j < 4; ++j) y[j] = x[j] + 0.5 * h * k1[j];
    f(t + 0.5 * h, y, k2);
    for (int j = 0; j < 4; ++j) y[j] = x[j] + 0.5 * h * k2[j];
    f(t + 0.5 * h, y, k3);
    for (int j = 0; j < 4; ++j) y[j] = x[j] + h * k3[j];
    f(t + h - 1e-12, y, k4);
    for (int j = 0; j < 4; ++j) x[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  m.vdv_ba = std::pow(s4, 0.25);
  m.ms_ba = s2 / run;
  return m;
}

ExprRef measure(const Model& m, ExprRef::Kind kind, const std::string& out) {
  return {kind, m.output_index(out), out, {}};
}

// Minimise peak(BA) (or another measure) over c, optionally subject to peak(SWS) <= limit.
DesignProblem bump_problem(ExprRef::Kind objective = ExprRef::Peak, double sws_limit = NAN, double c_lo = 300,
                           double c_hi = 4000) {
  DesignProblem P;
  P.model = test::reference("passive");
  P.base_params = test::with(P.model, P.model.defaults(), "eps", 0.0);
  P.variables = {make_variable(P.model, "c", c_lo, c_hi)};
  sim::SignalInput b;
  b.name = "bump";
  b.node = "road";
  b.kind = sim::SignalKind::Bump;
  b.amplitude = kHeight, b.duration = kLength, b.at = kAt;
  P.road.signals = std::make_shared<sim::InputSet>(sim::InputSet{{b}});
  P.time_domain.duration_s = kRun;
  P.objectives = {{"f", expr_ref(measure(P.model, objective, "BA"))}};
  if (std::isfinite(sws_limit)) {
    ProblemConstraint k;
    k.lhs = expr_ref(measure(P.model, ExprRef::Peak, "SWS"));
    k.rhs = expr_number(sws_limit);
    k.text = "peak(SWS) <= " + std::to_string(sws_limit);
    P.problem_constraints = {k};
  }
  return P;
}

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

TEST(TimeDomainMeasures, AgainstAnOdeWrittenHere) {
  const Car car;
  const Measures ref = reference_run(car, 1e-5);
  for (const double dt : {1e-3, 1e-4}) {
    DesignProblem P = bump_problem();
    P.time_domain.dt_s = dt;
    const Scorer s(P);
    ASSERT_NE(s.time_domain_plan(), nullptr);
    const Score sc = s.score({car.c});
    ASSERT_TRUE(sc.feasible()) << sc.message;
    ASSERT_EQ(sc.time_domain.size(), 3u);
    const size_t ba = static_cast<size_t>(P.model.output_index("BA")),
                 sws = static_cast<size_t>(P.model.output_index("SWS"));
    // Samples every dt: the sampled peak is below the true one by O((ω dt)²); the sums are
    // rectangle rules of integrands that start and end at ~0 (error far below the peak's).
    const double tol_peak = dt > 5e-4 ? 2e-3 : 2e-5, tol_int = dt > 5e-4 ? 1e-4 : 1e-6;
    EXPECT_LT(rel(sc.time_domain[0][ba], ref.peak_ba), tol_peak) << dt;
    EXPECT_LT(rel(sc.time_domain[0][sws], ref.peak_sws), tol_peak) << dt;
    EXPECT_LT(rel(sc.time_domain[1][ba], ref.vdv_ba), tol_int) << dt;
    EXPECT_LT(rel(sc.time_domain[2][ba], ref.ms_ba), tol_int) << dt;
    EXPECT_DOUBLE_EQ(sc.objectives[0], sc.time_domain[0][ba]);
    EXPECT_TRUE(sc.rms.empty());  // no rms() and no stochastic input: no RMS analysis ran
  }
}

TEST(TimeDomainMeasures, DefaultPlanFollowsTheInputsAndTheModes) {
  DesignProblem P = bump_problem();
  P.time_domain = {};
  const Scorer s(P);
  const TimeDomainPlan& plan = *s.time_domain_plan();
  // The body mode of the defaults decays at ζωn ≈ 1.6 1/s: 5 time constants ≈ 3 s after the bump.
  EXPECT_GT(plan.duration_s, kAt + kLength + 0.5);
  EXPECT_LT(plan.duration_s, kAt + kLength + 30.0);
  EXPECT_LE(plan.dt_s, 1e-3);
  EXPECT_LE(plan.dt_s, kLength / 50);
  EXPECT_NE(plan.how.find("settling"), std::string::npos) << plan.how;
  // The settling is 5/σ of the slowest damped mode, σ from the eigenvalues of the car's own A here.
  const Car car;
  const double ks = car.k1, c = 1500;  // the reference's defaults
  // Body mode of the two-mass car, to first order (tyre stiff): ωb² = k1·k2/((k1+k2)·m1), σ ≈ c/(2·m1)·(k2/(k1+k2))².
  const double kr = car.k2 / (ks + car.k2), sigma = c / (2 * car.m1) * kr * kr;
  EXPECT_NEAR(plan.duration_s - (kAt + kLength), 5 / sigma, 0.05 * 5 / sigma);
  // A table ends the run; a harmonic counts 20 periods; a delayed copy adds its delay.
  sim::SignalInput tab, har, step, late;
  tab.name = "t", tab.kind = sim::SignalKind::Table, tab.table_t = {0, 1.25}, tab.table_v = {0, 0.01};
  har.name = "h", har.kind = sim::SignalKind::Harmonic, har.amplitude = 0.01, har.frequency = 4;
  step.name = "s", step.kind = sim::SignalKind::Step, step.amplitude = 0.01, step.at = 0.5;
  late.name = "l", late.kind = sim::SignalKind::Same, late.same = 0, late.delay = 0.7;
  sim::RoadSpec road;
  road.signals = std::make_shared<sim::InputSet>(sim::InputSet{{tab}});
  EXPECT_DOUBLE_EQ(plan_time_domain(P.model, P.base_params, road).duration_s, 1.25);
  road.signals = std::make_shared<sim::InputSet>(sim::InputSet{{har}});
  const TimeDomainPlan ph = plan_time_domain(P.model, P.base_params, road);
  EXPECT_NEAR(ph.duration_s - 5.0, plan.duration_s - (kAt + kLength), 1e-9);  // 20 periods of 4 Hz
  EXPECT_LE(ph.dt_s, 1.0 / (50 * 4));
  road.signals = std::make_shared<sim::InputSet>(sim::InputSet{{step, late}});
  EXPECT_NEAR(plan_time_domain(P.model, P.base_params, road).duration_s - 1.2, plan.duration_s - (kAt + kLength), 1e-9);
}

TEST(TimeDomainMeasures, PeakConstrainedOptimumMatchesADenseScan) {
  // Over this bump peak(BA) rises with c and peak(SWS) falls (the scan checks both), so the least
  // peak acceleration with peak(SWS) <= limit is at the smallest c that meets the limit.
  const double limit = 0.085;
  const double run = 1.5;  // both peaks are over by then
  const auto at = [&](double c, double h) {
    Car car;
    car.c = c;
    return reference_run(car, h, run);
  };
  // The scan: c on a 20 N·s/m grid (reference at 2e-4 s), then bisection of the bracket at 1e-4 s.
  double lo = NAN, prev_ba = 0, prev_sws = INFINITY;
  for (double c = 300; c <= 4000; c += 20) {
    const Measures m = at(c, 2e-4);
    ASSERT_GT(m.peak_ba, prev_ba) << c;
    ASSERT_LT(m.peak_sws, prev_sws) << c;
    prev_ba = m.peak_ba, prev_sws = m.peak_sws;
    if (std::isnan(lo) && m.peak_sws <= limit) lo = c - 20;
  }
  ASSERT_TRUE(std::isfinite(lo));
  double hi = lo + 20;
  while (hi - lo > 0.01) {
    const double mid = 0.5 * (lo + hi);
    (at(mid, 1e-4).peak_sws <= limit ? hi : lo) = mid;
  }
  const double c_star = hi, best = at(c_star, 1e-4).peak_ba;
  DesignProblem P = bump_problem(ExprRef::Peak, limit);
  P.time_domain.duration_s = run;
  P.time_domain.dt_s = 2e-4;
  GaOptions ga;
  ga.population = 16;
  ga.generations = 8;
  ga.seed = 3;
  ga.threads = 2;
  OptimizeResult r = optimize_paper_ga(P, ga);
  const RefineReport rep = refine(P, r);
  EXPECT_TRUE(rep.ran);
  EXPECT_FALSE(rep.exact);
  ASSERT_TRUE(r.feasible);
  EXPECT_LE(r.constraint_value[0], limit);
  EXPECT_NEAR(r.best_x[0], c_star, 0.5) << "GA " << rep.initial_J << " refined " << rep.final_J << " "
                                        << rep.termination;
  EXPECT_LT(rel(r.objectives[0], best), 1e-4);  // the two integrators' steps apart
}

TEST(TimeDomainMeasures, NumericJacobianAgainstAFinerDifference) {
  DesignProblem P = bump_problem(ExprRef::Vdv);
  P.time_domain.dt_s = 5e-4;
  const Scorer s(P);
  RefineOptions o;
  std::uint64_t evals = 0;
  RefineState st;
  st.mu = 10, st.f_ref = 0.0;
  std::unique_ptr<ceres::CostFunction> cost(make_refine_cost(s, o, false, &evals, st));
  const double u0 = 0.4;  // c = 300 + 0.4·3700
  const double* params[] = {&u0};
  double r = 0, J = 0;
  double* jac[] = {&J};
  ASSERT_TRUE(cost->Evaluate(params, &r, jac));
  // r0(u) = √(2 f(u)), f = vdv(BA): Richardson-extrapolated central differences at h and h/2.
  const auto r0 = [&](double u) { return std::sqrt(2.0 * s.score({300 + u * 3700}).objectives[0]); };
  const auto central = [&](double h) { return (r0(u0 + h) - r0(u0 - h)) / (2 * h); };
  const double fine = (4 * central(5e-4) - central(1e-3)) / 3;
  EXPECT_NEAR(r, r0(u0), 1e-14 * r);
  EXPECT_LT(rel(J, fine), 1e-6) << J << " vs " << fine;
  EXPECT_GT(evals, 1u);
}

TEST(TimeDomainMeasures, RefusalsAreScoresOrClearErrors) {
  // RK4 unstable at the given step for the wheel hop: scored as unsupported, never thrown.
  DesignProblem P = bump_problem();
  P.time_domain.dt_s = 0.05;
  const Scorer s(P);
  const Score sc = s.score({1500});
  EXPECT_FALSE(sc.feasible());
  EXPECT_EQ(sc.reason, "step-too-large");
  EXPECT_GE(sc.J, kInfeasibleScore);
  EXPECT_TRUE(std::isfinite(sc.J));
  // A negative damper makes the body mode grow: unstable, not a finite peak of a run.
  DesignProblem U = bump_problem(ExprRef::Peak, NAN, -500, 4000);
  const Score su = Scorer(U).score({-200});
  EXPECT_EQ(su.status, sim::Status::Unstable) << su.message;
  EXPECT_GE(su.J, kInfeasibleScore);
  // A run whose states pass the blow-up limit (a 10^7 m bump): diverged, scored, not thrown.
  DesignProblem B = bump_problem();
  sim::InputSet huge = *B.road.signals;
  huge.inputs[0].amplitude = 1e7;
  B.road.signals = std::make_shared<sim::InputSet>(huge);
  const Score sb = Scorer(B).score({1500});
  EXPECT_EQ(sb.status, sim::Status::Diverged) << sb.message;
  EXPECT_TRUE(std::isfinite(sb.J));
  EXPECT_GE(sb.J, kInfeasibleScore);
  // No deterministic input: refused when the problem is built.
  DesignProblem W = bump_problem();
  sim::SignalInput w;
  w.name = "w", w.kind = sim::SignalKind::White, w.intensity = 1;
  W.road.signals = std::make_shared<sim::InputSet>(sim::InputSet{{w}});
  try {
    const Scorer bad(W);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has none"), std::string::npos) << e.what();
  }
  // A run above the step budget.
  DesignProblem L = bump_problem();
  L.time_domain.duration_s = 1e4;
  L.time_domain.dt_s = 1e-3;
  EXPECT_THROW(Scorer{L}, std::invalid_argument);
}

TEST(TimeDomainMeasures, DeterministicInputsDropStochasticOnesAndRenumber) {
  sim::SignalInput w, b, same;
  w.name = "w", w.kind = sim::SignalKind::White;
  b.name = "b", b.kind = sim::SignalKind::Bump;
  same.name = "s", same.kind = sim::SignalKind::Same, same.same = 1, same.delay = 0.5;
  sim::SignalInput same_w = same;
  same_w.name = "sw", same_w.same = 0;
  const sim::InputSet d = deterministic_inputs(sim::InputSet{{w, b, same, same_w}});
  ASSERT_EQ(d.inputs.size(), 2u);
  EXPECT_EQ(d.inputs[0].name, "b");
  EXPECT_EQ(d.inputs[1].name, "s");
  EXPECT_EQ(d.inputs[1].same, 0);
}

}  // namespace
}  // namespace isd::optim
