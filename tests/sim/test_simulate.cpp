// RK4 simulation under the held-noise road: agreement with the exact covariance, divergence
// reports, the batched simulator against the scalar one, reproducibility, time histories.
#include "isd/reference/reference.h"
#include "isd/sim/analysis.h"
#include "isd/support/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

using namespace isd::sim;

namespace {
const char* const kModels[] = {"passive", "parallel_isd", "series_isd"};
isd::Model ref(const char* name) { return isd::Model(isd_reference_model(name)); }
}  // namespace

TEST(StudentT, QuantilesMatchTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706204736, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.302652730, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.776445105, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 19), 2.093024054, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.95, 30), 1.697260887, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.025, 9), -2.262157163, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 100000), 1.959986, 1e-5);  // → the normal quantile
  EXPECT_THROW(student_t_quantile(0.975, 0), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(1.0, 3), std::invalid_argument);
}

TEST(RmsSimulation, LinearModelsAgreeWithTheCovarianceWithinTheInterval) {
  // eps = 0: the covariance RMS is exact, the simulation's 95 % interval should hold it. The
  // discretisation bias at dt = 1 ms is far below the interval (< 0.1 %).
  SimOptions o;
  o.duration_s = 600;
  o.seed = 31;
  for (const char* name : kModels) {
    const auto m = ref(name);
    const auto c = rms_covariance(m, m.defaults(), RoadSpec{});
    const auto s = rms_simulation(m, m.defaults(), RoadSpec{}, o);
    ASSERT_TRUE(c.ok() && s.ok()) << c.message << s.message;
    EXPECT_EQ(s.method, RmsMethod::Simulation);
    for (int k = 0; k < 3; ++k) {
      const size_t i = static_cast<size_t>(k);
      EXPECT_GT(s.ci95[i], 0.0);
      EXPECT_LT(s.ci95[i], 0.05 * c.rms[i]);  // the interval is informative
      EXPECT_NEAR(s.rms[i], c.rms[i], s.ci95[i]) << name << " " << m.output_names()[i];
    }
  }
}

TEST(RmsSimulation, SameSeedIsBitIdenticalOtherSeedDiffers) {
  const auto m = ref("series_isd");
  SimOptions o;
  o.duration_s = 20;
  const auto a = rms_simulation(m, m.defaults(), RoadSpec{}, o);
  const auto b = rms_simulation(m, m.defaults(), RoadSpec{}, o);
  o.seed = 2;
  const auto c = rms_simulation(m, m.defaults(), RoadSpec{}, o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a.rms, b.rms);
  EXPECT_EQ(a.ci95, b.ci95);
  for (int k = 0; k < 3; ++k) EXPECT_NE(a.rms[static_cast<size_t>(k)], c.rms[static_cast<size_t>(k)]);
}

// A linear design that is unstable is refused before any step, by the covariance method's test
// (#32: simulation RMS refuses what covariance refuses), with the eigenvalue that says why.
TEST(RmsSimulation, HugeNegativeSpringIsRefusedQuicklyAsUnstable) {
  const auto m = ref("passive");
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("k1"))] = -1e7;
  SimOptions o;
  o.duration_s = 1e4;  // would be 10 M steps if it did not stop
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = rms_simulation(m, p, RoadSpec{}, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, Status::Unstable);
  EXPECT_NE(r.message.find("eigenvalue"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("Re >= 0"), std::string::npos) << r.message;
  EXPECT_TRUE(r.rms.empty());
  EXPECT_LT(secs, 0.5);
}

TEST(RmsSimulation, StepBudgetAndBadOptions) {
  const auto m = ref("passive");
  SimOptions o;
  o.max_steps = 1000;
  const auto r = rms_simulation(m, m.defaults(), RoadSpec{}, o);
  EXPECT_EQ(r.status, Status::Unsupported);
  EXPECT_NE(r.message.find("max_steps"), std::string::npos) << r.message;
  SimOptions bad;
  bad.dt_s = 0;
  EXPECT_THROW(rms_simulation(m, m.defaults(), RoadSpec{}, bad), std::invalid_argument);
  bad = SimOptions{};
  bad.batches = 1;
  EXPECT_THROW(rms_simulation(m, m.defaults(), RoadSpec{}, bad), std::invalid_argument);
}

