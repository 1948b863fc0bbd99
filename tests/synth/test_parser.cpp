// Every statement kind of the network format, parsed right.
#include "synth_test_util.h"

namespace isd::synth::test {
namespace {

using GiNaC::ex;

const char* kAll = R"(# a comment line
network all_kinds   # trailing comment

param m1 = 320
param k = 2.5e4 [0, 3e4]
param c=1500[ -1 , 3000 ]
param eps = -0.5 [-1, 1]
param lam = 2*3^2      # a numeric expression

mass body sprung m1
mass extra sprung 2*m1
spring suspension sprung unsprung F = k*x + eps*x^3
spring tyre unsprung road k = 10*k
damper dl sprung unsprung c = c
damper dn sprung mid F = c*v + lam*v^3
inerter in mid unsprung b = m1/4
mass wheel unsprung 45
road road
output BA = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output F = force(tyre) + force(in) - 2*force(body)/m1
output V = vel(mid)
output G = disp(ground)
)";

TEST(Parser, EveryStatementKind) {
  const Network net = parse_network(kAll, "all.isd");
  EXPECT_EQ(net.name, "all_kinds");
  EXPECT_EQ(net.file, "all.isd");
  EXPECT_EQ(net.loc.line, 2);
  ASSERT_EQ(net.params.size(), 5u);
  EXPECT_EQ(net.params[0].name, "m1");
  EXPECT_EQ(net.params[0].value, 320);
  EXPECT_FALSE(net.params[0].lo);
  EXPECT_EQ(net.params[1].value, 25000);
  EXPECT_EQ(*net.params[1].lo, 0);
  EXPECT_EQ(*net.params[1].hi, 30000);
  EXPECT_EQ(net.params[2].value, 1500);
  EXPECT_EQ(*net.params[2].lo, -1);
  EXPECT_EQ(net.params[3].value, -0.5);
  EXPECT_EQ(net.params[4].value, 18);
  EXPECT_EQ(net.design_variables(), (std::vector<std::string>{"k", "c", "eps"}));
  EXPECT_EQ(net.params[1].loc.line, 5);
  EXPECT_EQ(net.params[1].loc.column, 7);

  ASSERT_EQ(net.elements.size(), 8u);
  const ex m1 = param(net, "m1"), k = param(net, "k"), c = param(net, "c"), eps = param(net, "eps");
  const Element& body = net.elements[0];
  EXPECT_EQ(body.kind, ElementKind::Mass);
  EXPECT_EQ(body.a, "sprung");
  EXPECT_TRUE(body.b.empty());
  EXPECT_TRUE((body.law - m1).is_zero());
  EXPECT_TRUE((net.elements[1].law - 2 * m1).is_zero());
  const Element& susp = *net.find_element("suspension");
  EXPECT_EQ(susp.kind, ElementKind::Spring);
  EXPECT_FALSE(susp.coefficient);
  EXPECT_TRUE((susp.law - (k * net.x + eps * GiNaC::pow(net.x, 3))).is_zero());
  const Element& tyre = *net.find_element("tyre");
  ASSERT_TRUE(tyre.coefficient);
  EXPECT_TRUE((*tyre.coefficient - 10 * k).is_zero());
  EXPECT_TRUE((tyre.law - 10 * k * net.x).is_zero());
  EXPECT_TRUE((net.find_element("dl")->law - c * net.v).is_zero());
  EXPECT_EQ(net.find_element("dn")->kind, ElementKind::Damper);
  const Element& in = *net.find_element("in");
  EXPECT_EQ(in.kind, ElementKind::Inerter);
  EXPECT_TRUE((in.law - m1 / 4).is_zero());
  EXPECT_EQ(in.loc.line, 16);
  EXPECT_EQ(in.loc.column, 1);
  EXPECT_TRUE((net.find_element("wheel")->law - 45).is_zero());

  EXPECT_EQ(net.nodes, (std::vector<std::string>{"sprung", "unsprung", "road", "mid"}));
  EXPECT_TRUE(net.has_node("mid"));
  EXPECT_FALSE(net.has_node("ground"));  // no element mentions it
  EXPECT_EQ(net.road_node, "road");
  EXPECT_EQ(net.road_loc.line, 18);
  EXPECT_EQ(net.road_loc.column, 6);

  ASSERT_EQ(net.outputs.size(), 5u);
  EXPECT_EQ(net.outputs[2].name, "F");
  // One placeholder per distinct observable, shared by all outputs.
  std::map<std::string, GiNaC::symbol> obs;
  for (const auto& [sym, o] : net.observables) obs.emplace(sym.get_name(), sym);
  EXPECT_EQ(obs.size(), 8u);
  ASSERT_TRUE(obs.count("acc(sprung)"));
  EXPECT_TRUE((net.outputs[0].expr - obs.at("acc(sprung)")).is_zero());
  EXPECT_TRUE((net.outputs[1].expr - (obs.at("disp(sprung)") - obs.at("disp(unsprung)"))).is_zero());
  EXPECT_TRUE(
      (net.outputs[2].expr - (obs.at("force(tyre)") + obs.at("force(in)") - 2 * obs.at("force(body)") / m1)).is_zero());
  for (const auto& [sym, o] : net.observables)
    if (sym.get_name() == "vel(mid)") {
      EXPECT_EQ(o.kind, ObservableKind::Vel);
      EXPECT_EQ(o.target, "mid");
    }
  const GiNaC::exmap d = net.defaults();
  EXPECT_DOUBLE_EQ(evaluate(k, d), 25000);
}

TEST(Parser, ConventionalPrecedenceAndExactNumbers) {
  auto value = [](const std::string& e) {
    const Network net =
        parse_network("network n\nparam a = 3\nspring s p ground k = 1\nroad p\noutput y = " + e + "\n");
    return net.outputs[0].expr.subs(net.defaults());
  };
  EXPECT_EQ(value("-a^2"), -9);                      // the sign binds looser than ^
  EXPECT_EQ(value("2^-1*a"), GiNaC::numeric(3, 2));  // a signed exponent takes only its operand
  EXPECT_EQ(value("2^3^2"), 512);                    // right associative
  EXPECT_EQ(value("a - 1 - 1"), 1);                  // left associative
  EXPECT_EQ(value("8/2/2"), 2);
  EXPECT_EQ(value("2.56e-4"), GiNaC::numeric(256, 1000000));  // exact, not a float
  EXPECT_EQ(value("(1 + 2) * 3"), 9);
  EXPECT_EQ(value("--a"), 3);
  EXPECT_EQ(value("sqrt(4)"), 2);
  EXPECT_EQ(value(".5 + 1."), GiNaC::numeric(3, 2));
}

TEST(Parser, ParameterNamesMayCollideWithGinacLiterals) {
  // GiNaC's parser reads I and Pi as constants; our private names keep them plain parameters.
  const Network net = parse_network("network n\nparam I = 2\nparam Pi = 3\nspring s p ground k = I*Pi\nroad p\n");
  EXPECT_DOUBLE_EQ(evaluate(*net.elements[0].coefficient, net.defaults()), 6.0);
}

TEST(Parser, ParametersMayBeUsedBeforeTheirLine) {
  const Network net = parse_network("network n\nspring s p ground k = kk\nroad p\nparam kk = 7\n");
  EXPECT_DOUBLE_EQ(evaluate(*net.elements[0].coefficient, net.defaults()), 7.0);
}

TEST(Parser, CrlfLineEndingsAndUtf8Comments) {
  const Network net =
      parse_network("network n\r\n# Feder — Dämpfer\r\nparam k = 1\r\nspring s p ground k = k\r\nroad p\r\n");
  EXPECT_EQ(net.params.size(), 1u);
  EXPECT_EQ(net.road_node, "p");
}

TEST(Parser, MegabyteLongLinesAreReadInLinearTime) {
  // A megabyte comment and a megabyte-long expression (a quadratic reader would take minutes and
  // hit the test timeout; the expression reader keeps sums in a loop, not in recursion).
  std::string sum = "k";
  sum.reserve(1 << 20);
  while (sum.size() < (1u << 20)) sum += " + k";
  const std::string text =
      "network n\n#" + std::string(1 << 20, 'x') + "\nparam k = 1\nspring s p ground k = " + sum + "\nroad p\n";
  const Network net = parse_network(text);
  EXPECT_DOUBLE_EQ(evaluate(*net.elements[0].coefficient, net.defaults()), static_cast<double>((sum.size() + 3) / 4));
}

TEST(Parser, ShippedNetworksParse) {
  for (const char* name : {"passive", "parallel_isd", "series_isd"}) {
    const Network net = parse_network_file(network_path(name));
    EXPECT_EQ(net.name, name);
    EXPECT_EQ(net.road_node, "road");
    EXPECT_EQ(net.outputs.size(), 3u);
  }
}

}  // namespace
}  // namespace isd::synth::test
