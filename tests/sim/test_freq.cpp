// Frequency responses on small hand-written models (tests/sim/test_freq_models.h): the linear
// response against closed forms and a dense solve, the three methods against each other, peaks
// against the derived resonance, and the failure statuses.
#include "isd/sim/freq.h"
#include "test_freq_models.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <random>

namespace {

using isd::Model;
using isd::sim::FreqMethod;
using isd::sim::FreqOptions;
using isd::sim::Status;
using cd = std::complex<double>;
constexpr double kTwoPi = 6.283185307179586476925286766559;

Model oscillator() { return Model(&freq_test::oscillator_model); }

std::vector<double> osc_params(double m, double k, double k3, double c, double alpha, double b, double zmax = 0) {
  return {m, k, k3, c, alpha, b, zmax};
}

// X/Q of the oscillator, from its equation of motion (see test_freq_models.h).
cd osc_x_over_q(const std::vector<double>& p, double omega) {
  using namespace freq_test;
  const cd jw(0.0, omega);
  return (p[kK] + jw * p[kC] * p[kAlpha] - omega * omega * p[kB]) /
         (p[kK] + jw * p[kC] - omega * omega * (p[kM] + p[kB]));
}

double rel_err(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(FreqMethodNames, RoundTripAndRejectUnknown) {
  for (FreqMethod m : {FreqMethod::Linear, FreqMethod::HarmonicBalance, FreqMethod::SineDwell})
    EXPECT_EQ(isd::sim::parse_freq_method(isd::sim::to_string(m)), m);
  EXPECT_STREQ(isd::sim::to_string(FreqMethod::HarmonicBalance), "harmonic-balance");
  EXPECT_THROW(isd::sim::parse_freq_method("Linear"), std::invalid_argument);
  EXPECT_THROW(isd::sim::parse_freq_method(""), std::invalid_argument);
}

TEST(LogSpace, EndPointsAndConstantRatio) {
  const auto f = isd::sim::log_space(0.1, 100.0, 31);
  ASSERT_EQ(f.size(), 31u);
  EXPECT_EQ(f.front(), 0.1);
  EXPECT_EQ(f.back(), 100.0);
  for (size_t i = 1; i < f.size(); ++i) EXPECT_NEAR(f[i] / f[i - 1], std::pow(10.0, 0.1), 1e-12);
  EXPECT_THROW(isd::sim::log_space(0.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(isd::sim::log_space(2.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(isd::sim::log_space(1.0, 2.0, 1), std::invalid_argument);
}

TEST(LinearResponse, OscillatorMatchesClosedFormForEveryOutput) {
  // α = 1 and b > 0: the road's velocity and acceleration enter both f and h.
  const auto p = osc_params(300, 20000, 0, 1500, 1.0, 40.0);
  const auto f = isd::sim::log_space(0.05, 50.0, 57);
  const auto h = isd::sim::linear_response(oscillator(), p, f);
  ASSERT_EQ(h.size(), 4u);
  for (size_t i = 0; i < f.size(); ++i) {
    const double w = kTwoPi * f[i];
    const cd x = osc_x_over_q(p, w);
    const cd expected[4] = {x, x - 1.0, -w * w * x, p[freq_test::kK] * (x - 1.0)};
    for (int o = 0; o < 4; ++o)
      EXPECT_LT(std::abs(h[o][i] - expected[o]), 1e-11 * std::abs(expected[o]) + 1e-14)
          << "output " << o << " f " << f[i];
  }
}

TEST(LinearResponse, HessenbergSolveMatchesDenseSolveOnRandomSystem) {
  // A random stable 6-state system with all three input columns and a direct feed-through: the
  // Hessenberg path must equal C (jωI − A)⁻¹ B(jω) + D(jω) by a dense complex LU.
  using namespace freq_test;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> p(kSsParams);
  for (double& v : p) v = uni(rng);
  for (int i = 0; i < kSsN; ++i) p[kSsA + i * kSsN + i] -= 4.0;  // Gershgorin: every eigenvalue has Re < −0
  const Model model(&statespace_model());
  const std::vector<double> f = {0.0, 0.01, 0.3, 1.0, 7.0, 100.0};
  const auto h = isd::sim::linear_response(model, p, f);
  using RM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RM A = Eigen::Map<const RM>(p.data() + kSsA, kSsN, kSsN), B = Eigen::Map<const RM>(p.data() + kSsB, kSsN, 3),
           C = Eigen::Map<const RM>(p.data() + kSsC, kSsNy, kSsN), D = Eigen::Map<const RM>(p.data() + kSsD, kSsNy, 3);
  for (size_t i = 0; i < f.size(); ++i) {
    const double w = kTwoPi * f[i];
    const cd jw(0.0, w);
    const Eigen::MatrixXcd M = jw * Eigen::MatrixXcd::Identity(kSsN, kSsN) - A.cast<cd>();
    const Eigen::VectorXcd b = B.col(0).cast<cd>() + jw * B.col(1).cast<cd>() - w * w * B.col(2).cast<cd>();
    const Eigen::VectorXcd d = D.col(0).cast<cd>() + jw * D.col(1).cast<cd>() - w * w * D.col(2).cast<cd>();
    const Eigen::VectorXcd y = C.cast<cd>() * M.partialPivLu().solve(b) + d;
    for (int o = 0; o < kSsNy; ++o) EXPECT_LT(std::abs(h[o][i] - y(o)), 1e-12 * (1.0 + std::abs(y(o)))) << f[i];
  }
}

TEST(FreqResponse, LinearMethodIsTheModulus) {
  const auto p = osc_params(300, 20000, 0, 1500, 1.0, 0.0);
  const auto f = isd::sim::log_space(0.1, 20.0, 40);
  const auto r = isd::sim::freq_response(oscillator(), p, f, FreqMethod::Linear);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.method, FreqMethod::Linear);
  EXPECT_EQ(r.frequency_hz, f);
  ASSERT_EQ(r.magnitude.size(), 4u);
  for (size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(r.magnitude[0][i], std::abs(osc_x_over_q(p, kTwoPi * f[i])), 1e-12);
}

// The nonlinear methods must reproduce the linear response when the model is linear.
class LinearAgreement : public ::testing::TestWithParam<FreqMethod> {};

TEST_P(LinearAgreement, OscillatorWithoutCubicTerm) {
  const auto p = osc_params(300, 20000, 0, 1500, 1.0, 25.0);
  const auto f = isd::sim::log_space(0.2, 15.0, 17);
  const auto lin = isd::sim::freq_response(oscillator(), p, f, FreqMethod::Linear);
  FreqOptions opt;
  opt.amplitude_m = 0.05;
  const auto r = isd::sim::freq_response(oscillator(), p, f, GetParam(), opt);
  ASSERT_TRUE(r.ok()) << r.message;
  for (int o = 0; o < 4; ++o)
    for (size_t i = 0; i < f.size(); ++i)
      EXPECT_LT(rel_err(r.magnitude[o][i], lin.magnitude[o][i]), 1e-3) << "output " << o << " f " << f[i];
}

TEST_P(LinearAgreement, RandomSixStateSystem) {
  using namespace freq_test;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> p(kSsParams);
  for (double& v : p) v = uni(rng);
  for (int i = 0; i < kSsN; ++i) p[kSsA + i * kSsN + i] -= 3.0;
  const Model model(&statespace_model());
  const auto f = isd::sim::log_space(0.05, 3.0, 9);
  const auto lin = isd::sim::freq_response(model, p, f, FreqMethod::Linear);
  const auto r = isd::sim::freq_response(model, p, f, GetParam());
  ASSERT_TRUE(r.ok()) << r.message;
  for (int o = 0; o < kSsNy; ++o)
    for (size_t i = 0; i < f.size(); ++i)
      EXPECT_LT(rel_err(r.magnitude[o][i], lin.magnitude[o][i]), 1e-3) << "output " << o << " f " << f[i];
}

INSTANTIATE_TEST_SUITE_P(NonlinearMethods, LinearAgreement,
                         ::testing::Values(FreqMethod::HarmonicBalance, FreqMethod::SineDwell),
                         [](const auto& param_info) {
                           return param_info.param == FreqMethod::SineDwell ? "SineDwell" : "HarmonicBalance";
                         });

TEST(FreqResponse, HarmonicBalanceAgreesWithSineDwellWhenTheCubicMatters) {
  // A hardening spring, k3 = 1e7 N/m³ at A = 0.05 m: near resonance the deflection is ~0.05 m, where
  // k3 z² is comparable to k. The damping keeps the response single-valued, so both methods land on
  // the same (only) periodic orbit.
  const auto p = osc_params(300, 20000, 1e7, 3000, 1.0, 0.0);
  const auto f = isd::sim::log_space(0.3, 6.0, 15);
  FreqOptions opt;
  opt.amplitude_m = 0.05;
  const auto hb = isd::sim::freq_response(oscillator(), p, f, FreqMethod::HarmonicBalance, opt);
  const auto sd = isd::sim::freq_response(oscillator(), p, f, FreqMethod::SineDwell, opt);
  const auto lin = isd::sim::freq_response(oscillator(), p, f, FreqMethod::Linear, opt);
  ASSERT_TRUE(hb.ok()) << hb.message;
  ASSERT_TRUE(sd.ok()) << sd.message;
  double max_nonlinear_effect = 0.0;
  for (int o : {1, 3})  // Z and F: the quantities the single harmonic describes best
    for (size_t i = 0; i < f.size(); ++i) {
      EXPECT_LT(rel_err(hb.magnitude[o][i], sd.magnitude[o][i]), 0.03) << "output " << o << " f " << f[i];
      max_nonlinear_effect = std::max(max_nonlinear_effect, rel_err(hb.magnitude[o][i], lin.magnitude[o][i]));
    }
  EXPECT_GT(max_nonlinear_effect, 0.2) << "the cubic term should change the response noticeably";
}

TEST(FreqResponse, HarmonicBalanceColdStartReachesAStronglyBentResonance) {
  // Lighter damping: the hardening resonance bends far to the right, and at 3 Hz the only orbit has
  // about twice the linear deflection. Newton from the linear solution fails there; the frequency
  // ramp from below the mode must find the orbit that the simulation settles on.
  const auto p = osc_params(300, 20000, 1e7, 1000, 1.0, 0.0);
  FreqOptions opt;
  opt.amplitude_m = 0.05;
  const auto hb = isd::sim::freq_response(oscillator(), p, {3.0}, FreqMethod::HarmonicBalance, opt);
  const auto sd = isd::sim::freq_response(oscillator(), p, {3.0}, FreqMethod::SineDwell, opt);
  const auto lin = isd::sim::freq_response(oscillator(), p, {3.0}, FreqMethod::Linear, opt);
  ASSERT_TRUE(hb.ok()) << hb.message;
  ASSERT_TRUE(sd.ok()) << sd.message;
  const int z = 1;
  EXPECT_GT(sd.magnitude[z][0], 1.8 * lin.magnitude[z][0]);
  EXPECT_LT(rel_err(hb.magnitude[z][0], sd.magnitude[z][0]), 0.04);
}

TEST(FindPeaks, OneDofResonanceAtTheDerivedFrequencies) {
  // Skyhook oscillator (α = 0, b = 0): X/Q = ωn² / (ωn² − ω² + 2jζωnω). |X/Q|² has its maximum
  // where d/dω[(ωn² − ω²)² + 4ζ²ωn²ω²] = 0, i.e. ω = ωn √(1 − 2ζ²); |ẍ/Q| = ω²|X/Q| peaks at
  // ω = ωn / √(1 − 2ζ²).
  const double m = 300, k = 20000, c = 1500;
  const double wn = std::sqrt(k / m), zeta = c / (2.0 * std::sqrt(k * m));
  const auto p = osc_params(m, k, 0, c, 0.0, 0.0);
  const auto f = isd::sim::log_space(0.1, 10.0, 120);
  const auto r = isd::sim::freq_response(oscillator(), p, f, FreqMethod::Linear);
  ASSERT_TRUE(r.ok());
  const auto px = isd::sim::find_peaks(f, r.magnitude[0]);
  const auto pa = isd::sim::find_peaks(f, r.magnitude[2]);
  ASSERT_EQ(px.size(), 1u);
  ASSERT_EQ(pa.size(), 1u);
  const double fx = wn * std::sqrt(1.0 - 2.0 * zeta * zeta) / kTwoPi;
  const double fa = wn / std::sqrt(1.0 - 2.0 * zeta * zeta) / kTwoPi;
  EXPECT_LT(rel_err(px[0].frequency_hz, fx), 0.005);
  EXPECT_LT(rel_err(pa[0].frequency_hz, fa), 0.005);
  const double peak_x = 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));  // |X/Q| at its maximum
  EXPECT_LT(rel_err(px[0].magnitude, peak_x), 0.005);
}

TEST(FindPeaks, ParabolaVertexIsExactAndEdgesAreNotPeaks) {
  // y = 5 − (ln f − ln 2)² sampled unevenly: the vertex is recovered exactly.
  const std::vector<double> f = {1.0, 1.7, 2.3, 3.1, 5.0};
  std::vector<double> y;
  for (double v : f) y.push_back(5.0 - std::pow(std::log(v) - std::log(2.0), 2));
  const auto pk = isd::sim::find_peaks(f, y);
  ASSERT_EQ(pk.size(), 1u);
  EXPECT_NEAR(pk[0].frequency_hz, 2.0, 1e-12);
  EXPECT_NEAR(pk[0].magnitude, 5.0, 1e-12);
  EXPECT_TRUE(isd::sim::find_peaks({1, 2, 3}, {3, 2, 1}).empty());
  EXPECT_TRUE(isd::sim::find_peaks({1, 2, 3}, {1, 1, 1}).empty());
  EXPECT_EQ(isd::sim::find_peaks({1, 2, 3, 4, 5}, {0, 2, 1, 3, 0}).size(), 2u);
  EXPECT_THROW(isd::sim::find_peaks({1, 2}, {1}), std::invalid_argument);
  EXPECT_THROW(isd::sim::find_peaks({1, 1, 2}, {0, 1, 0}), std::invalid_argument);
}

TEST(FreqResponse, InadmissibleParametersAreReported) {
  const auto p = osc_params(0.0, 20000, 0, 1500, 0.0, 0.0);
  const auto r = isd::sim::freq_response(oscillator(), p, {1.0}, FreqMethod::Linear);
  EXPECT_EQ(r.status, Status::Inadmissible);
  EXPECT_NE(r.message.find("m + b must be > 0"), std::string::npos) << r.message;
  EXPECT_TRUE(r.magnitude.empty()) << "no numbers for an inadmissible design";
  EXPECT_THROW(isd::sim::linear_response(oscillator(), p, {1.0}), isd::InadmissibleError);
}

TEST(FreqResponse, UnstableLinearisationIsReported) {
  for (FreqMethod m : {FreqMethod::Linear, FreqMethod::HarmonicBalance, FreqMethod::SineDwell}) {
    const auto r = isd::sim::freq_response(oscillator(), osc_params(300, 20000, 0, -100, 0.0, 0.0), {1.0}, m);
    EXPECT_EQ(r.status, Status::Unstable) << isd::sim::to_string(m);
    EXPECT_NE(r.message.find("eigenvalue"), std::string::npos) << r.message;
    EXPECT_TRUE(r.magnitude.empty());
  }
  // No spring: the position is a cyclic coordinate (eigenvalue 0), no unique steady state.
  const auto r0 =
      isd::sim::freq_response(oscillator(), osc_params(300, 0, 0, 1500, 0.0, 0.0), {1.0}, FreqMethod::Linear);
  EXPECT_EQ(r0.status, Status::Unstable);
}

TEST(FreqResponse, NonlinearMethodsNameTheFrequencyWhereTheyFail) {
  // The spring breaks (rhs NaN) beyond |z| = 2 cm; at 0.2 Hz the deflection stays below it, near the
  // 1.3 Hz resonance it does not.
  const auto p = osc_params(300, 20000, 0, 1500, 1.0, 0.0, 0.02);
  const std::vector<double> f = {0.2, 1.25};
  FreqOptions opt;
  opt.amplitude_m = 0.05;
  for (FreqMethod m : {FreqMethod::HarmonicBalance, FreqMethod::SineDwell}) {
    const auto r = isd::sim::freq_response(oscillator(), p, f, m, opt);
    EXPECT_EQ(r.status, Status::Diverged) << isd::sim::to_string(m);
    EXPECT_NE(r.message.find("f = 1.25 Hz"), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find("f = 0.2 Hz"), std::string::npos) << r.message;
    ASSERT_EQ(r.magnitude.size(), 4u);
    EXPECT_TRUE(std::isfinite(r.magnitude[0][0]));
    EXPECT_TRUE(std::isnan(r.magnitude[0][1])) << "no junk where the method failed";
  }
}

TEST(FreqResponse, BadArgumentsThrow) {
  const auto p = osc_params(300, 20000, 0, 1500, 0.0, 0.0);
  EXPECT_THROW(isd::sim::freq_response(oscillator(), p, {}, FreqMethod::Linear), std::invalid_argument);
  EXPECT_THROW(isd::sim::freq_response(oscillator(), p, {-1.0}, FreqMethod::Linear), std::invalid_argument);
  FreqOptions bad;
  bad.amplitude_m = 0.0;
  EXPECT_THROW(isd::sim::freq_response(oscillator(), p, {1.0}, FreqMethod::SineDwell, bad), std::invalid_argument);
  EXPECT_THROW(isd::sim::freq_response(oscillator(), {1.0}, {1.0}, FreqMethod::Linear), std::invalid_argument);
}

// Issue #12 item 10: at very high frequencies ω² B2 and the pivots' |a|² (a ~ ω²) overflow, and
// `isd freq` printed NaN rows (from about 1e77 Hz on this model). Frequencies above kMaxFrequencyHz are refused; up to
// it every magnitude is finite and at the high-frequency asymptote (X/Q → b/(m + b) for the oscillator with an
// inerter).
TEST(FreqResponse, FrequenciesAbove1e150GaveNanRows) {
  const auto p = osc_params(300, 20000, 0, 1500, 1.0, 25.0);
  for (double f : {1e80, 1e150, 1e200, 2 * isd::sim::kMaxFrequencyHz}) {
    EXPECT_THROW(isd::sim::freq_response(oscillator(), p, {1.0, f}, FreqMethod::Linear), std::invalid_argument) << f;
    EXPECT_THROW(isd::sim::linear_response(oscillator(), p, {f}), std::invalid_argument) << f;
    EXPECT_THROW(isd::sim::log_space(1.0, f, 10), std::invalid_argument) << f;
  }
  const auto f = isd::sim::log_space(1.0, isd::sim::kMaxFrequencyHz, 80);
  const auto r = isd::sim::freq_response(oscillator(), p, f, FreqMethod::Linear);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const auto& column : r.magnitude)
    for (double v : column) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(r.magnitude[0].back(), 25.0 / 325.0, 1e-12);
}

}  // namespace