TEST(RmsSimulationBatch, EachMemberEqualsTheScalarSimulation) {
  // 70 members: two chunks (64 + 6), one inadmissible and one diverging member among them.
  const auto m = ref("series_isd");
  std::vector<std::vector<double>> ps;
  for (int i = 0; i < 70; ++i) {
    auto p = m.defaults();
    p[static_cast<size_t>(m.param_index("k1"))] = 10000 + 200.0 * i;
    p[static_cast<size_t>(m.param_index("c"))] = 800 + 15.0 * i;
    p[static_cast<size_t>(m.param_index("eps"))] = (i % 3) / 2.0;
    p[static_cast<size_t>(m.param_index("k3"))] = 1e7;
    ps.push_back(p);
  }
  ps[5][static_cast<size_t>(m.param_index("b"))] = 0;       // inadmissible
  ps[66][static_cast<size_t>(m.param_index("k1"))] = -1e7;  // unstable (eps = 0): refused
  SimOptions o;
  o.duration_s = 10;
  o.seed = 8;
  const auto batch = rms_simulation_batch(m, ps, RoadSpec{}, o);
  ASSERT_EQ(batch.size(), ps.size());
  EXPECT_EQ(batch[5].status, Status::Inadmissible);
  EXPECT_EQ(batch[66].status, Status::Unstable);
  for (size_t i = 0; i < ps.size(); ++i) {
    const auto s = rms_simulation(m, ps[i], RoadSpec{}, o);
    ASSERT_EQ(batch[i].status, s.status) << i << ": " << batch[i].message << " / " << s.message;
    if (!s.ok()) {
      EXPECT_EQ(batch[i].message, s.message);
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const size_t j = static_cast<size_t>(k);
      EXPECT_NEAR(batch[i].rms[j], s.rms[j], 1e-12 * s.rms[j]) << i;
      EXPECT_NEAR(batch[i].ci95[j], s.ci95[j], 1e-9 * s.ci95[j]) << i;
    }
  }
}

TEST(Simulate, HistoryIsDecimatedAndItsRmsIsTheSimulationRms) {
  const auto m = ref("parallel_isd");
  SimOptions o;
  o.duration_s = 2.0;
  o.dt_s = 1e-3;
  o.seed = 4;
  const auto th = simulate(m, m.defaults(), RoadSpec{}, o, 10);
  ASSERT_TRUE(th.rms.ok()) << th.rms.message;
  ASSERT_EQ(th.t.size(), 200u);
  EXPECT_EQ(th.q.size(), 200u);
  ASSERT_EQ(th.y.size(), 3u);
  EXPECT_EQ(th.y[1].size(), 200u);
  EXPECT_DOUBLE_EQ(th.t[0], 0.0);
  EXPECT_NEAR(th.t[1], 0.01, 1e-15);
  const auto r = rms_simulation(m, m.defaults(), RoadSpec{}, o);
  // simulate() runs the generic loop, rms_simulation() the model's fused kernel (compiled for this
  // machine, with fused multiply-adds): the same trajectory to rounding.
  ASSERT_EQ(th.rms.rms.size(), r.rms.size());
  for (size_t i = 0; i < r.rms.size(); ++i) EXPECT_NEAR(th.rms.rms[i], r.rms[i], 1e-12 * r.rms[i]) << i;
  // Every 10th sample of the same trajectory: its mean square is close to the full-rate one.
  double m2 = 0;
  for (double v : th.y[1]) m2 += v * v;
  EXPECT_NEAR(std::sqrt(m2 / 200.0), r.rms[1], 0.1 * r.rms[1]);
  EXPECT_THROW(simulate(m, m.defaults(), RoadSpec{}, o, 0), std::invalid_argument);
}

TEST(RmsSimulation, ALongRunReportsItsProgressInOrder) {
  // What `isd simulate` and `isd rms --method simulation` print their progress lines from
  // (isd/support/progress.h): fractions in (0, 1), increasing, from the simulating thread only.
  const auto m = ref("passive");
  SimOptions o;
  o.duration_s = 100;  // 105 000 steps of 1 ms with the transient: a report every 16 384 steps
  std::vector<double> seen;
  {
    isd::support::ProgressScope scope([&](double f) { seen.push_back(f); });
    ASSERT_TRUE(rms_simulation(m, m.defaults(), RoadSpec{}, o).ok());
  }
  ASSERT_GE(seen.size(), 5u);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_GE(seen[i], 0.0);
    EXPECT_LT(seen[i], 1.0);
    if (i > 0) {
      EXPECT_GT(seen[i], seen[i - 1]);
    }
  }
  EXPECT_GT(seen.back(), 0.8);
}
