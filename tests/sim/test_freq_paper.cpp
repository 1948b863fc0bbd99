// Frequency responses of the seed paper's three quarter cars (the hand-written reference models, at
// the networks/*.isd defaults): the linear response against the 2-DOF closed form, the nonlinear
// methods against it at ε = 0, and the resonances the paper reports (≈ 1.1 Hz body, ≈ 10–11 Hz
// wheel hop).
#include "isd/reference/reference.h"
#include "isd/sim/freq.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <string>

namespace {

using isd::Model;
using isd::sim::FreqMethod;
using cd = std::complex<double>;
constexpr double kTwoPi = 6.283185307179586476925286766559;

Model reference(const std::string& name) { return Model(isd_reference_model(name.c_str())); }

double param(const Model& m, const std::vector<double>& p, const char* name) {
  const int i = m.param_index(name);
  return i < 0 ? 0.0 : p[static_cast<size_t>(i)];
}

// Quarter car, suspension impedance K(jω) (force per relative displacement) between the masses:
//   [−ω²m1 + K, −K; −K, −ω²m2 + K + k2] [X1; X2] = [0; k2 Q]
// passive K = k1 + jωc; parallel K = k1 + jωc − ω²b; series K = k1 + jω T(jω), T(s) = bcs/(bs + c).
// Returns BA = −ω²X1, SWS = X1 − X2, DTL = k2 (X2 − Q) for Q = 1.
std::array<cd, 3> quarter_car(const std::string& name, const Model& m, const std::vector<double>& p, double w) {
  const double m1 = param(m, p, "m1"), m2 = param(m, p, "m2"), k1 = param(m, p, "k1"), k2 = param(m, p, "k2"),
               c = param(m, p, "c"), b = param(m, p, "b");
  const cd s(0.0, w);
  cd K = k1 + s * c;
  if (name == "parallel_isd") K += s * s * b;
  if (name == "series_isd") K = k1 + s * (b * c * s / (b * s + c));
  const cd a11 = s * s * m1 + K, a12 = -K, a22 = s * s * m2 + K + k2;
  const cd det = a11 * a22 - a12 * a12;
  const cd x1 = -a12 * k2 / det, x2 = a11 * k2 / det;
  return {s * s * x1, x1 - x2, k2 * (x2 - 1.0)};
}

class PaperModels : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperModels, LinearResponseMatchesQuarterCarClosedForm) {
  const Model m = reference(GetParam());
  const auto p = m.defaults();
  const auto f = isd::sim::log_space(0.1, 50.0, 41);
  const auto h = isd::sim::linear_response(m, p, f);
  const char* outs[3] = {"BA", "SWS", "DTL"};
  for (size_t i = 0; i < f.size(); ++i) {
    const auto e = quarter_car(GetParam(), m, p, kTwoPi * f[i]);
    for (int k = 0; k < 3; ++k) {
      const int o = m.output_index(outs[k]);
      ASSERT_GE(o, 0);
      EXPECT_LT(std::abs(h[o][i] - e[k]), 1e-9 * std::abs(e[k])) << outs[k] << " at " << f[i] << " Hz";
    }
  }
}

TEST_P(PaperModels, BodyAndWheelHopResonances) {
  const Model m = reference(GetParam());
  const auto f = isd::sim::log_space(0.3, 30.0, 300);
  const auto r = isd::sim::freq_response(m, m.defaults(), f, FreqMethod::Linear);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const char* out : {"BA", "SWS", "DTL"}) {
    const auto peaks = isd::sim::find_peaks(f, r.magnitude[m.output_index(out)]);
    bool body = false, wheel = false;
    std::string seen;
    for (const auto& pk : peaks) {
      // The passive k1 is a placeholder until calibration (networks/passive.isd): a wider window.
      body = body || (pk.frequency_hz > 0.9 && pk.frequency_hz < 1.5);
      wheel = wheel || (pk.frequency_hz > 8.5 && pk.frequency_hz < 12.0);
      seen += " " + std::to_string(pk.frequency_hz);
    }
    EXPECT_TRUE(body) << GetParam() << " " << out << " peaks at" << seen << " Hz";
    EXPECT_TRUE(wheel) << GetParam() << " " << out << " peaks at" << seen << " Hz";
  }
}

