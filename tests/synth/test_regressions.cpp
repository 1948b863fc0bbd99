// Regression tests, each named after the bug it pins. Bugs found while building the reader and the
// derivation, and (none so far, after about six minutes and 100 000 runs of fuzz/run.sh) inputs the fuzzer turned up.
#include "synth_test_util.h"

namespace isd::synth::test {
namespace {

using GiNaC::ex;

// GiNaC's parser reads "a^-2*b" as a^(-2*b): its unary minus swallows the rest of the expression.
// The canonical text we hand it is fully parenthesised, so the file means a^(-2)·b.
TEST(Regression, GinacUnaryMinusInExponentSwallowsTheRest) {
  const Network net = parse_network("network n\nparam a = 2\nparam b = 3\nspring s p ground k = a^-2*b\nroad p\n");
  EXPECT_DOUBLE_EQ(evaluate(*net.elements[0].coefficient, net.defaults()), 0.75);
}

// GiNaC's parser rejects "a^b^c" ("power should have exactly 2 operands"); we read it as a^(b^c).
TEST(Regression, GinacRejectsPowerTowers) {
  const Network net = parse_network("network n\nparam a = 2\nspring s p ground k = a^a^3\nroad p\n");
  EXPECT_DOUBLE_EQ(evaluate(*net.elements[0].coefficient, net.defaults()), 256.0);
}

// matrix::solve on the rational (sI − A) of the parallel ISD spent minutes in polynomial gcds.
// The transfer functions now come from bordered determinants of row-scaled polynomial matrices;
// this pins the result (the time is bounded by the test timeout, not measured here).
TEST(Regression, ParallelIsdTransferFunctionsSolveHung) {
  const Network net = parse_network_file(network_path("parallel_isd"));
  const DerivedModel m = derive(net);
  const ex& s = m.s;
  const ex m1 = param(net, "m1"), m2 = param(net, "m2"), k1 = param(net, "k1"), k2 = param(net, "k2");
  const ex Z = k1 + param(net, "c") * s + param(net, "b") * s * s;
  const ex det = (m1 * s * s + Z) * (m2 * s * s + Z + k2) - Z * Z;
  EXPECT_TRUE((m.transfer_functions[1] - (Z * k2 - (m1 * s * s + Z) * k2) / det).normal().is_zero());
}

// Exponents are bounded before GiNaC evaluates them: 9^9^9 would make CLN compute a number with
// about 10^9 bits, (x+k)^1000 would make normal() expand for ever.
TEST(Regression, HugePowersAreRefusedBeforeGinacEvaluatesThem) {
  EXPECT_THROW(parse_network("network n\nspring s p ground k = 2^2^2^2^2^2\nroad p\n"), Error);
  EXPECT_THROW(parse_network("network n\nparam k = 1\nspring s p ground F = ((x+k)^10)^20\nroad p\n"), Error);
  // Large but harmless powers stay allowed.
  EXPECT_NO_THROW(parse_network("network n\nparam k = 1\nspring s p ground F = k*x + (x/10)^7\nroad p\n"));
}

// A force law with a pole at zero deflection cannot be linearised: GiNaC's pole_error used to
// escape derive() as a bare std::exception; now it is an Error at the network's location.
TEST(Regression, PoleInForceLawEscapedAsGinacException) {
  const Network net = parse_network("network n\nparam m = 1\nmass a p m\nspring s p road F = 1/x\nroad road\n", "p.isd");
  try {
    derive(net);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().line, 1);
    EXPECT_EQ(std::string(e.what()).rfind("p.isd:1:1: error: cannot derive the model: ", 0), 0u) << e.what();
  }
}

// derive() printed condition reasons with GiNaC's operator<<, whose factor order follows symbol
// hash values: "det = m1*m2*b" in one process, "det = b*m1*m2" in another, which changed the emitted
// code's hash (the built-in model stopped matching, the freshness test failed). Creating unrelated
// symbols first shifts the serial numbers GiNaC hashes, as a different program would; the reasons
// and the canonical text of every equation must not change.
TEST(Regression, ConditionReasonsDependedOnSymbolCreationOrder) {
  auto texts = [](const std::string& name) {
    const DerivedModel m = derive(parse_network_file(network_path(name)));
    std::vector<std::string> t;
    for (const Condition& c : m.conditions) t.push_back(c.reason);
    for (const ex& f : m.rhs) t.push_back(canonical_string(f));
    for (const ex& h : m.outputs) t.push_back(canonical_string(h));
    for (const ex& h : m.transfer_functions) t.push_back(canonical_string(h));
    return t;
  };
  for (const std::string name : {"series_isd", "parallel_isd", "passive"}) {
    const std::vector<std::string> first = texts(name);
    ASSERT_FALSE(first.empty());
    std::vector<GiNaC::symbol> unrelated;
    for (int round = 1; round <= 12; ++round) {
      for (int k = 0; k < round * 7; ++k) unrelated.emplace_back("u" + std::to_string(k));
      EXPECT_EQ(texts(name), first) << name << " after " << unrelated.size() << " unrelated symbols";
    }
  }
  const DerivedModel series = derive(parse_network_file(network_path("series_isd")));
  ASSERT_EQ(series.conditions.size(), 1u);
  EXPECT_EQ(series.conditions[0].reason, "inertance matrix is singular (det = b*m1*m2 = 0)");
}

}  // namespace
}  // namespace isd::synth::test
