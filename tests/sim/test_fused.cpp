// The fused road kernels (isd_model::simulate_road / simulate_road_batch) against the generic
// simulator: the same model table with the kernels set to NULL is what the simulator runs
// without them, so the two paths are compared on identical rhs/outputs code.
#include "isd/generated/registry.h"
#include "isd/reference/reference.h"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

using namespace isd::sim;

namespace {

struct Pair {
  isd::Model fused, generic;
  std::shared_ptr<isd_model> table;  // the copy without kernels
};

Pair pair_of(const isd_model* m) {
  auto copy = std::make_shared<isd_model>(*m);
  copy->simulate_road = nullptr;
  copy->simulate_road_batch = nullptr;
  return {isd::Model(m), isd::Model(copy.get()), copy};
}

std::vector<const isd_model*> all_models() {
  std::vector<const isd_model*> out;
  for (const char* n : {"passive", "parallel_isd", "series_isd"}) {
    out.push_back(isd_reference_model(n));
    out.push_back(isd_generated_model(n));
  }
  return out;
}

void expect_same(const RmsResult& a, const RmsResult& b, double rel, const std::string& what) {
  ASSERT_EQ(a.status, b.status) << what << ": " << a.message << " / " << b.message;
  if (!a.ok()) {
    EXPECT_EQ(a.message, b.message) << what;
    return;
  }
  ASSERT_EQ(a.rms.size(), b.rms.size());
  for (size_t k = 0; k < a.rms.size(); ++k) {
    EXPECT_NEAR(a.rms[k], b.rms[k], rel * std::fabs(b.rms[k])) << what << " output " << k;
    EXPECT_NEAR(a.ci95[k], b.ci95[k], 1e3 * rel * std::fabs(b.ci95[k])) << what << " ci " << k;
  }
}

// A nonlinear, off-default design: the cubic spring is active, so the test is not only linear.
std::vector<double> nonlinear_design(const isd::Model& m) {
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("eps"))] = 0.7;
  p[static_cast<size_t>(m.param_index("k3"))] = 2e6;
  return p;
}

}  // namespace

TEST(FusedKernel, EveryShippedModelProvidesBoth) {
  for (const isd_model* m : all_models()) {
    ASSERT_NE(m, nullptr);
    EXPECT_NE(m->simulate_road, nullptr) << m->name;
    EXPECT_NE(m->simulate_road_batch, nullptr) << m->name;
  }
}

TEST(FusedKernel, ScalarEqualsTheGenericLoop) {
  SimOptions o;
  o.duration_s = 13.7;  // not a multiple of the noise block: segments cut at blocks and batches
  o.transient_s = 1.3;
  o.batches = 7;
  o.seed = 11;
  for (const isd_model* raw : all_models()) {
    const Pair pr = pair_of(raw);
    for (const auto& p : {pr.fused.defaults(), nonlinear_design(pr.fused)}) {
      const auto a = rms_simulation(pr.fused, p, RoadSpec{}, o);
      const auto b = rms_simulation(pr.generic, p, RoadSpec{}, o);
      ASSERT_TRUE(b.ok()) << b.message;
      expect_same(a, b, 1e-12, raw->name);
    }
  }
}

