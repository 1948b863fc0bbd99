// The seed paper's networks derive to its equations of motion (Eqs. (2)-(7)), checked as symbolic
// identities, never by comparing printed text (GiNaC's term order is not reproducible).
#include "synth_test_util.h"

#include <set>

namespace isd::synth::test {
namespace {

using GiNaC::ex;

bool is_identity(const ex& a, const ex& b) { return (a - b).normal().is_zero(); }

TEST(PaperParallel, EquationsOfMotionAreEqs2And6) {
  const Network net = parse_network_file(network_path("parallel_isd"));
  const DerivedModel m = derive(net);
  ASSERT_EQ(m.state_names, (std::vector<std::string>{"x_sprung", "v_sprung", "x_unsprung", "v_unsprung"}));
  const ex x1 = state(m, "x_sprung"), v1 = state(m, "v_sprung"), x2 = state(m, "x_unsprung"),
           v2 = state(m, "v_unsprung");
  const ex a1 = m.rhs[state_index(m, "v_sprung")], a2 = m.rhs[state_index(m, "v_unsprung")];
  EXPECT_TRUE(is_identity(m.rhs[state_index(m, "x_sprung")], v1));
  EXPECT_TRUE(is_identity(m.rhs[state_index(m, "x_unsprung")], v2));
  const ex m1 = param(net, "m1"), m2 = param(net, "m2"), k1 = param(net, "k1"), k2 = param(net, "k2");
  const ex b = param(net, "b"), c = param(net, "c"), eps = param(net, "eps"), k3 = param(net, "k3");
  const ex q = m.inputs[0];
  // m1 ẍ1 + k1(x1−x2) + εk3(x1−x2)³ + c(ẋ1−ẋ2) + b(ẍ1−ẍ2) = 0 and m2 ẍ2 − [same] + k2(x2−q) = 0.
  const ex suspension = k1 * (x1 - x2) + eps * k3 * GiNaC::pow(x1 - x2, 3) + c * (v1 - v2) + b * (a1 - a2);
  EXPECT_TRUE((m1 * a1 + suspension).normal().is_zero());
  EXPECT_TRUE((m2 * a2 - suspension + k2 * (x2 - q)).normal().is_zero());
  EXPECT_TRUE(m.nonlinear);
  EXPECT_EQ(m.input_order, 0);
}

// The Laplace-domain quarter car with suspension admittance-times-s Z(s): X1, X2 per unit Q.
struct QuarterCar {
  ex X1, X2;
};
QuarterCar solve_quarter_car(const ex& m1, const ex& m2, const ex& k2, const ex& Z, const ex& s) {
  // (m1 s² + Z) X1 − Z X2 = 0;  −Z X1 + (m2 s² + Z + k2) X2 = k2 Q, Q = 1.
  const ex det = (m1 * s * s + Z) * (m2 * s * s + Z + k2) - Z * Z;
  return {Z * k2 / det, (m1 * s * s + Z) * k2 / det};
}

void expect_quarter_car_tfs(const DerivedModel& m, const QuarterCar& qc) {
  const ex& s = m.s;
  EXPECT_TRUE(is_identity(m.transfer_functions[output_index(m, "BA")], s * s * qc.X1));
  EXPECT_TRUE(is_identity(m.transfer_functions[output_index(m, "SWS")], qc.X1 - qc.X2));
  // DTL = force(tyre): the tyre spring runs unsprung → road, deflection x2 − q.
  EXPECT_TRUE(is_identity(m.transfer_functions[output_index(m, "DTL")], m.params[2] * (qc.X2 - 1)));
}

TEST(PaperParallel, TransferFunctionsSolveTheLaplaceEquations) {
  const Network net = parse_network_file(network_path("parallel_isd"));
  const DerivedModel m = derive(net);
  const ex& s = m.s;
  const ex Z = param(net, "k1") + param(net, "c") * s + param(net, "b") * s * s;
  ASSERT_EQ(m.param_names[2], "k2");
  expect_quarter_car_tfs(m, solve_quarter_car(param(net, "m1"), param(net, "m2"), param(net, "k2"), Z, s));
}

TEST(PaperSeries, TransferFunctionsSolveEqs4And7) {
  const Network net = parse_network_file(network_path("series_isd"));
  const DerivedModel m = derive(net);
  const ex& s = m.s;
  const ex b = param(net, "b"), c = param(net, "c");
  const ex T = b * c * s / (b * s + c);
  // m1 s²X1 + k1(X1−X2) + s T(s)(X1−X2) = 0, m2 s²X2 − k1(X1−X2) − sT(X1−X2) + k2(X2−Q) = 0.
  const ex Z = param(net, "k1") + s * T;
  ASSERT_EQ(m.param_names[2], "k2");
  expect_quarter_car_tfs(m, solve_quarter_car(param(net, "m1"), param(net, "m2"), param(net, "k2"), Z, s));
}

TEST(PaperSeries, MidNodeHasOneVelocityStateAndNoCyclicDisplacement) {
  const Network net = parse_network_file(network_path("series_isd"));
  const DerivedModel m = derive(net);
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"x_sprung", "v_sprung", "x_unsprung", "v_unsprung", "v_mid"}));
  // No zero eigenvalue: det A ≠ 0 at the defaults (a kept cyclic x_mid would make it vanish).
  const double detA = evaluate(m.A.determinant(), net.defaults());
  EXPECT_GT(std::abs(detA), 1e-6);
  // The branch's inertance matrix is singular when b = 0: reported as a condition with its det.
  const ex b = param(net, "b"), m1 = param(net, "m1"), m2 = param(net, "m2");
  bool found = false;
  for (const Condition& cnd : m.conditions)
    if ((cnd.expr - b * m1 * m2).normal().is_zero()) {
      found = true;
      EXPECT_NE(cnd.reason.find("inertance matrix is singular"), std::string::npos) << cnd.reason;
    }
  EXPECT_TRUE(found);
}