TEST(PaperResonances, SeriesIsdMatchesThePublishedFrequencies) {
  // Section 4.3 of the paper: series ISD resonances at 1.11 / 10.51 Hz (BA), 1.11 / 10.01 Hz (SWS),
  // 1.01 / 11.01 Hz (DTL), read off a 0.1 Hz grid (all end in .x1), so ±0.1 Hz is its resolution.
  // Its k3 ≤ 300 N/m³ is negligible at these amplitudes, so the linear response is the comparison.
  const Model m = reference("series_isd");
  const auto f = isd::sim::log_space(0.3, 30.0, 400);
  const auto r = isd::sim::freq_response(m, m.defaults(), f, FreqMethod::Linear);
  ASSERT_TRUE(r.ok()) << r.message;
  const struct {
    const char* out;
    double body, wheel;
  } paper[] = {{"BA", 1.11, 10.51}, {"SWS", 1.11, 10.01}, {"DTL", 1.01, 11.01}};
  for (const auto& e : paper) {
    const auto peaks = isd::sim::find_peaks(f, r.magnitude[m.output_index(e.out)]);
    ASSERT_EQ(peaks.size(), 2u) << e.out;
    EXPECT_NEAR(peaks[0].frequency_hz, e.body, 0.1) << e.out;
    EXPECT_NEAR(peaks[1].frequency_hz, e.wheel, 0.1) << e.out;
  }
}

TEST_P(PaperModels, NonlinearMethodsReproduceTheLinearResponseAtEpsZero) {
  const Model m = reference(GetParam());
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("eps"))] = 0.0;
  const auto f = isd::sim::log_space(0.5, 20.0, 9);
  const auto lin = isd::sim::freq_response(m, p, f, FreqMethod::Linear);
  ASSERT_TRUE(lin.ok()) << lin.message;
  for (FreqMethod method : {FreqMethod::HarmonicBalance, FreqMethod::SineDwell}) {
    const auto r = isd::sim::freq_response(m, p, f, method);
    ASSERT_TRUE(r.ok()) << r.message;
    for (int o = 0; o < m.n_outputs(); ++o)
      for (size_t i = 0; i < f.size(); ++i)
        EXPECT_NEAR(r.magnitude[o][i] / lin.magnitude[o][i], 1.0, 1e-3)
            << isd::sim::to_string(method) << " output " << o << " at " << f[i] << " Hz";
  }
}

TEST_P(PaperModels, HarmonicBalanceMatchesSineDwellWithAStrongCubicSpring) {
  // Far outside the paper's k3 ≤ 300 N/m³ (which is negligible at centimetre deflections), so that
  // the cubic term visibly changes the body resonance.
  const Model m = reference(GetParam());
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("eps"))] = 1.0;
  p[static_cast<size_t>(m.param_index("k3"))] = 1e7;
  isd::sim::FreqOptions opt;
  opt.amplitude_m = 0.05;
  const auto f = isd::sim::log_space(0.6, 2.0, 7);  // below the jump of the hardening branch
  const auto hb = isd::sim::freq_response(m, p, f, FreqMethod::HarmonicBalance, opt);
  const auto sd = isd::sim::freq_response(m, p, f, FreqMethod::SineDwell, opt);
  const auto lin = isd::sim::freq_response(m, p, f, FreqMethod::Linear, opt);
  ASSERT_TRUE(hb.ok()) << hb.message;
  ASSERT_TRUE(sd.ok()) << sd.message;
  const int sws = m.output_index("SWS");
  double effect = 0.0;
  for (size_t i = 0; i < f.size(); ++i) {
    EXPECT_NEAR(hb.magnitude[sws][i] / sd.magnitude[sws][i], 1.0, 0.03) << f[i] << " Hz";
    effect = std::max(effect, std::abs(hb.magnitude[sws][i] / lin.magnitude[sws][i] - 1.0));
  }
  EXPECT_GT(effect, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Reference, PaperModels, ::testing::Values("passive", "parallel_isd", "series_isd"),
                         [](const auto& param_info) { return std::string(param_info.param); });

}  // namespace
