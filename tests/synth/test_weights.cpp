// Weighted outputs (`output NAME = EXPR weight = W`, docs/weightings.md): the named weightings
// against the one-third-octave tables of the standards, the exact messages of a bad weight, and
// the realisation's states against W(s) itself.
#include "synth_test_util.h"

#include "isd/synth/derive_linear.h"
#include "isd/synth/weightings.h"

#include <cmath>
#include <complex>
#include <utility>

namespace isd::synth::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// |W(j2πf)| from the product of the weighting's factors, evaluated with GiNaC.
double magnitude(const std::vector<GiNaC::ex>& factors, const GiNaC::symbol& s, double f) {
  GiNaC::ex w = 1;
  for (const GiNaC::ex& h : factors) w *= h;
  const GiNaC::ex v = GiNaC::abs(w.subs(s == GiNaC::I * GiNaC::numeric(2 * kPi * f))).evalf();
  return GiNaC::ex_to<GiNaC::numeric>(v).to_double();
}

struct Row {
  double f_hz;
  double table;  ///< |W| × 1000 as tabulated (three significant figures, four from 1000)
};

/// The tabulated value is the rounding of |W| × 1000 to its last printed digit.
void expect_table(const char* name, const std::vector<Row>& rows) {
  const Weighting* w = find_weighting(name);
  ASSERT_NE(w, nullptr) << name;
  GiNaC::symbol s("s");
  const std::vector<GiNaC::ex> factors = weighting_sections(*w, s);
  for (const Row& r : rows) {
    const double got = 1000 * magnitude(factors, s, r.f_hz);
    const double unit = std::pow(10.0, std::floor(std::log10(r.table)) - (r.table >= 1000 ? 3 : 2));
    EXPECT_LE(std::fabs(got - r.table), 0.5 * unit + 1e-9) << name << " at " << r.f_hz << " Hz: " << got;
  }
}

// ISO 2631-1:1997, the principal weightings' table (and the contract's check values).
TEST(Weightings, WkMatchesIso2631_1) {
  expect_table("Wk", {{0.5, 418},
                      {1, 482},
                      {2, 531},
                      {4, 967},
                      {6.3, 1054},
                      {8, 1036},
                      {16, 769},
                      {31.5, 405},
                      {63, 186},
                      {100, 88.7}});
}
TEST(Weightings, WdMatchesIso2631_1) {
  expect_table("Wd", {{0.5, 853}, {1, 1011}, {2, 890}, {4, 512}, {8, 253}, {16, 125}, {31.5, 63.2}, {63, 29.5}});
}
TEST(Weightings, WfMatchesIso2631_1) {
  expect_table("Wf", {{0.1, 695}, {0.16, 1006}, {0.25, 854}, {0.5, 224}, {1, 23.5}});
}
// ISO 2631-1:1997, the additional weightings' table.
TEST(Weightings, WcMatchesIso2631_1) {
  expect_table("Wc", {{1, 991}, {2, 1012}, {4, 1024}, {8, 891}, {16, 512}, {31.5, 256}});
}
TEST(Weightings, WeMatchesIso2631_1) {
  expect_table("We", {{0.5, 862}, {1, 880}, {2, 512}, {4, 253}, {8, 125}, {16, 62.5}});
}
TEST(Weightings, WjMatchesIso2631_1) { expect_table("Wj", {{1, 484}, {4, 628}, {10, 1030}, {20, 1012}, {50, 972}}); }
// ISO 2631-4:2001 (Wb, with ISO 8041's K = 1.024) and ISO 2631-2:2003 (Wm). These band values, and
// Wj's above, are not checked against a copy of those tables (docs/weightings.md); the parameters
// are ISO 8041's, and the test below checks Wb, Wc, Wd, We and Wj at ISO 8041's reference frequency.
TEST(Weightings, WbMatchesIso2631_4) { expect_table("Wb", {{1, 385}, {2, 417}, {4, 889}, {8, 1025}, {16, 810}}); }
TEST(Weightings, WmMatchesIso2631_2) { expect_table("Wm", {{1, 833}, {2, 932}, {4, 817}, {8, 579}, {16, 335}}); }

// ISO 8041's values of |W| at its reference frequency ω = 100 rad/s (15.915 Hz), to the four
// significant figures instrument makers print them.
TEST(Weightings, ReferenceFrequencyValuesOfIso8041) {
  const double f = 100 / (2 * kPi);
  for (const auto& [name, value] : std::vector<std::pair<const char*, double>>{
           {"Wb", 0.8126}, {"Wc", 0.5145}, {"Wd", 0.1261}, {"We", 0.06287}, {"Wj", 1.019}}) {
    const Weighting* w = find_weighting(name);
    ASSERT_NE(w, nullptr) << name;
    GiNaC::symbol s("s");
    const double got = magnitude(weighting_sections(*w, s), s, f);
    EXPECT_NEAR(got, value, 0.5e-4 * std::pow(10.0, std::floor(std::log10(value)) + 1)) << name << ": " << got;
  }
}

