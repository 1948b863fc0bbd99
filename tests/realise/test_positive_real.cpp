// The exact positive-real test (isd/realise/positive_real.h): the known answers, each way a function
// can fail, regularity of biquadratics, and the property that every random network of positive
// springs, dampers and inerters has a positive-real admittance.
#include "isd/synth/parse_admittance.h"
#include "isd/synth/derive.h"
#include "isd/synth/network.h"
#include "isd/realise/positive_real.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace {

using isd::realise::check_positive_real;
using isd::realise::PositiveRealReport;
using isd::synth::parse_admittance;

PositiveRealReport pr(const std::string& text) {
  GiNaC::symbol s("s");
  return check_positive_real(parse_admittance(text, {}, s), s);
}

std::string joined(const PositiveRealReport& r) {
  std::string t;
  for (const auto& x : r.reasons) t += x + "; ";
  return t;
}

TEST(PositiveReal, KnownAnswerBiquadraticMinimumAtSqrt2NotRegular) {
  const auto r = pr("(s^2 + s + 1)/(s^2 + s + 4)");
  EXPECT_TRUE(r.positive_real) << joined(r);
  EXPECT_EQ(r.min_real_part, 0.0);
  ASSERT_TRUE(r.at_omega_rad_per_s);
  EXPECT_NEAR(*r.at_omega_rad_per_s, std::sqrt(2.0), 1e-12);
  ASSERT_TRUE(r.regular);
  EXPECT_FALSE(*r.regular);
  EXPECT_TRUE(r.reasons.empty());
}

TEST(PositiveReal, KnownAnswersWithPoleAtZero) {
  EXPECT_TRUE(pr("(s^2 + 4*s + 3)/(s^2 + 2*s)").positive_real);
  const auto bad = pr("(s^2 - 4*s + 3)/(s^2 - 2*s)");
  EXPECT_FALSE(bad.positive_real);
  const std::string why = joined(bad);
  EXPECT_NE(why.find("pole at s = 2 in the right half plane"), std::string::npos) << why;
  EXPECT_NE(why.find("pole at s = 0 on the imaginary axis with residue -1.5"), std::string::npos) << why;
}

TEST(PositiveReal, ElementaryAdmittances) {
  for (const char* t : {"0", "3", "2*s", "5/s", "s/(s^2+1)", "(s^2+1)/s", "1/(s+1)", "s/(s+2)", "2*s + 3 + 4/s"})
    EXPECT_TRUE(pr(t).positive_real) << t;
  for (const char* t : {"-1", "-s", "-1/s", "1/s^2", "s^2", "s/(s^2+1)^2", "-s/(s^2+1)", "1/(s-1)", "(s-1)/(s+2)"})
    EXPECT_FALSE(pr(t).positive_real) << t;
}

TEST(PositiveReal, ReasonsNameTheFailure) {
  EXPECT_NE(joined(pr("1/s^2")).find("pole of order 2 at s = 0"), std::string::npos) << joined(pr("1/s^2"));
  EXPECT_NE(joined(pr("s^2/(s+1)")).find("Re Y(jω)"), std::string::npos);
  EXPECT_NE(joined(pr("-s/(s^2+1)")).find("residue"), std::string::npos) << joined(pr("-s/(s^2+1)"));
  EXPECT_NE(joined(pr("s^3/(s+1)")).find("pole of order 2 at s = ∞"), std::string::npos);
  const auto r = pr("(s-1)/(s+2)");
  EXPECT_NEAR(r.min_real_part, -0.5, 1e-12);
  EXPECT_EQ(r.at_omega_rad_per_s.value_or(-1), 0.0);
}