TEST(PaperSeries, AdmittanceIsSpringPlusSeriesBranch) {
  const Network net = parse_network_file(network_path("series_isd"));
  const GiNaC::symbol s("s");
  const ex k1 = param(net, "k1"), b = param(net, "b"), c = param(net, "c");
  EXPECT_TRUE(is_identity(admittance(net, "sprung", "unsprung", s), k1 / s + b * c * s / (b * s + c)));
  // Port orientation does not matter for a one-port.
  EXPECT_TRUE(is_identity(admittance(net, "unsprung", "sprung", s), k1 / s + b * c * s / (b * s + c)));
}

TEST(PaperSeries, BareInerterDamperBranchAdmittance) {
  const Network net = parse_network(
      "network branch\nparam b = 300\nparam c = 1300\n"
      "inerter i a mid b = b\ndamper d mid z c = c\nroad z\n");
  const GiNaC::symbol s("s");
  const ex b = param(net, "b"), c = param(net, "c");
  EXPECT_TRUE(is_identity(admittance(net, "a", "z", s), b * c * s / (b * s + c)));
}

TEST(PaperNetworks, ModelsUseOnlyStatesInputsAndParameters) {
  for (const char* name : {"passive", "parallel_isd", "series_isd"}) {
    const Network net = parse_network_file(network_path(name));
    const DerivedModel m = derive(net);
    std::set<ex, GiNaC::ex_is_less> allowed(m.states.begin(), m.states.end());
    allowed.insert(m.inputs.begin(), m.inputs.end());
    for (const Param& p : net.params) allowed.insert(p.symbol);  // derive must use the network's own symbols
    auto check = [&](const ex& e) {
      for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it) {
        if (GiNaC::is_a<GiNaC::symbol>(*it)) {
          EXPECT_TRUE(allowed.count(*it)) << name << ": " << *it << " in " << e;
        }
      }
    };
    for (const ex& f : m.rhs) check(f);
    for (const ex& h : m.outputs) check(h);
    // Transfer functions: s and parameters only.
    std::set<ex, GiNaC::ex_is_less> tf_allowed{m.s};
    for (const Param& p : net.params) tf_allowed.insert(p.symbol);
    for (const ex& h : m.transfer_functions)
      for (auto it = h.preorder_begin(); it != h.preorder_end(); ++it) {
        if (GiNaC::is_a<GiNaC::symbol>(*it)) {
          EXPECT_TRUE(tf_allowed.count(*it)) << name << ": " << *it;
        }
      }
    EXPECT_EQ(m.param_names.size(), net.params.size());
    EXPECT_EQ(m.A.rows(), m.states.size());
    EXPECT_EQ(m.B.cols(), 3u);
    EXPECT_EQ(m.D.cols(), 3u);
    EXPECT_EQ(m.output_names, (std::vector<std::string>{"BA", "SWS", "DTL"}));
  }
}

TEST(PaperPassive, LinearisationDropsTheCubicTerm) {
  const Network net = parse_network_file(network_path("passive"));
  const DerivedModel m = derive(net);
  const size_t iv = state_index(m, "v_sprung"), ix = state_index(m, "x_sprung");
  EXPECT_TRUE((m.A(iv, ix) + param(net, "k1") / param(net, "m1")).normal().is_zero()) << m.A(iv, ix);
  EXPECT_TRUE(m.nonlinear);  // eps*k3*x^3 stays in f
  EXPECT_EQ(m.output_input_order[output_index(m, "DTL")], 0);
  EXPECT_EQ(m.output_input_order[output_index(m, "SWS")], -1);
  // The derivation refers to the parameter symbols of the parsed network.
  for (size_t i = 0; i < net.params.size(); ++i) EXPECT_TRUE(m.params[i] == net.params[i].symbol);
  EXPECT_TRUE(std::isnan(m.param_lo[0]));
  EXPECT_EQ(m.param_lo[3], 0);
  EXPECT_EQ(m.param_hi[3], 30000);
}

}  // namespace
}  // namespace isd::synth::test
