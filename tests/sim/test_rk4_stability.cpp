// RK4's stability limit (rk4_stable_dt) and the simulation drivers' refusal of a step above it
// (issue #13): a named failure before running instead of a divergence.
#include "isd/reference/reference.h"
#include "isd/sim/analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

using namespace isd::sim;

namespace {

isd::Model ref(const char* name) { return isd::Model(isd_reference_model(name)); }

double rk4_gain(std::complex<double> z) {
  return std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
}

std::vector<double> stiff_series(const isd::Model& m) {
  std::vector<double> p = m.defaults();
  p[static_cast<size_t>(m.param_index("k2"))] = 5e6;
  return p;
}

}  // namespace

// The limit keeps the fastest mode inside RK4's stability region, |R(λ dt)| ≤ 1 at max_dt,
// and the region's extent bounds it.
TEST(Rk4Stability, LimitLiesOnTheStabilityBoundaryOfTheFastestMode) {
  const isd::Model m = ref("series_isd");
  const Rk4Stability s = rk4_stable_dt(m, stiff_series(m), RoadSpec{});
  ASSERT_TRUE(std::isfinite(s.max_dt));
  ASSERT_LT(s.fastest.real(), 0);
  EXPECT_LE(s.max_dt, 2.9 / std::abs(s.fastest));  // 2.9 bounds RK4's stability region
  EXPECT_LE(rk4_gain(s.fastest * s.max_dt), 1.0 + 1e-9);
  EXPECT_GT(s.max_dt, 0.1 / std::abs(s.fastest));
  // At the defaults (k2 = 190 kN/m) the shipped dt = 1 ms is stable.
  EXPECT_GT(rk4_stable_dt(m, m.defaults(), RoadSpec{}).max_dt, 1e-3);
}

// The case: series ISD with k2 = 5e6 at dt = 0.01 diverged (or worse, printed a number);
// now, with RK4 asked for, every driver refuses it before running, naming the fastest mode and the
// largest stable dt (Integrator::Auto runs CVODE there: test_cvode.cpp).
TEST(Rk4Stability, StepAboveTheLimitIsRefusedByEverySimulationDriver) {
  const isd::Model m = ref("series_isd");
  const std::vector<double> p = stiff_series(m);
  SimOptions o;
  o.integrator = Integrator::Rk4;
  o.dt_s = 0.01;
  o.duration_s = 10;
  o.transient_s = 1;
  const Rk4Stability s = rk4_stable_dt(m, p, RoadSpec{});
  ASSERT_LT(s.max_dt, o.dt_s);
  const RmsResult r = rms_simulation(m, p, RoadSpec{}, o);
  EXPECT_EQ(r.status, Status::Unsupported);
  EXPECT_EQ(r.reason, "step-too-large");
  EXPECT_NE(r.message.find("largest stable step"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("Hz"), std::string::npos) << r.message;
  EXPECT_EQ(simulate(m, p, RoadSpec{}, o).rms.reason, "step-too-large");
  const std::vector<RmsResult> b = rms_simulation_batch(m, {p, m.defaults()}, RoadSpec{}, o);
  EXPECT_EQ(b[0].reason, "step-too-large");
  EXPECT_TRUE(b[1].ok()) << b[1].message;  // the other member is unaffected
  // At the limit it runs.
  o.dt_s = 0.999 * s.max_dt;
  o.duration_s = 0.5;
  o.transient_s = 0;
  EXPECT_NE(rms_simulation(m, p, RoadSpec{}, o).reason, "step-too-large");
}