TEST(FusedKernel, BatchEqualsTheGenericBatchWithDivergingAndInadmissibleMembers) {
  SimOptions o;
  o.duration_s = 6.1;
  o.transient_s = 0.9;
  o.batches = 5;
  o.seed = 21;
  for (const isd_model* raw : all_models()) {
    const Pair pr = pair_of(raw);
    const isd::Model& m = pr.fused;
    std::vector<std::vector<double>> ps;
    for (int i = 0; i < 70; ++i) {  // two chunks (64 + 6)
      auto p = m.defaults();
      p[static_cast<size_t>(m.param_index("k1"))] = 9000 + 250.0 * i;
      p[static_cast<size_t>(m.param_index("c"))] = 700 + 20.0 * i;
      p[static_cast<size_t>(m.param_index("eps"))] = (i % 3) / 2.0;
      p[static_cast<size_t>(m.param_index("k3"))] = 1e7;
      ps.push_back(p);
    }
    ps[3][static_cast<size_t>(m.param_index("m1"))] = 0;  // inadmissible: no mass at all
    ps[3][static_cast<size_t>(m.param_index("m2"))] = 0;
    // Members with eps = 0 (i % 3 == 0) and a negative spring diverge (with eps > 0 the cubic
    // spring would catch them in a second equilibrium).
    ps[9][static_cast<size_t>(m.param_index("k1"))] = -1e7;   // diverges early
    ps[12][static_cast<size_t>(m.param_index("k1"))] = -2e4;  // diverges later, at another step
    ps[66][static_cast<size_t>(m.param_index("k1"))] = -1e7;  // in the second chunk
    const auto a = rms_simulation_batch(m, ps, RoadSpec{}, o);
    const auto b = rms_simulation_batch(pr.generic, ps, RoadSpec{}, o);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a[3].status, Status::Inadmissible) << raw->name;
    EXPECT_EQ(a[9].status, Status::Diverged) << raw->name;
    EXPECT_EQ(a[12].status, Status::Diverged) << raw->name;
    EXPECT_NE(a[9].message, a[12].message) << raw->name;
    EXPECT_EQ(a[66].status, Status::Diverged) << raw->name;
    for (size_t i = 0; i < a.size(); ++i) expect_same(a[i], b[i], 1e-12, std::string(raw->name) + " #" + std::to_string(i));
    // And each member equals its own scalar (fused) run: the common road is the scalar road.
    for (size_t i : {size_t{0}, size_t{12}, size_t{42}, size_t{69}})
      expect_same(a[i], rms_simulation(m, ps[i], RoadSpec{}, o), 1e-12, std::string(raw->name) + " scalar #" + std::to_string(i));
  }
}

TEST(FusedKernel, ReportsTheStepAndStateOfDivergence) {
  // Called directly: the kernel stops after the step that leaves the bounds, z holds that state.
  const isd_model* m = isd_generated_model("passive");
  const isd::Model model(m);
  auto p = model.defaults();
  p[static_cast<size_t>(model.param_index("k1"))] = -1e7;
  const auto pr = isd::prepare(model, p);
  std::vector<double> w(5000), z(static_cast<size_t>(m->n_states) + 1, 0.0);
  NormalSource src(5);
  src.fill(w.data(), w.size(), std::sqrt(1000.0));
  z.back() = 0.01;
  const size_t done = m->simulate_road(pr.cache.data(), z.data(), w.data(), w.size(), 1e-3, 0.6, 0.05, 1e6, nullptr, nullptr);
  ASSERT_LT(done, w.size());
  bool out = false;
  for (int j = 0; j < m->n_states; ++j) out |= !(std::fabs(z[static_cast<size_t>(j)]) <= 1e6);
  EXPECT_TRUE(out);
  // Re-running exactly `done` steps from the start stays inside the bounds.
  std::fill(z.begin(), z.end(), 0.0);
  z.back() = 0.01;
  EXPECT_EQ(m->simulate_road(pr.cache.data(), z.data(), w.data(), done, 1e-3, 0.6, 0.05, 1e6, nullptr, nullptr), done);
}

TEST(FusedKernel, RecordsSumsOnlyWhenAsked) {
  const isd_model* m = isd_reference_model("series_isd");
  const isd::Model model(m);
  const auto pr = isd::prepare(model, model.defaults());
  std::vector<double> w(300), z(6, 0.0), sy(3, 1.0), sy2(3, 2.0);
  NormalSource src(9);
  src.fill(w.data(), w.size(), std::sqrt(1000.0));
  ASSERT_EQ(m->simulate_road(pr.cache.data(), z.data(), w.data(), w.size(), 1e-3, 0.6, 0.05, 1e6, nullptr, nullptr), w.size());
  std::vector<double> z2(6, 0.0);
  ASSERT_EQ(m->simulate_road(pr.cache.data(), z2.data(), w.data(), w.size(), 1e-3, 0.6, 0.05, 1e6, sy.data(), sy2.data()),
            w.size());
  // Recording does not change the trajectory (to rounding: with -march=native the compiler may
  // contract the two variants' arithmetic into fused multiply-adds differently).
  for (size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(z[i], z2[i], 1e-13 * (1 + std::abs(z[i]))) << i;
  for (int o = 0; o < 3; ++o) {
    EXPECT_NE(sy[static_cast<size_t>(o)], 1.0);
    EXPECT_GT(sy2[static_cast<size_t>(o)], 2.0);  // += Σ y², from the caller's value
  }
}
