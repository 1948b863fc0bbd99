// rms_covariance_gradient: its RMS values are rms_covariance's (bit for bit), its derivatives agree
// with central differences of rms_covariance at random admissible points (seeded), and it refuses
// what rms_covariance refuses, with the same status and message.
#include "isd/generated/registry.h"
#include "isd/reference/reference.h"
#include "isd/sim/analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace isd::sim;

namespace {

isd::Model gen(const char* name) {
  const isd_model* m = isd_generated_model(name);
  if (m == nullptr) throw std::runtime_error(std::string("generated/ has no ") + name);
  return isd::Model(m);
}

/// Defaults perturbed by ±30 %; a zero default (eps, k3) drawn from its bounds (or [0, 1]).
std::vector<double> random_params(const isd::Model& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), P(0.05, 1.0);
  std::vector<double> p = m.defaults();
  for (int i = 0; i < m.n_params(); ++i) {
    const double lo = m->param_lo[i], hi = m->param_hi[i];
    if (p[static_cast<size_t>(i)] != 0)
      p[static_cast<size_t>(i)] *= 1 + 0.3 * U(rng);
    else
      p[static_cast<size_t>(i)] = std::isnan(hi) ? P(rng) : lo + P(rng) * (hi - lo);
  }
  return p;
}

class Gradient : public ::testing::TestWithParam<const char*> {};

TEST_P(Gradient, MatchesCentralDifferencesOfRmsCovariance) {
  const isd::Model m = gen(GetParam());
  const RoadSpec road;
  std::mt19937_64 rng(2026);
  int points = 0, nonzero = 0;
  for (int attempt = 0; attempt < 40 && points < 6; ++attempt) {
    const std::vector<double> p = random_params(m, rng);
    const RmsGradient g = rms_covariance_gradient(m, p, road);
    const RmsResult r = rms_covariance(m, p, road);
    ASSERT_EQ(g.value.status, r.status) << g.value.message << " / " << r.message;
    if (!r.ok()) continue;  // an unstable draw; not what this test is about
    ++points;
    ASSERT_EQ(g.value.rms.size(), r.rms.size());
    for (size_t o = 0; o < r.rms.size(); ++o)
      EXPECT_EQ(g.value.rms[o], r.rms[o]) << "output " << o << ": not bit-identical";
    const size_t np = p.size(), ny = r.rms.size();
    ASSERT_EQ(g.d_rms.size(), ny * np);
    for (size_t k = 0; k < np; ++k) {
      const double h = 1e-4 * std::fabs(p[k]);
      std::vector<double> pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      const RmsResult rp = rms_covariance(m, pp, road), rm = rms_covariance(m, pm, road);
      ASSERT_TRUE(rp.ok() && rm.ok()) << rp.message << rm.message;
      for (size_t o = 0; o < ny; ++o) {
        const double fd = (rp.rms[o] - rm.rms[o]) / (2 * h), exact = g.d_rms[o * np + k];
        // 1e-5 relative, with a floor on the natural scale rms/p: the covariance RMS is accurate to
        // ≈ 1e-12 relative (stiff tyre mode), so the difference carries ≈ 1e-12·rms/h = 1e-8·rms/p of
        // noise, and truncation (h/p)²·rms/p ≈ 1e-8·rms/p; some derivatives (SWS by k1) are that flat.
        const double floor = 5e-8 * r.rms[o] / std::fabs(p[k]);
        EXPECT_NEAR(exact, fd, 1e-5 * std::fabs(exact) + floor)
            << GetParam() << ": d " << m->output_names[o] << " / d " << m->param_names[k];
        nonzero += exact != 0;
      }
    }
  }
  EXPECT_EQ(points, 6) << "too few stable random points";
  EXPECT_GT(nonzero, 0);
}

TEST_P(Gradient, SubsetOfParametersGivesTheSameColumns) {
  const isd::Model m = gen(GetParam());
  const RoadSpec road;
  const std::vector<double> p = m.defaults();
  const RmsGradient all = rms_covariance_gradient(m, p, road);
  ASSERT_TRUE(all.ok()) << all.value.message;
  const std::vector<int> wrt = {m.param_index("c"), m.param_index("k1")};
  const RmsGradient sub = rms_covariance_gradient(m, p, road, wrt);
  ASSERT_TRUE(sub.ok());
  const size_t np = p.size(), ny = all.value.rms.size();
  ASSERT_EQ(sub.d_rms.size(), ny * 2);
  for (size_t o = 0; o < ny; ++o)
    for (size_t w = 0; w < 2; ++w) EXPECT_EQ(sub.d_rms[o * 2 + w], all.d_rms[o * np + static_cast<size_t>(wrt[w])]);
  EXPECT_THROW(rms_covariance_gradient(m, p, road, {static_cast<int>(np)}), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Shipped, Gradient, ::testing::Values("passive", "parallel_isd", "series_isd"));

TEST(GradientRefusals, UnstableAndInadmissibleDesignsAsRmsCovariance) {
  const isd::Model m = gen("series_isd");
  const RoadSpec road;
  std::vector<double> unstable = m.defaults();
  unstable[static_cast<size_t>(m.param_index("k1"))] = -40000;  // a negative spring: the body diverges
  std::vector<double> singular = m.defaults();
  singular[static_cast<size_t>(m.param_index("b"))] = 0;  // the series branch is singular
  for (const auto& p : {unstable, singular}) {
    const RmsResult r = rms_covariance(m, p, road);
    const RmsGradient g = rms_covariance_gradient(m, p, road);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(g.value.status, r.status);
    EXPECT_EQ(g.value.message, r.message);
    EXPECT_TRUE(g.d_rms.empty());
  }
  EXPECT_EQ(rms_covariance(m, unstable, road).status, Status::Unstable);
  EXPECT_EQ(rms_covariance(m, singular, road).status, Status::Inadmissible);
  EXPECT_THROW(rms_covariance_gradient(m, {1.0, 2.0}, road), std::invalid_argument);
}

TEST(GradientRefusals, ModelWithoutLinearPIsUnsupported) {
  // The hand-written references do not provide linear_p.
  const isd::Model m(isd_reference_model("series_isd"));
  ASSERT_EQ(m->linear_p, nullptr);
  const RmsGradient g = rms_covariance_gradient(m, m.defaults(), RoadSpec{});
  EXPECT_EQ(g.value.status, Status::Unsupported);
  EXPECT_NE(g.value.message.find("linear_p"), std::string::npos) << g.value.message;
}

}  // namespace
