// canonical_string: the text synth puts into reasons and messages must not depend on GiNaC's term
// order (symbol creation order, hash values), and the derived equations keep force laws factored.
#include "synth_test_util.h"

namespace isd::synth::test {
namespace {

using GiNaC::ex;
using GiNaC::pow;
using GiNaC::symbol;

TEST(CanonicalString, SortsOperandsAndPrintsQuotientsAndPowers) {
  const symbol m2("m2"), m1("m1"), b("b"), x("x"), y("y");
  EXPECT_EQ(canonical_string(m2 * m1 * b), "b*m1*m2");
  EXPECT_EQ(canonical_string(m2 + b * m1 - 3), "b*m1 + m2 - 3");
  EXPECT_EQ(canonical_string(-ex(3) / 2 * x / (m1 * pow(m2, 2))), "-3*x/(2*m1*m2^2)");
  EXPECT_EQ(canonical_string(pow(x, GiNaC::numeric(1, 2))), "x^(1/2)");
  EXPECT_EQ(canonical_string(GiNaC::sin(x) * 2), "2*sin(x)");
  EXPECT_EQ(canonical_string(ex(0)), "0");
  EXPECT_EQ(canonical_string(ex(-1) / (b + m1)), "-1/(b + m1)");
}

TEST(CanonicalString, OrientsSumsWhoseSignCanMoveOutward) {
  const symbol a("a"), b("b"), c("c"), d("d"), x("x"), y("y");
  // Two spellings GiNaC may produce for the same value, depending on symbol serial numbers.
  EXPECT_EQ(canonical_string((a - b) / (c - d)), canonical_string((b - a) / (d - c)));
  EXPECT_EQ(canonical_string((a - b) / (c - d)), "(a - b)/(c - d)");
  EXPECT_EQ(canonical_string(pow(x - y, 3)), canonical_string(-pow(y - x, 3)));
  EXPECT_EQ(canonical_string(-pow(y - x, 3)), "(x - y)^3");
  EXPECT_EQ(canonical_string(pow(y - x, 2)), "(x - y)^2");
  EXPECT_EQ(canonical_string(c * (b - a)), "-c*(a - b)");
  // A top-level sum keeps its sign: only its terms are sorted.
  EXPECT_EQ(canonical_string(b - a), "-a + b");
}

// The state equations read like the paper's Eqs. (2)/(6): one cubic term at the deflection
// x_sprung − x_unsprung, not its eight expanded monomials (golden text; the printer is canonical).
TEST(FactoredForces, SeriesIsdEquationsKeepTheDeflectionWhole) {
  const DerivedModel m = derive(parse_network_file(network_path("series_isd")));
  EXPECT_EQ(canonical_string(m.rhs[state_index(m, "v_sprung")]),
            "-(c*(v_mid - v_unsprung) + eps*k3*(x_sprung - x_unsprung)^3 + k1*(x_sprung - x_unsprung))/m1");
  EXPECT_EQ(canonical_string(m.rhs[state_index(m, "v_unsprung")]),
            "(c*(v_mid - v_unsprung) + eps*k3*(x_sprung - x_unsprung)^3 + k1*(x_sprung - x_unsprung) + "
            "k2*(q - x_unsprung))/m2");
  EXPECT_EQ(canonical_string(m.outputs[output_index(m, "DTL")]), "-k2*(q - x_unsprung)");
}

TEST(FactoredForces, ParallelIsdSharesTheInverseInertanceCoefficient) {
  const DerivedModel m = derive(parse_network_file(network_path("parallel_isd")));
  EXPECT_EQ(canonical_string(m.rhs[state_index(m, "v_sprung")]),
            "b*k2*(q - x_unsprung)/(b*m1 + b*m2 + m1*m2) - m2*(c*(v_sprung - v_unsprung) + "
            "eps*k3*(x_sprung - x_unsprung)^3 + k1*(x_sprung - x_unsprung))/(b*m1 + b*m2 + m1*m2)");
}

// The factored cubic is exact where the expanded one cancels: at x_sprung = 1e4 + 1e-3,
// x_unsprung = 1e4 the expanded polynomial evaluated in double loses every digit of 1e-9.
TEST(FactoredForces, CubicSpringIsAccurateAtNearlyEqualDisplacements) {
  const Network net = parse_network_file(network_path("passive"));
  const DerivedModel m = derive(net);
  const ex f = m.rhs[state_index(m, "v_sprung")];
  // Evaluate in double by hand-walking the expression: GiNaC's evalf is exact for rationals, so
  // use floating-point values for every symbol and compare with the known answer.
  GiNaC::exmap v = net.defaults();
  v[param(net, "eps")] = 1.0, v[param(net, "k3")] = 1.0, v[param(net, "k1")] = 0.0, v[param(net, "c")] = 0.0;
  v[state(m, "x_sprung")] = GiNaC::numeric(10000.001), v[state(m, "x_unsprung")] = GiNaC::numeric(10000.0);
  v[state(m, "v_sprung")] = 0.0, v[state(m, "v_unsprung")] = 0.0;
  const double got = evaluate(f, v);
  const double d = 10000.001 - 10000.0;  // the deflection as the doubles hold it
  EXPECT_NEAR(got, -d * d * d / 320.0, 1e-12 * d * d * d / 320.0);
}

}  // namespace
}  // namespace isd::synth::test