TEST(Weightings, NamesAndExactRationals) {
  EXPECT_EQ(weighting_names(), (std::vector<std::string>{"Wk", "Wd", "Wb", "Wc", "We", "Wf", "Wj", "Wm"}));
  EXPECT_EQ(find_weighting("wk"), nullptr);
  for (double x : {2 * kPi * 0.4, std::sqrt(2.0), 1 / 0.63, 1.024, 12345.678})
    EXPECT_NEAR(exact_rational(x).to_double(), x, 4e-16 * x) << x;
  EXPECT_TRUE(exact_rational(2 * kPi).is_rational());
}

// ---- the statement and its errors ---------------------------------------------------------------
const std::string kCar =
    "network q\nparam m = 300\nparam k = 20000\nparam c = 1500\nmass body b m\nspring s b w k = k\n"
    "damper d b w c = c\nmass wheel w 40\nspring t w road k = 180000\nroad road\n";

std::string error_of(const std::string& text) {
  try {
    parse_network(text, "bad.isd");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(WeightStatement, ParsesNamedAndRational) {
  const Network net = parse_network(kCar +
                                    "output A = acc(b) weight = Wk\noutput B = acc(b) weight = 10/(s + 10)\n"
                                    "output C = acc(b)\n");
  ASSERT_EQ(net.outputs.size(), 3u);
  EXPECT_EQ(net.outputs[0].weight.size(), 4u);  // Hh, Hl, Ht, Hs
  EXPECT_EQ(net.outputs[0].weight_text, "Wk");
  EXPECT_EQ(net.outputs[0].weight_loc.line, 11);
  EXPECT_EQ(net.outputs[0].weight_loc.column, 28);
  EXPECT_EQ(net.outputs[1].weight.size(), 1u);
  EXPECT_FALSE(net.outputs[2].weighted());
  EXPECT_EQ(parse_network(kCar + "output D = acc(b) weight = Wd\n").outputs[0].weight.size(), 3u);  // no Hs
}

struct Case {
  const char* name;
  std::string line;
  std::string message;
};
class WeightErrors : public ::testing::TestWithParam<Case> {};
TEST_P(WeightErrors, ExactMessage) { EXPECT_EQ(error_of(kCar + GetParam().line + "\n"), GetParam().message); }

const Case kCases[] = {
    {"UnknownName", "output A = acc(b) weight = Wz",
     "bad.isd:11:28: error: unknown weighting 'Wz' (expected one of Wk Wd Wb Wc We Wf Wj Wm, or a rational "
     "expression in s) (did you mean 'Wk'?)"},
    {"UnknownFarName", "output A = acc(b) weight = comfort",
     "bad.isd:11:28: error: unknown weighting 'comfort' (expected one of Wk Wd Wb Wc We Wf Wj Wm, or a rational "
     "expression in s) (known: Wk, Wd, Wb, Wc, We, Wf, Wj, Wm)"},
    {"WrongKey", "output A = acc(b) wieght = Wk",
     "bad.isd:11:19: error: unexpected 'wieght =' in 'output' (expected 'output NAME = EXPR [weight = W]') (did you "
     "mean 'weight'?)"},
    {"MissingW", "output A = acc(b) weight =",
     "bad.isd:11:27: error: 'weight =' is missing W (a rational expression in s, or one of Wk Wd Wb Wc We Wf Wj Wm)"},
    {"MissingExpr", "output A = weight = Wk",
     "bad.isd:11:12: error: 'output' is missing EXPR (expected 'output NAME = EXPR [weight = W]')"},
    {"TwoWeights", "output A = acc(b) weight = Wk weight = Wd",
     "bad.isd:11:38: error: unexpected '=' (an output takes one 'weight = W')"},
    {"Improper", "output A = acc(b) weight = s + 1",
     "bad.isd:11:28: error: the weight of output 'A' is improper: the numerator has degree 1 in s, the denominator 0 "
     "(the weighted output would need derivatives of EXPR; a weight must be proper)"},
    {"Unstable", "output A = acc(b) weight = 1/(s - 2)",
     "bad.isd:11:28: error: the weight of output 'A' is unstable: its denominator 1*s + -2 has a root with Re s >= 0 "
     "(a weighting filter must be stable)"},
    {"UnstableAtDefaults", "output A = acc(b) weight = 1/(s^2 + (c - 2000)*s + k)",
     "bad.isd:11:28: error: the weight of output 'A' is unstable: its denominator 1*s^2 + -500*s + 20000 has a root "
     "with Re s >= 0 (a weighting filter must be stable)"},
    {"NotRational", "output A = acc(b) weight = 1/(1 + sqrt(s))",
     "bad.isd:11:35: error: 'sqrt' of an expression in s: a weight must be a rational function of s"},
    {"NotRationalPower", "output A = acc(b) weight = 1/(1 + s^0.5)",
     "bad.isd:11:36: error: non-integer power of an expression in s: a weight must be a rational function of s"},
    {"Zero", "output A = acc(b) weight = 0*s", "bad.isd:11:28: error: the weight of output 'A' is identically zero"},
};
INSTANTIATE_TEST_SUITE_P(Golden, WeightErrors, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

// ---- the realisation ----------------------------------------------------------------------------
/// C (jωI − A)⁻¹ B_q + D_q of output k at ω, from the derived model's linearisation at the defaults
/// (road displacement only; q̇ and q̈ columns are zero for this car), by complex Gaussian elimination.
std::complex<double> response(const DerivedModel& m, size_t k, double omega) {
  GiNaC::exmap d;
  for (size_t i = 0; i < m.params.size(); ++i) d[m.params[i]] = m.param_default[i];
  const size_t n = m.states.size();
  using C = std::complex<double>;
  std::vector<std::vector<C>> M(n, std::vector<C>(n + 1));
  const auto num = [&](const GiNaC::ex& e) { return evaluate(e, d); };
  for (size_t r = 0; r < n; ++r) {
    for (size_t c = 0; c < n; ++c)
      M[r][c] = C(0, r == c ? omega : 0) - num(m.A(static_cast<unsigned>(r), static_cast<unsigned>(c)));
    M[r][n] = num(m.B(static_cast<unsigned>(r), 0));
  }
  for (size_t c = 0; c < n; ++c) {
    size_t p = c;
    for (size_t r = c + 1; r < n; ++r)
      if (std::abs(M[r][c]) > std::abs(M[p][c])) p = r;
    std::swap(M[c], M[p]);
    for (size_t r = 0; r < n; ++r) {
      if (r == c) continue;
      const C f = M[r][c] / M[c][c];
      for (size_t j = c; j <= n; ++j) M[r][j] -= f * M[c][j];
    }
  }
  C y = num(m.D(static_cast<unsigned>(k), 0));
  for (size_t c = 0; c < n; ++c) y += num(m.C(static_cast<unsigned>(k), static_cast<unsigned>(c))) * M[c][n] / M[c][c];
  return y;
}

TEST(WeightRealisation, EqualsWTimesTheUnweightedResponse) {
  const Network net = parse_network(kCar +
                                    "output A = acc(b)\noutput Aw = acc(b) weight = Wk\n"
                                    "output T = disp(b) - disp(w)\noutput Tu = disp(b) - disp(w) weight = "
                                    "(s^2 + 3*s + 200)/(s^2 + 20*s + 900)\n");
  const DerivedModel m = derive_linear(net);
  EXPECT_EQ(m.states.size(), 4u + 8u + 2u);
  EXPECT_EQ(m.state_names[4], "w1_Aw");
  EXPECT_EQ(m.state_names[12], "w1_Tu");
  for (double hz : {0.3, 1.0, 4.0, 12.0, 60.0}) {
    const double om = 2 * kPi * hz;
    const std::complex<double> j(0, om);
    // W(jω) of the standard's formula, written out here.
    const auto w = [&](double fr) { return 2 * kPi * fr; };
    const double q = 1 / std::sqrt(2.0);
    const std::complex<double> hh = j * j / (j * j + w(0.4) * j / q + w(0.4) * w(0.4));
    const std::complex<double> hl = w(100) * w(100) / (j * j + w(100) * j / q + w(100) * w(100));
    const std::complex<double> ht = (1.0 + j / w(12.5)) / (1.0 + j / (0.63 * w(12.5)) + j * j / (w(12.5) * w(12.5)));
    const std::complex<double> hs =
        (j * j + w(2.37) * j / 0.91 + w(2.37) * w(2.37)) / (j * j + w(3.35) * j / 0.91 + w(3.35) * w(3.35));
    const std::complex<double> wk_jw = hh * hl * ht * hs;
    const std::complex<double> g = response(m, 0, om), gw = response(m, 1, om);
    EXPECT_LT(std::abs(gw - wk_jw * g), 1e-9 * std::abs(wk_jw * g)) << hz;
    const std::complex<double> wu = (j * j + 3.0 * j + 200.0) / (j * j + 20.0 * j + 900.0);
    EXPECT_LT(std::abs(response(m, 3, om) - wu * response(m, 2, om)), 1e-9 * std::abs(wu * response(m, 2, om))) << hz;
  }
}

TEST(WeightRealisation, UnweightedNetworksKeepTheirModel) {
  const DerivedModel m = derive_linear(parse_network(kCar + "output A = acc(b)\n"));
  EXPECT_EQ(m.states.size(), 4u);
}

}  // namespace
}  // namespace isd::synth::test
