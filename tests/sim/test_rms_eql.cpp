// Equivalent linearisation: the fixed point of the cubic spring is k_eq = k1 + 3 eps k3 σx², it
// reduces to the covariance for a linear spring, and it is close to simulation when strongly nonlinear.
#include "isd/reference/reference.h"
#include "isd/sim/analysis.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace isd::sim;

namespace {
const char* const kModels[] = {"passive", "parallel_isd", "series_isd"};
isd::Model ref(const char* name) { return isd::Model(isd_reference_model(name)); }
std::vector<double> cubic(const isd::Model& m, double k3) {
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("eps"))] = 1.0;
  p[static_cast<size_t>(m.param_index("k3"))] = k3;
  return p;
}
}  // namespace

TEST(RmsEquivalentLinearization, LinearSpringGivesTheCovariance) {
  for (const char* name : kModels) {
    const auto m = ref(name);
    const auto e = rms_equivalent_linearization(m, m.defaults(), RoadSpec{});
    const auto c = rms_covariance(m, m.defaults(), RoadSpec{});
    ASSERT_TRUE(e.ok() && c.ok()) << e.message << c.message;
    EXPECT_EQ(e.method, RmsMethod::EquivalentLinearization);
    EXPECT_LE(e.iterations, 2);
    for (int o = 0; o < 3; ++o)
      EXPECT_NEAR(e.rms[static_cast<size_t>(o)], c.rms[static_cast<size_t>(o)], 1e-9 * c.rms[static_cast<size_t>(o)]);
  }
}

TEST(RmsEquivalentLinearization, CubicSpringFixedPointIsK1PlusThreeEpsK3SigmaSquared) {
  // At the fixed point the linear model with k1' = k1 + 3 eps k3 σ², σ² = var(x1 − x2) = SWS²,
  // and eps = 0 has exactly the equivalent linearisation's covariance.
  for (const char* name : kModels) {
    const auto m = ref(name);
    const auto p = cubic(m, 3e7);
    const auto e = rms_equivalent_linearization(m, p, RoadSpec{});
    ASSERT_TRUE(e.ok()) << e.message;
    EXPECT_GT(e.iterations, 2);
    auto lin = p;
    const double sigma2 = e.rms[1] * e.rms[1];
    lin[static_cast<size_t>(m.param_index("k1"))] += 3.0 * 1.0 * 3e7 * sigma2;
    lin[static_cast<size_t>(m.param_index("eps"))] = 0.0;
    const auto c = rms_covariance(m, lin, RoadSpec{});
    ASSERT_TRUE(c.ok());
    for (int o = 0; o < 3; ++o)
      EXPECT_NEAR(e.rms[static_cast<size_t>(o)], c.rms[static_cast<size_t>(o)], 1e-7 * c.rms[static_cast<size_t>(o)])
          << name << " output " << o;
    // ... and it really is nonlinear: the stiffened spring changes BA by far more than the tolerance.
    const auto c0 = rms_covariance(m, m.defaults(), RoadSpec{});
    EXPECT_GT(e.rms[0] / c0.rms[0], 1.2) << name;
  }
}

TEST(RmsEquivalentLinearization, CloseToSimulationForAStrongCubicSpring) {
  // k3 = 2e7 N/m³ with σx ≈ 1.6 cm doubles the effective stiffness: strongly nonlinear. Gaussian
  // closure is an approximation, so the check is "within a few percent" plus the simulation's CI.
  SimOptions o;
  o.duration_s = 400;
  o.seed = 2025;
  for (const char* name : kModels) {
    const auto m = ref(name);
    const auto p = cubic(m, 2e7);
    const auto e = rms_equivalent_linearization(m, p, RoadSpec{});
    const auto s = rms_simulation(m, p, RoadSpec{}, o);
    ASSERT_TRUE(e.ok() && s.ok()) << e.message << s.message;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(e.rms[static_cast<size_t>(k)], s.rms[static_cast<size_t>(k)],
                  0.05 * s.rms[static_cast<size_t>(k)] + s.ci95[static_cast<size_t>(k)])
          << name << " output " << m.output_names()[static_cast<size_t>(k)];
  }
}

TEST(RmsEquivalentLinearization, ReportsNonConvergenceAndInstability) {
  const auto m = ref("series_isd");
  EqlOptions one;
  one.max_iterations = 1;
  one.tolerance = 1e-14;
  const auto r = rms_equivalent_linearization(m, cubic(m, 3e7), RoadSpec{}, one);
  EXPECT_EQ(r.status, Status::Diverged);
  EXPECT_NE(r.message.find("did not converge"), std::string::npos) << r.message;
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("c"))] = -2000;
  EXPECT_EQ(rms_equivalent_linearization(m, p, RoadSpec{}).status, Status::Unstable);
  EXPECT_THROW(rms_equivalent_linearization(m, p, RoadSpec{}, EqlOptions{0, 1e-10}), std::invalid_argument);
}
