// The M-form route (coupled inertance blocks solved numerically, isd/synth/implicit.h) against the
// symbolic route on networks where both work: the state derivatives and outputs at seeded random
// states, inputs and parameters, A, B, C, D by numeric_linearisation(), the stand-ins' det M and
// the parameter derivative through W against central differences. And the cost that the route
// exists for: a 20-storey building derives with one implicit block and polynomial-size equations.
#include "isd/synth/chain.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/implicit.h"
#include "synth_test_util.h"

#include <algorithm>
#include <cmath>

namespace isd::synth::test {
namespace {

using GiNaC::ex;

DeriveOptions symbolic() {
  DeriveOptions o;
  o.symbolic_inverse = true;
  return o;
}

DeriveOptions implicit_from(size_t nodes) {
  DeriveOptions o;
  o.implicit_block = nodes;
  return o;
}

double value(const ex& e, const GiNaC::exmap& vals) {
  const ex v = e.subs(vals, GiNaC::subs_options::no_pattern).evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(v)) throw std::runtime_error("not a number: " + canonical_string(v));
  return GiNaC::ex_to<GiNaC::numeric>(v).to_double();
}

/// max |a − b| ≤ tol · max(|a|): equal to `tol` relative to the vector's size.
void expect_equal_vectors(const std::vector<double>& a, const std::vector<double>& b, double tol,
                          const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  double scale = 0, diff = 0;
  for (size_t i = 0; i < a.size(); ++i)
    scale = std::max(scale, std::fabs(a[i])), diff = std::max(diff, std::fabs(a[i] - b[i]));
  EXPECT_LE(diff, tol * scale + 1e-300) << what << ": differs by " << diff << " at scale " << scale;
}

/// Both routes of `text`, compared at `points` random points. Returns the M-form model.
DerivedModel compare_routes(const std::string& text, unsigned seed, size_t min_block = 2, int points = 4) {
  const Network net = parse_network(text);
  const DerivedModel sym = derive_linear(net, symbolic());
  const DerivedModel imp = derive_linear(net, implicit_from(min_block));
  EXPECT_TRUE(sym.implicit_blocks.empty());
  EXPECT_FALSE(imp.implicit_blocks.empty());
  EXPECT_EQ(sym.state_names, imp.state_names);
  EXPECT_EQ(sym.output_names, imp.output_names);
  EXPECT_EQ(sym.input_order, imp.input_order);
  EXPECT_EQ(sym.output_input_order, imp.output_input_order);
  EXPECT_EQ(sym.nonlinear, imp.nonlinear);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> small(-0.02, 0.02);
  for (int t = 0; t < points; ++t) {
    const GiNaC::exmap params = random_params(net, rng);
    std::vector<double> p;
    for (const Param& q : net.params) p.push_back(GiNaC::ex_to<GiNaC::numeric>(params.at(q.symbol)).to_double());
    GiNaC::exmap xs = params, xi = implicit_values(imp, params);
    // Each derivation has its own state and input symbols (the parameters are the network's).
    for (size_t i = 0; i < sym.states.size(); ++i) {
      const double v = small(rng);
      xs[sym.states[i]] = v;
      xi[imp.states[i]] = v;
    }
    for (size_t i = 0; i < sym.inputs.size(); ++i) {
      const double v = small(rng);
      xs[sym.inputs[i]] = v;
      xi[imp.inputs[i]] = v;
    }
    std::vector<double> fs, fi, hs, hi;
    for (size_t i = 0; i < sym.rhs.size(); ++i)
      fs.push_back(value(sym.rhs[i], xs)), fi.push_back(value(imp.rhs[i], xi));
    for (size_t i = 0; i < sym.outputs.size(); ++i)
      hs.push_back(value(sym.outputs[i], xs)), hi.push_back(value(imp.outputs[i], xi));
    expect_equal_vectors(fs, fi, 1e-12, "dx/dt");
    expect_equal_vectors(hs, hi, 1e-12, "outputs");
    const NumericLinearisation ls = numeric_linearisation(sym, p), li = numeric_linearisation(imp, p);
    expect_equal_vectors(ls.A, li.A, 1e-12, "A");
    expect_equal_vectors(ls.B, li.B, 1e-12, "B");
    expect_equal_vectors(ls.C, li.C, 1e-12, "C");
    expect_equal_vectors(ls.D, li.D, 1e-12, "D");
    EXPECT_EQ(condition_failed(sym, p), -1);
    EXPECT_EQ(condition_failed(imp, p), -1);
    // det M's stand-in against GiNaC's determinant of M at the same point.
    for (const ImplicitBlock& b : imp.implicit_blocks) {
      const double det =
          value(GiNaC::ex_to<GiNaC::matrix>(b.M.subs(params, GiNaC::subs_options::no_pattern)).determinant(), params);
      EXPECT_NEAR(value(b.det, xi), det, 1e-12 * std::fabs(det));
    }
  }
  return imp;
}

TEST(Implicit, ParallelChainEqualsTheSymbolicRoute) {
  const DerivedModel m = compare_routes(chain_network_text(4), 11);
  ASSERT_EQ(m.implicit_blocks.size(), 1u);
  EXPECT_EQ(m.implicit_blocks[0].nodes, (std::vector<std::string>{"n1", "n2", "n3", "n4"}));
}

TEST(Implicit, MasslessNodesOfEveryClass) {
  // mid: touched only by inerters (in M, no velocity state); tmid: springs only (eliminated);
  // fo: a damper and a spring (first-order).
  compare_routes(R"(network massless
param m1 = 300
param m2 = 40
param k1 = 20000
param kt = 180000
param c = 1500
param b1 = 100
param b2 = 80
param k3 = 5000
param c3 = 300
mass body sprung m1
mass wheel unsprung m2
spring s sprung unsprung k = k1
inerter i1 sprung mid b = b1
inerter i2 mid unsprung b = b2
damper d sprung unsprung c = c
spring t1 unsprung tmid k = kt
spring t2 tmid road k = 2*kt
damper cs sprung fo c = c3
spring ks fo unsprung k = k3
road road
output BA = acc(sprung)
output mid_vel = vel(mid)
output fo_vel = vel(fo)
output tmid = disp(tmid)
output fi = force(i1)
output tmid_acc = acc(tmid)
)",
                 12);
}

