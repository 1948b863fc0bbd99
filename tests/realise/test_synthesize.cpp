// synthesize(), the one entry point (isd/realise/synthesis.h): the choice between the closed-form
// methods and the structure search for auto and series-parallel, the budget, and that its results
// come back to Y through the derivation (synth::admittance of the realisation's network, a route
// independent of the check synthesize() applies).
#include "isd/realise/synthesis.h"
#include "isd/synth/derive.h"
#include "isd/synth/parse_admittance.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

using GiNaC::ex;
using isd::realise::MethodDoesNotApply;
using isd::realise::Realisation;
using isd::realise::SynthesisMethod;
using isd::realise::synthesize;

const GiNaC::symbol& S() {
  static GiNaC::symbol s("s");
  return s;
}
ex Y(const std::string& text) { return isd::synth::parse_admittance(text, {}, S()); }

/// The realisation's admittance through synth's derivation of its network is Y, exactly.
void expect_derives_back(const Realisation& r, const ex& y) {
  const isd::synth::Network net = isd::realise::realisation_network(r);
  EXPECT_TRUE((isd::synth::admittance(net, r.port_a, r.port_b, S()) - y).normal().is_zero()) << r.method;
}

// The example: the closed-form methods need five elements (Cauer), the structure search
// finds (k ∥ c) — (c ∥ b) with four exact values; auto returns the four.
TEST(Synthesize, AutoPrefersTheSearchWhenItNeedsFewerElements) {
  const ex y = Y("(1225*s^2+1392*s+320)/(1960*s^2+3000*s+448)");
  const Realisation closed = synthesize(y, S(), SynthesisMethod::Auto, {0});
  EXPECT_EQ(closed.elements.size(), 5u);
  EXPECT_TRUE(closed.structure.empty());
  const Realisation r = synthesize(y, S(), SynthesisMethod::Auto);
  EXPECT_EQ(r.method, "series-parallel");
  EXPECT_EQ(r.elements.size(), 4u);
  EXPECT_EQ(r.structure, "(k ∥ c) — (c ∥ b)");
  EXPECT_TRUE(r.exact_values);
  EXPECT_EQ(r.check, "symbolic");
  EXPECT_EQ(r.why.rfind("auto chose series-parallel by structure search", 0), 0u) << r.why;
  EXPECT_NE(r.why.find("fewer elements than " + closed.method + "'s 5"), std::string::npos) << r.why;
  expect_derives_back(r, y);
  expect_derives_back(closed, y);
}

// A tie goes to the closed form: the strut k ∥ (c — b) is three elements either way, and the search
// only looks at two.
TEST(Synthesize, TieGoesToTheClosedForm) {
  const ex y = Y("2/s + 3*5*s/(3*s + 5)");
  const Realisation r = synthesize(y, S(), SynthesisMethod::Auto);
  EXPECT_EQ(r.elements.size(), 3u);
  EXPECT_TRUE(r.structure.empty());
  EXPECT_NE(r.why.find("no series-parallel structure of at most 2 elements"), std::string::npos) << r.why;
  expect_derives_back(r, y);
}

// series-parallel where the reductions stop at a minimum function: the search's five elements, or,
// with a budget below five, the refusal naming both reasons.
TEST(Synthesize, SeriesParallelFallsBackOnTheSearch) {
  const ex y = Y("(4*s^3+66*s^2+100*s+15)/(14*s^3+48*s^2+35*s+45)");
  EXPECT_THROW(synthesize(y, S(), SynthesisMethod::SeriesParallel, {0}), MethodDoesNotApply);
  const Realisation r = synthesize(y, S(), SynthesisMethod::SeriesParallel);
  EXPECT_EQ(r.method, "series-parallel");
  EXPECT_EQ(r.elements.size(), 5u);
  EXPECT_NE(r.why.find("the exact methods did not apply"), std::string::npos) << r.why;
  expect_derives_back(r, y);
  try {
    synthesize(y, S(), SynthesisMethod::SeriesParallel, {4});
    FAIL();
  } catch (const MethodDoesNotApply& e) {
    EXPECT_NE(std::string(e.what()).find("a larger --max-elements"), std::string::npos) << e.what();
  }
}

// Above degree 3 and for the other methods the search does not run: the result is the closed form's.
TEST(Synthesize, NoSearchAboveDegreeThreeOrForOtherMethods) {
  const ex quartic = Y("(s^4+5*s^2+4)/(s^3+2*s)");
  const Realisation a = synthesize(quartic, S(), SynthesisMethod::Auto),
                    b = synthesize(quartic, S(), SynthesisMethod::Auto, {0});
  ASSERT_EQ(a.elements.size(), b.elements.size());
  for (size_t i = 0; i < a.elements.size(); ++i) {
    EXPECT_EQ(a.elements[i].name, b.elements[i].name);
    EXPECT_TRUE((a.elements[i].value - b.elements[i].value).is_zero());
  }
  EXPECT_EQ(a.why, b.why);
  const ex y = Y("(1225*s^2+1392*s+320)/(1960*s^2+3000*s+448)");
  EXPECT_EQ(synthesize(y, S(), SynthesisMethod::Cauer2).elements.size(), 5u);
}

TEST(Synthesize, RefusesABudgetOutOfRange) {
  const ex y = Y("2/s + 3*5*s/(3*s + 5)");
  EXPECT_THROW(synthesize(y, S(), SynthesisMethod::Auto, {7}), std::invalid_argument);
  EXPECT_THROW(synthesize(y, S(), SynthesisMethod::Auto, {-1}), std::invalid_argument);
}

}  // namespace