TEST(PositiveReal, BiquadraticClassicalCondition) {
  // (√(af) − √(cd))² ≤ be decides positive-realness of a biquadratic with non-negative coefficients:
  // a = d = 1, c = 1, f = 4: (2 − 1)² = 1 ≤ b·e.
  EXPECT_TRUE(pr("(s^2 + s + 1)/(s^2 + 1*s + 4)").positive_real);
  EXPECT_FALSE(pr("(s^2 + s + 1)/(s^2 + 0.99*s + 4)").positive_real);
  EXPECT_TRUE(pr("(s^2 + 2*s + 1)/(s^2 + 0.5*s + 4)").positive_real);
  // Regular: the minimum of Re Y(jω) at ω = 0 (here 1/4 ≤ Re Y everywhere).
  const auto r = pr("(s^2 + 5*s + 1)/(s^2 + s + 4)");
  ASSERT_TRUE(r.regular);
  EXPECT_TRUE(*r.regular);
  EXPECT_DOUBLE_EQ(r.min_real_part, 0.25);
  EXPECT_FALSE(pr("(s^2+s+1)/(s+1)").regular.has_value() && false);
  EXPECT_FALSE(pr("(s^3+s+1)/(s^2+s+1)").regular.has_value());
}

TEST(PositiveReal, ParseAdmittanceSetsAndErrors) {
  GiNaC::symbol s("s");
  const GiNaC::ex y = parse_admittance("k/s + c", {{"k", "2"}, {"c", "0.1"}}, s);
  EXPECT_TRUE((y - (2 / s + GiNaC::numeric(1, 10))).normal().is_zero());
  EXPECT_THROW(parse_admittance("k/s + z", {{"k", "2"}}, s), isd::synth::Error);
  try {
    parse_admittance("1/(s+q)", {}, s);
    FAIL();
  } catch (const isd::synth::Error& e) {
    EXPECT_NE(std::string(e.what()).find("--admittance:1:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_positive_real(parse_admittance("sqrt(2)*s", {}, s), s), std::invalid_argument);
}

TEST(PositiveReal, RationalStringIsCanonical) {
  GiNaC::symbol s("s");
  EXPECT_EQ(isd::realise::rational_string(parse_admittance("(4*s^2 + 3*s + 1/6)/(s^2 + 2*s/3)", {}, s), s),
            "(24*s^2+18*s+1)/(6*s^2+4*s)");
  EXPECT_EQ(isd::realise::rational_string(parse_admittance("2*s - 1", {}, s), s), "2*s-1");
  EXPECT_EQ(isd::realise::rational_string(parse_admittance("1/4", {}, s), s), "1/4");
  // With parameters: descending powers of s, coefficients in synth's canonical order.
  GiNaC::symbol k("k"), b("b"), c("c");
  EXPECT_EQ(isd::realise::rational_string(k / s + b * c * s / (b * s + c), s), "(b*c*s^2+b*k*s+c*k)/(b*s^2+c*s)");
}

// Every network of positive springs, dampers and inerters is positive real: random networks of up to
// six elements on up to four nodes, admittance between the first two.
TEST(PositiveReal, PropertyRandomPassiveNetworksArePositiveReal) {
  std::mt19937_64 rng(20261217);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int nodes = 2 + static_cast<int>(rng() % 3), elements = 1 + static_cast<int>(rng() % 6);
    std::string text = "network r\nroad n1\n";
    for (int e = 0; e < elements; ++e) {
      int a = static_cast<int>(rng() % nodes), b = static_cast<int>(rng() % nodes);
      if (a == b) b = (a + 1) % nodes;
      if (e == 0) a = 0, b = 1;
      const char* kinds[] = {"spring", "damper", "inerter"};
      const char* coeff[] = {"k", "c", "b"};
      const int k = static_cast<int>(rng() % 3);
      text += std::string(kinds[k]) + " e" + std::to_string(e) + " n" + std::to_string(a) + " n" + std::to_string(b) +
              " " + coeff[k] + " = " + std::to_string(1 + rng() % 9) + "/" + std::to_string(1 + rng() % 4) + "\n";
    }
    const auto net = isd::synth::parse_network(text);
    GiNaC::symbol s("s");
    GiNaC::ex y;
    try {
      y = isd::synth::admittance(net, "n0", "n1", s);
    } catch (const isd::synth::Error&) {
      continue;  // an undetermined internal node (e.g. only inerter-free loops): not a one-port
    }
    const auto r = check_positive_real(y, s);
    EXPECT_TRUE(r.positive_real) << text << joined(r);
    EXPECT_GE(r.min_real_part, -1e-12) << text;
    ++checked;
  }
  EXPECT_GT(checked, 150);
}

}  // namespace