TEST(Implicit, NonlinearSpringStaysNonlinear) {
  const DerivedModel m = compare_routes(R"(network cubic
param m1 = 300
param m2 = 45
param m3 = 20
param k1 = 20000
param k3 = 4e6
param k2 = 150000
param b = 120
param b2 = 30
param c = 900
mass a n1 m1
mass w n2 m2
mass s n3 m3
spring sus n1 n2 F = k1*x + k3*x^3
inerter in n1 n2 b = b
inerter in2 n2 n3 b = b2
damper d n2 n3 c = c
spring tyre n3 road k = k2
road road
output BA = acc(n1)
output f = force(sus)
)",
                                        13);
  EXPECT_TRUE(m.nonlinear);
}

TEST(Implicit, InerterToGroundAndSeveralInputs) {
  // A TMDI on a two-storey building: the absorber's inerter to the ground couples it with the
  // floors through M; two base inputs (a delayed second road) and a white force on the top floor.
  compare_routes(R"(network tmdi
param m1 = 2000
param m2 = 1800
param ma = 100
param k1 = 4e5
param k2 = 3e5
param c1 = 2000
param c2 = 1500
param b1 = 200
param ka = 2e4
param ca = 300
param bg = 400
mass f1 x1 m1
mass f2 x2 m2
mass absorber xa ma
spring s1 x1 base k = k1
damper d1 x1 base c = c1
inerter i1 x1 base2 b = b1
spring s2 x2 x1 k = k2
damper d2 x2 x1 c = c2
spring sa xa x2 k = ka
damper da xa x2 c = ca
inerter ia xa x1 b = bg
inerter ig xa ground b = bg/2
road base
road base2 delay = 0.1
input wind x2 force white intensity = 1e4
output top = acc(x2)
output stroke = disp(xa) - disp(x2)
output fi = force(ig)
)",
                 14);
}

TEST(Implicit, ParameterDerivativeThroughTheStandIns) {
  const Network net = parse_network(chain_network_text(5));
  const DerivedModel m = derive_linear(net);
  ASSERT_EQ(m.implicit_blocks.size(), 1u);
  const ParameterDerivative d_dp(m);
  std::vector<double> p;
  for (const Param& q : net.params) p.push_back(q.value);
  const NumericLinearisation l0 = numeric_linearisation(m, p);
  for (const std::string name : {"b3", "m2", "k4"}) {
    const size_t k = static_cast<size_t>(
        std::find_if(net.params.begin(), net.params.end(), [&](const Param& q) { return q.name == name; }) -
        net.params.begin());
    GiNaC::exmap vals;
    for (size_t i = 0; i < p.size(); ++i) vals[m.params[i]] = GiNaC::numeric(p[i]);
    vals = implicit_values(m, vals);
    const double h = 1e-5 * p[k];
    std::vector<double> up = p, down = p;
    up[k] += h;
    down[k] -= h;
    const NumericLinearisation lu = numeric_linearisation(m, up), ld = numeric_linearisation(m, down);
    std::vector<double> exact, fd;
    for (unsigned r = 0; r < m.A.rows(); ++r)
      for (unsigned c = 0; c < m.A.cols(); ++c) {
        exact.push_back(value(d_dp(m.A(r, c), k), vals));
        fd.push_back((lu.A[r * m.A.cols() + c] - ld.A[r * m.A.cols() + c]) / (2 * h));
      }
    expect_equal_vectors(exact, fd, 1e-6, "dA/d" + name);
  }
  (void)l0;
}

TEST(Implicit, TwentyStoreyBuildingIsPolynomial) {
  const DerivedModel m = derive_linear(parse_network(shear_building_network_text(20)));
  ASSERT_EQ(m.implicit_blocks.size(), 1u);
  EXPECT_EQ(m.implicit_blocks[0].nodes.size(), 20u);
  EXPECT_EQ(m.states.size(), 40u);
  // a = W·r: every acceleration names each storey force once, not the exponentially many terms of
  // a symbolic M⁻¹ (its det alone has 3^19-odd monomials).
  for (const ex& f : m.rhs) EXPECT_LT(f.nops(), 200u);
  std::vector<double> p;
  for (const double v : m.param_default) p.push_back(v);
  EXPECT_EQ(condition_failed(m, p), -1);
  // A singular M (a storey's mass and inerters zero at the top) is refused by its condition.
  const Network net = parse_network(shear_building_network_text(20));
  std::vector<double> bad = p;
  for (size_t i = 0; i < net.params.size(); ++i)
    if (net.params[i].name == "m20" || net.params[i].name == "b20") bad[i] = 0;
  const int failed = condition_failed(m, bad);
  ASSERT_GE(failed, 0);
  EXPECT_NE(m.conditions[static_cast<size_t>(failed)].reason.find("inertance matrix is singular"), std::string::npos);
  EXPECT_THROW(numeric_linearisation(m, bad), Error);
}

}  // namespace
}  // namespace isd::synth::test
