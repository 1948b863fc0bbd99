// The random road: classes, validation, the held noise (the normal source itself: test_normal.cpp), and the PSD of a
// long seeded profile against the model's target within its chi-square band.
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"
#include "isd/reference/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

using namespace isd::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Wilson–Hilferty: the p-quantile of χ²_ν / ν, accurate to < 1e-3 for ν ≥ 50.
double chi2_over_nu_quantile(double z, double nu) {
  const double c = 2.0 / (9.0 * nu);
  return std::pow(1.0 - c + z * std::sqrt(c), 3.0);
}
}  // namespace

TEST(Road, ClassesAreFourfoldFromA) {
  EXPECT_DOUBLE_EQ(road_class_g0('A'), 16e-6);
  EXPECT_DOUBLE_EQ(road_class_g0('C'), 256e-6);
  EXPECT_DOUBLE_EQ(road_class_g0('c'), 256e-6);
  EXPECT_DOUBLE_EQ(road_class_g0('H'), 16e-6 * std::pow(4.0, 7));
  EXPECT_THROW(road_class_g0('I'), std::invalid_argument);
  EXPECT_THROW(road_class_g0('1'), std::invalid_argument);
}

TEST(Road, DefaultsAndDerivedConstants) {
  RoadSpec r;
  EXPECT_EQ(r.road_class, 'C');
  EXPECT_DOUBLE_EQ(r.g0(), 256e-6);
  EXPECT_NEAR(r.pole(), 2 * kPi * 0.01, 1e-15);
  EXPECT_NEAR(r.gain(), 2 * kPi * 0.1 * std::sqrt(256e-6 * 20), 1e-15);
  EXPECT_NEAR(r.stationary_variance(), r.gain() * r.gain() / (2 * r.pole()), 1e-18);
  r.g0_m3 = 1e-5;
  EXPECT_DOUBLE_EQ(r.g0(), 1e-5);
  // High-frequency asymptote 2 n0² s G0 v / f²: twice ISO 8608's Gq(n0) n0² v / f².
  RoadSpec iso;
  const double f = 50.0;
  const double iso_psd = iso.g0() * iso.n0_per_m * iso.n0_per_m * iso.speed_m_per_s / (f * f);
  EXPECT_NEAR(iso.displacement_psd_one_sided(f) / iso_psd, 2.0, 1e-6);
  iso.intensity_scale = 0.5;
  EXPECT_NEAR(iso.displacement_psd_one_sided(f) / iso_psd, 1.0, 1e-6);
}

TEST(Road, ValidateNamesTheBadField) {
  RoadSpec r;
  r.speed_m_per_s = 0;
  try {
    r.validate();
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speed"), std::string::npos);
  }
  r = RoadSpec{};
  r.f0_hz = -1;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r = RoadSpec{};
  r.road_class = 'Z';
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r.g0_m3 = 1e-4;  // an explicit G0 makes the class irrelevant
  EXPECT_NO_THROW(r.validate());
  r.intensity_scale = std::nan("");
  EXPECT_THROW(r.validate(), std::invalid_argument);
}

TEST(Road, WhiteNoiseHasVarianceOneOverDt) {
  const double dt = 1e-3;
  const auto w = white_noise(100000, dt, 7);
  double m2 = 0;
  for (double v : w) m2 += v * v;
  m2 /= static_cast<double>(w.size());
  EXPECT_NEAR(m2 * dt, 1.0, 0.02);
  EXPECT_EQ(w, white_noise(100000, dt, 7));
  EXPECT_THROW(white_noise(3, 0.0, 1), std::invalid_argument);
}

TEST(Road, ProfileIsTheSimulatorsRoad) {
  // simulate() starts recording at the end of the transient: its q must be road_profile's, shifted.
  isd::Model model(isd_reference_model("passive"));
  RoadSpec road;
  SimOptions o;
  o.duration_s = 1.0;
  o.transient_s = 0.5;
  o.dt_s = 1e-3;
  o.seed = 99;
  o.batches = 2;
  const auto th = simulate(model, model.defaults(), road, o);
  ASSERT_TRUE(th.rms.ok()) << th.rms.message;
  const auto q = road_profile(road, 1500, o.dt_s, o.seed);
  ASSERT_EQ(th.q.size(), 1000u);
  for (size_t k = 0; k < th.q.size(); ++k) ASSERT_EQ(th.q[k], q[500 + k]) << k;
}

TEST(Road, ProfileVarianceIsStationary) {
  // Starting from a stationary draw, the sample variance over many correlation times (1/a ≈ 16 s)
  // matches g²/(2a). With f0 = 0.5 Hz the correlation time is short enough for a fast test.
  RoadSpec road;
  road.f0_hz = 0.5;
  const double dt = 0.01;
  const auto q = road_profile(road, 400000, dt, 3);
  double m2 = 0;
  for (double v : q) m2 += v * v;
  m2 /= static_cast<double>(q.size());
  // 4000 s / (2 · 0.32 s correlation time) ≈ 6000 independent looks: ±4 % is > 3σ.
  EXPECT_NEAR(m2 / road.stationary_variance(), 1.0, 0.04);
}

// Welch estimate (Hann window, non-overlapping segments, so the segment periodograms are
// independent) at a few bins, against G(f) = 2g²/(a² + (2πf)²). For K averaged segments the
// estimate / truth is χ²_{2K}/(2K); the band below is its 99.9 % two-sided interval (±10 % here).
// The sampled held-noise scheme is an AR(1) whose PSD exceeds G(f) by about (πf dt)²/3; keeping
// f ≤ 10 Hz at dt = 5 ms bounds that bias by 0.8 %, well inside the band. The lowest bin is the
// 5th, where Hann leakage of the large power below f0 is < 0.5 %.
void check_welch(char road_class, std::uint64_t seed) {
  RoadSpec road;
  road.road_class = road_class;
  const double dt = 0.005;
  const size_t L = 1000, K = 1000;
  const auto q = road_profile(road, L * K, dt, seed);
  std::vector<double> win(L);
  double wss = 0;
  for (size_t i = 0; i < L; ++i) {
    win[i] = 0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(i) / static_cast<double>(L));
    wss += win[i] * win[i];
  }
  const double lo = chi2_over_nu_quantile(-3.29, 2.0 * K), hi = chi2_over_nu_quantile(3.29, 2.0 * K);
  for (int bin : {5, 10, 25, 50}) {  // 1, 2, 5, 10 Hz
    const double f = bin / (static_cast<double>(L) * dt);
    std::vector<std::complex<double>> tw(L);
    for (size_t i = 0; i < L; ++i)
      tw[i] = win[i] * std::polar(1.0, -2 * kPi * bin * static_cast<double>(i) / static_cast<double>(L));
    double acc = 0;
    for (size_t s = 0; s < K; ++s) {
      std::complex<double> X = 0;
      for (size_t i = 0; i < L; ++i) X += tw[i] * q[s * L + i];
      acc += std::norm(X);
    }
    const double psd = 2.0 * dt * acc / (static_cast<double>(K) * wss);  // one-sided, m²/Hz
    const double ratio = psd / road.displacement_psd_one_sided(f);
    EXPECT_GT(ratio, lo) << "class " << road_class << " f = " << f;
    EXPECT_LT(ratio, hi) << "class " << road_class << " f = " << f;
  }
}

TEST(Road, WelchPsdMatchesTargetClassC) { check_welch('C', 11); }
TEST(Road, WelchPsdMatchesTargetClassE) { check_welch('E', 12); }
