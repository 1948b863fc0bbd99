// Composable one-ports (docs/network-format.md, "Composing networks"): `use` and a filled `slot` give
// the same model as the same elements written inline (equations, outputs and transfer functions
// symbolically equal after mapping the names), nesting, the carrying of every kind of content,
// the port admittance of a part, and the refusals with their FILE:LINE:COL.
#include "synth_test_util.h"

#include "isd/synth/compose.h"
#include "isd/synth/problem.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace isd::synth::test {
namespace {

namespace fs = std::filesystem;
using GiNaC::ex;

// The quarter car with the seed paper's series strut written inline, its names as `use strut` makes them.
const char* kInline = R"(network inline_car
param m1 = 320
param m2 = 45
param k2 = 190000
param k = 17706 [0, 30000]
param b = 298.64 [0, 300]
param c = 1297 [0, 3000]
mass body sprung m1
mass wheel unsprung m2
spring spring sprung unsprung k = k
inerter inerter sprung mid b = b
damper damper mid unsprung c = c
spring tyre unsprung road k = k2
road road
output BA = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output DTL = force(tyre)
output DF = force(damper)
output XM = vel(mid)
)";

const char* kHostOutputs = R"(spring tyre unsprung road k = k2
road road
output BA = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output DTL = force(tyre)
output DF = force(strut.damper)
output XM = vel(strut.mid)
)";

const char* kHostHead = R"(param m1 = 320
param m2 = 45
param k2 = 190000
mass body sprung m1
mass wheel unsprung m2
)";

class Compose : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("isd-compose-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

// Maps every symbol of `composed` (parameters and states, by name after `rename`) onto `inline_`'s.
GiNaC::exmap name_map(const DerivedModel& composed, const DerivedModel& inline_,
                      const std::function<std::string(std::string)>& rename) {
  GiNaC::exmap m;
  auto find = [](const std::vector<std::string>& names, const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end()) throw std::invalid_argument("no " + n);
    return static_cast<size_t>(it - names.begin());
  };
  for (size_t i = 0; i < composed.params.size(); ++i)
    m[composed.params[i]] = inline_.params[find(inline_.param_names, rename(composed.param_names[i]))];
  for (size_t i = 0; i < composed.states.size(); ++i)
    m[composed.states[i]] = inline_.states[find(inline_.state_names, rename(composed.state_names[i]))];
  for (size_t i = 0; i < 3; ++i) m[composed.inputs[i]] = inline_.inputs[i];
  m[composed.s] = inline_.s;
  return m;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

void expect_same_model(const DerivedModel& composed, const DerivedModel& inline_,
                       const std::function<std::string(std::string)>& rename) {
  ASSERT_EQ(composed.state_names.size(), inline_.state_names.size());
  const GiNaC::exmap m = name_map(composed, inline_, rename);
  for (size_t i = 0; i < composed.states.size(); ++i) {
    const size_t j = state_index(inline_, rename(composed.state_names[i]));
    EXPECT_TRUE((composed.rhs[i].subs(m) - inline_.rhs[j]).normal().is_zero()) << composed.state_names[i];
  }
  ASSERT_EQ(composed.output_names, inline_.output_names);
  for (size_t i = 0; i < composed.outputs.size(); ++i) {
    EXPECT_TRUE((composed.outputs[i].subs(m) - inline_.outputs[i]).normal().is_zero()) << composed.output_names[i];
    EXPECT_TRUE((composed.transfer_functions[i].subs(m) - inline_.transfer_functions[i]).normal().is_zero())
        << composed.output_names[i];
  }
  for (size_t i = 0; i < composed.params.size(); ++i) {
    const size_t j = static_cast<size_t>(
        std::find(inline_.param_names.begin(), inline_.param_names.end(), rename(composed.param_names[i])) -
        inline_.param_names.begin());
    EXPECT_EQ(composed.param_default[i], inline_.param_default[j]) << composed.param_names[i];
    EXPECT_TRUE(std::isnan(inline_.param_lo[j]) ? std::isnan(composed.param_lo[i])
                                                : composed.param_lo[i] == inline_.param_lo[j]);
  }
}

TEST_F(Compose, UseOfTheShippedSeriesStrutEqualsTheInlineElements) {
  const Network net = parse_network(std::string("network used_car\n") + kHostHead +
                                    "use strut series_strut sprung unsprung\n" + kHostOutputs);
  EXPECT_NE(net.find_param("strut.k"), nullptr);
  EXPECT_TRUE(net.has_node("strut.mid"));
  ASSERT_NE(net.find_element("strut.damper"), nullptr);
  EXPECT_EQ(net.find_element("strut.damper")->a, "strut.mid");
  EXPECT_EQ(net.find_element("strut.damper")->b, "unsprung");
  EXPECT_EQ(net.design_variables(), (std::vector<std::string>{"strut.k", "strut.b", "strut.c"}));
  expect_same_model(derive(net), derive(parse_network(kInline)),
                    [](std::string n) { return replace_all(n, "strut.", ""); });
}

TEST_F(Compose, PartParametersAreUsableInObjectivesAndConstraints) {
  const Network net =
      parse_network(std::string("network used_car\n") + kHostHead + "use strut series_strut sprung unsprung\n" +
                    kHostOutputs + "objective J = rms(BA) + 1e-6*strut.c\nconstraint strut.c/strut.b <= 10\n");
  ASSERT_EQ(net.objectives.size(), 1u);
  EXPECT_TRUE(net.objectives[0].expr.has(net.find_param("strut.c")->symbol));
  const ConstraintStatement c = parse_constraint_option(net, "strut.k >= 2*strut.c");
  EXPECT_TRUE(c.lhs.is_equal(net.find_param("strut.k")->symbol));
  const CompiledProblemExpr compiled = compile_problem_expr(net, c.rhs, c.refs, "2*strut.c", c.loc);
  ASSERT_EQ(compiled.refs.size(), 1u);
  EXPECT_EQ(compiled.refs[0].name, "strut.c");
  EXPECT_THROW(parse_objective_option(net, "strut.nope"), Error);
}

TEST_F(Compose, FilledSlotEqualsTheInlineElements) {
  Network net = parse_network(std::string("network slot_car\n") + kHostHead + "slot strut sprung unsprung\n" +
                              "spring tyre unsprung road k = k2\nroad road\noutput BA = acc(sprung)\n"
                              "output SWS = disp(sprung) - disp(unsprung)\noutput DTL = force(tyre)\n");
  EXPECT_THROW(derive(net), Error);
  const std::string part = write("strut.isd",
                                 "network p\nport top bottom\nparam k = 17706 [0, 30000]\n"
                                 "param b = 298.64 [0, 300]\nparam c = 1297 [0, 3000]\n"
                                 "spring spring top bottom k = k\ninerter inerter top mid b = b\n"
                                 "damper damper mid bottom c = c\n");
  fill_slot(net, "strut", parse_network_file(part));
  EXPECT_TRUE(net.slots.empty());
  Network inline_ = parse_network(kInline);
  inline_.outputs.resize(3);  // BA, SWS, DTL
  expect_same_model(derive(net), derive(inline_), [](std::string n) { return replace_all(n, "strut.", ""); });
}

TEST_F(Compose, NestedUseNamesEveryLevel) {
  write("outer.isd",
        "network outer\nport a b\nparam kx = 1000\nuse inner series_strut a b\n"
        "spring extra a b k = kx\n");
  const Network net = parse_network(std::string("network nested\n") + kHostHead +
                                        "use s outer.isd sprung unsprung\nspring tyre unsprung road k = k2\n"
                                        "road road\noutput F = force(s.inner.damper)\noutput X = vel(s.inner.mid)\n"
                                        "output E = force(s.extra) + s.kx\n",
                                    (dir_ / "host.isd").string());
  for (const char* p : {"s.kx", "s.inner.k", "s.inner.b", "s.inner.c"}) EXPECT_NE(net.find_param(p), nullptr) << p;
  EXPECT_TRUE(net.has_node("s.inner.mid"));
  // Inline: the series strut with an extra spring kx in parallel, named as the nested parts are after
  // removing "s.inner." and "s.".
  const Network inline_ = parse_network(std::string("network nested_inline\n") + kHostHead +
                                        "param kx = 1000\nparam k = 17706 [0, 30000]\nparam b = 298.64 [0, 300]\n"
                                        "param c = 1297 [0, 3000]\nspring spring sprung unsprung k = k\n"
                                        "inerter inerter sprung mid b = b\ndamper damper mid unsprung c = c\n"
                                        "spring extra sprung unsprung k = kx\nspring tyre unsprung road k = k2\n"
                                        "road road\noutput F = force(damper)\noutput X = vel(mid)\n"
                                        "output E = force(extra) + kx\n");
  expect_same_model(derive(net), derive(inline_),
                    [](std::string n) { return replace_all(replace_all(n, "s.inner.", ""), "s.", ""); });
}

TEST_F(Compose, SeriesStrutAdmittanceIsKOverSPlusTheSeriesBranch) {
  const Network net = parse_network_file(std::string(ISD_PARTS_DIR) + "/series_strut.isd");
  EXPECT_EQ(net.port_a, "a");
  EXPECT_EQ(net.port_b, "b");
  EXPECT_TRUE(net.road_node.empty());
  const ex k = param(net, "k"), b = param(net, "b"), c = param(net, "c"), s = net.s;
  const ex y = admittance(net, net.port_a, net.port_b, net.s);
  EXPECT_TRUE((y - (k / s + b * c * s / (b * s + c))).normal().is_zero()) << y;
  // Not a vehicle: derive() says what to do instead.
  try {
    derive(net);
    FAIL() << "derive of a one-port";
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().line, 6) << e.what();
    EXPECT_NE(std::string(e.what()).find("isd derive"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("use NAME"), std::string::npos) << e.what();
  }
}

TEST_F(Compose, MaxwellAndParallelPartsHaveTheirAdmittances) {
  const Network mw = parse_network_file(std::string(ISD_PARTS_DIR) + "/maxwell_mount.isd");
  const ex k = param(mw, "k"), c = param(mw, "c");
  EXPECT_TRUE((admittance(mw, "a", "b", mw.s) - k * c / (c * mw.s + k)).normal().is_zero());
  const Network par = parse_network_file(std::string(ISD_PARTS_DIR) + "/parallel_strut.isd");
  const ex y = param(par, "k") / par.s + param(par, "c") + param(par, "b") * par.s;
  EXPECT_TRUE((admittance(par, "a", "b", par.s) - y).normal().is_zero());
}

// Levers and admittance elements are not parsed by this file's statements, so the part is built by
// hand: every kind of content must come across renamed and in the host's symbols.
TEST_F(Compose, EveryKindOfContentIsCarriedRenamedAndInTheHostsSymbols) {
  Network part;
  part.name = "kit";
  part.file = "kit.isd";
  part.port_a = "p";
  part.port_b = "n";
  part.nodes = {"p", "n", "m"};  // "r" is named by the damper and the lever only: an internal node all the same
  Param kp;
  kp.name = "kk";
  kp.value = 3;
  kp.lo = 1;
  kp.hi = 9;
  part.params.push_back(kp);
  const GiNaC::symbol kk = part.params[0].symbol;
  Element spring{"sp", ElementKind::Spring, "p", "m", kk * part.x + part.x * part.x * part.x, {}, {}, {}, {}, {}};
  Element adm{"y", ElementKind::Admittance, "m", "n", kk / part.s + 2, {}, {}, {}, {}, {}};
  Element mass{"ms", ElementKind::Mass, "m", "", kk, GiNaC::ex(kk), {}, {}, {}, {}};
  Element damper{"d", ElementKind::Damper, "r", "n", kk * part.v, GiNaC::ex(kk), {}, {}, {}, {}};
  part.elements = {spring, adm, mass, damper};
  part.levers.push_back(Lever{"lv", "p", "n", "m", "r", 2 * kk, {}, {}, {}, {}, {}, {}});
  part.slots.push_back(Slot{"hole", "m", "n", {}});
  part.sources.push_back({"kit.isd", "network kit\n"});

  Network host = parse_network(
      "network host\nparam M = 1\nmass body top M\nslot there top road\nroad road\n"
      "output X = disp(top)\n");
  const size_t sources = host.sources.size();
  fill_slot(host, "there", part);
  EXPECT_EQ(host.sources.size(), sources + 2);  // the fill and the part's file
  ASSERT_NE(host.find_param("there.kk"), nullptr);
  const GiNaC::symbol hk = host.find_param("there.kk")->symbol;
  EXPECT_EQ(*host.find_param("there.kk")->lo, 1);
  const Element* s = host.find_element("there.sp");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->a, "top");
  EXPECT_EQ(s->b, "there.m");
  EXPECT_TRUE((s->law - (hk * host.x + GiNaC::pow(host.x, 3))).expand().is_zero());
  const Element* y = host.find_element("there.y");
  ASSERT_NE(y, nullptr);
  EXPECT_EQ(y->kind, ElementKind::Admittance);
  EXPECT_EQ(y->b, "road");
  EXPECT_TRUE((y->law - (hk / host.s + 2)).normal().is_zero());
  EXPECT_FALSE(y->law.has(part.s));
  const Element* ms = host.find_element("there.ms");
  ASSERT_NE(ms, nullptr);
  EXPECT_EQ(ms->a, "there.m");
  EXPECT_TRUE(ms->coefficient->is_equal(hk));
  EXPECT_TRUE((host.find_element("there.d")->law - hk * host.v).expand().is_zero());
  ASSERT_EQ(host.levers.size(), 1u);
  const Lever& l = host.levers[0];
  EXPECT_EQ(l.name, "there.lv");
  EXPECT_EQ(std::vector<std::string>({l.a, l.b, l.c, l.d}),
            (std::vector<std::string>{"top", "road", "there.m", "there.r"}));
  EXPECT_TRUE((l.ratio - 2 * hk).is_zero());
  ASSERT_EQ(host.slots.size(), 1u);
  EXPECT_EQ(host.slots[0].name, "there.hole");
  EXPECT_EQ(host.slots[0].a, "there.m");
  EXPECT_EQ(host.slots[0].b, "road");
  EXPECT_TRUE(host.has_node("there.r"));
}

TEST_F(Compose, FillSlotsTakesNestedFillsInAnyOrderAndRefusesUnknownSlots) {
  write("holder.isd", "network holder\nport a b\nparam kh = 500\nspring s a b k = kh\nslot inner a b\n");
  Network net = parse_network(
      "network host\nparam M = 1\nmass body top M\nspring k top road k = 1000\nslot outer top road\nroad road\n"
      "output X = disp(top)\n");
  fill_slots(net, {{"outer.inner", std::string(ISD_PARTS_DIR) + "/parallel_strut.isd"},
                   {"outer", (dir_ / "holder.isd").string()}});
  EXPECT_TRUE(net.slots.empty());
  EXPECT_NE(net.find_param("outer.inner.c"), nullptr);
  EXPECT_NO_THROW(derive(net));

  Network other = parse_network(
      "network host\nparam M = 1\nmass body top M\nslot a top road\nslot b top ground\n"
      "road road\noutput X = disp(top)\n");
  try {
    fill_slots(other, {{"nope", "parallel_strut"}});
    FAIL() << "an unknown slot was filled";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has no slot 'nope' (its slots: a, b)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fill_slots(other, {{"a", "parallel_strut"}, {"a", "series_strut"}}), std::invalid_argument);
  EXPECT_THROW(fill_slots(other, {{"a", "no_such_part_anywhere"}}), std::invalid_argument);
}

TEST_F(Compose, UnfilledSlotIsAnErrorAtTheSlot) {
  const Network net = parse_network(
      "network host\nparam M = 1\nmass body top M\nspring k top road k = 1\n"
      "slot hole top road\nroad road\noutput X = disp(top)\n",
      "host.isd");
  for (int which = 0; which < 2; ++which) {
    try {
      if (which == 0)
        derive(net);
      else
        admittance(net, "top", "road", net.s);
      FAIL() << "an empty slot was derived";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("host.isd:5:1: error: slot 'hole'", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find("--fill hole="), std::string::npos) << e.what();
    }
  }
}

// The error's what() starts with FILE:LINE:COL.
void expect_error_at(const std::function<void()>& f, const std::string& where, const std::string& text) {
  try {
    f();
    FAIL() << "no error; expected " << where << " " << text;
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_EQ(w.rfind(where + ": error: ", 0), 0u) << w;
    EXPECT_NE(w.find(text), std::string::npos) << w;
  }
}

TEST_F(Compose, UnknownFileInUseIsAnErrorAtTheFile) {
  const std::string host = write("host.isd",
                                 "network host\nparam M = 1\nmass body top M\n"
                                 "use strut   missing_part.isd top road\nroad road\n");
  expect_error_at([&] { parse_network_file(host); }, host + ":4:13", "no part file 'missing_part.isd'");
  const std::string host2 = write("host2.isd", "network host\nuse strut no_such_shipped_part top road\nroad road\n");
  expect_error_at([&] { parse_network_file(host2); }, host2 + ":2:11", "no part file 'no_such_shipped_part'");
}

TEST_F(Compose, CycleOfUseIsAnErrorAtTheClosingUseWithTheChain) {
  const std::string a = write("a.isd", "network a\nport p n\nuse inner b.isd p n\n");
  const std::string b = write("b.isd", "network b\nport p n\nspring s p n k = 1\nuse back a.isd p n\n");
  try {
    parse_network_file(a);
    FAIL() << "a cycle was read";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_EQ(w.rfind(b + ":4:10: error: cycle of 'use': ", 0), 0u) << w;
    EXPECT_NE(w.find(a + " -> " + (dir_ / "b.isd").string() + " -> " + (dir_ / "a.isd").string()), std::string::npos)
        << w;
    EXPECT_NE(w.find(a + ":3:1: note: in part 'inner' used here"), std::string::npos) << w;
  }
  // A file that uses itself.
  const std::string self = write("self.isd", "network self\nport p n\nuse me self.isd p n\n");
  expect_error_at([&] { parse_network_file(self); }, self + ":3:8", "cycle of 'use'");
}

TEST_F(Compose, PortNodesMustBeNodes) {
  expect_error_at([] { parse_network("network p\nport a zz\nspring s a b k = 1\n", "p.isd"); }, "p.isd:2:8",
                  "port node 'zz' is not a node");
  expect_error_at([] { parse_network("network p\nport a a\nspring s a b k = 1\n", "p.isd"); }, "p.isd:2:8",
                  "must differ");
  expect_error_at([] { parse_network("network p\nport a b\nport a b\nspring s a b k = 1\n", "p.isd"); }, "p.isd:3:1",
                  "a second 'port'");
}

TEST_F(Compose, PartsThatAreNotOnePortsAreRefused) {
  write("noport.isd", "network noport\nparam k = 1\nspring s a b k = k\nroad b\n");
  write("road.isd", "network withroad\nport a b\nspring s a b k = 1\nroad b\n");
  write("ground.isd", "network grounded\nport a b\nspring s a b k = 1\ndamper d a ground c = 1\n");
  const std::string head = "network host\nparam M = 1\nmass body top M\nspring k top road k = 1\n";
  const std::string h1 = write("h1.isd", head + "use x noport.isd top road\nroad road\n");
  expect_error_at([&] { parse_network_file(h1); }, h1 + ":5:1", "is not a one-port");
  const std::string h2 = write("h2.isd", head + "use x road.isd top road\nroad road\n");
  expect_error_at([&] { parse_network_file(h2); }, h2 + ":5:1", "has a 'road' statement");
  const std::string h3 = write("h3.isd", head + "use x ground.isd top road\nroad road\n");
  expect_error_at([&] { parse_network_file(h3); }, (dir_ / "ground.isd").string() + ":4:12", "touches 'ground'");
  // Ground as a port node is fine: it becomes the host's node.
  write("toground.isd", "network tg\nport a ground\ndamper d a ground c = 3\n");
  const std::string h4 = write("h4.isd", head + "use x toground.isd top road\nroad road\noutput F = force(x.d)\n");
  const Network n4 = parse_network_file(h4);
  EXPECT_EQ(n4.find_element("x.d")->b, "road");
  // Two uses of one name, and an error inside a part keeps the part's location.
  const std::string h5 = write("h5.isd", head + "use x toground.isd top road\nslot x top road\nroad road\n");
  expect_error_at([&] { parse_network_file(h5); }, h5 + ":6:6", "duplicate name 'x'");
  write("bad.isd", "network bad\nport a b\nspring s a b k = nope\n");
  const std::string h6 = write("h6.isd", head + "use x bad.isd top road\nroad road\n");
  expect_error_at([&] { parse_network_file(h6); }, (dir_ / "bad.isd").string() + ":3:18", "unknown parameter 'nope'");
}

TEST_F(Compose, DottedNamesAreReferencesOnly) {
  expect_error_at([] { parse_network("network n\nparam a.b = 1\n", "n.isd"); }, "n.isd:2:7", "invalid name");
  expect_error_at(
      [] {
        parse_network(
            "network n\nparam M = 1\nmass body top M\nspring s top road k = 1\nroad road\n"
            "output X = disp(top.)\n",
            "n.isd");
      },
      "n.isd:6:17", "bad name 'top.'");
  expect_error_at(
      [] {
        parse_network(
            "network n\nparam M = 1\nmass body top M\nspring s top road k = 1\nroad road\n"
            "output X = force(strut.damper)\n",
            "n.isd");
      },
      "n.isd:6:18", "unknown element 'strut.damper'");
}

TEST_F(Compose, CompositionTextChangesWithAPartFile) {
  write("p.isd", "network p\nport a b\nparam c = 10\ndamper d a b c = c\n");
  const std::string host = write("host.isd",
                                 "network host\nparam M = 1\nmass body top M\nspring k top road k = 1\n"
                                 "use x p.isd top road\nroad road\noutput X = disp(top)\n");
  const std::string before = composition_text(parse_network_file(host));
  write("p.isd", "network p\nport a b\nparam c = 11\ndamper d a b c = c\n");
  const std::string after = composition_text(parse_network_file(host));
  EXPECT_NE(before, after);
  // A network of one file is keyed by its text alone, as before composition existed.
  const std::string plain = "network plain\nparam M = 1\nmass body top M\nspring k top road k = 1\nroad road\n";
  EXPECT_EQ(composition_text(parse_network(plain)), plain);
}

// `use NAME FILE A B PARAM = NUMBER …` gives the part's parameters this use's defaults (a vehicle's
// own strut values), keeping the part's bounds; the model is otherwise the same.
TEST_F(Compose, UseWithValuesSetsThePartsDefaultsOnly) {
  const Network plain = parse_network(std::string("network car\n") + kHostHead +
                                      "use strut series_strut sprung unsprung\n" + kHostOutputs);
  const Network valued = parse_network(std::string("network car\n") + kHostHead +
                                       "use strut series_strut sprung unsprung k = 20000 c=1500\n" + kHostOutputs);
  EXPECT_EQ(valued.find_param("strut.k")->value, 20000.0);
  EXPECT_EQ(valued.find_param("strut.c")->value, 1500.0);
  EXPECT_EQ(valued.find_param("strut.b")->value, plain.find_param("strut.b")->value);
  EXPECT_EQ(*valued.find_param("strut.k")->hi, *plain.find_param("strut.k")->hi);
  const DerivedModel a = derive(plain), b = derive(valued);
  ASSERT_EQ(a.rhs.size(), b.rhs.size());
  for (size_t i = 0; i < a.rhs.size(); ++i) EXPECT_EQ(canonical_string(a.rhs[i]), canonical_string(b.rhs[i]));
}

TEST_F(Compose, UseWithValuesRefusesUnknownRepeatedNonNumericAndOutOfBoundsValues) {
  const std::string head = std::string("network car\n") + kHostHead;  // the use is on line 7
  auto at = [&](const std::string& tail, const std::string& where, const std::string& text) {
    const std::string file =
        write("car.isd", head + "use strut series_strut sprung unsprung " + tail + "\n" + kHostOutputs);
    expect_error_at([&] { parse_network_file(file); }, file + ":" + where, text);
  };
  at("q = 3", "7:40",
     "part 'strut' (" + std::string(ISD_PARTS_DIR) + "/series_strut.isd) has no parameter 'q' (it has: k, b, c)");
  at("c = 1 c = 2", "7:46", "'c' is given twice");
  at("c = 1x", "7:44", "'1x' is not a number");
  at("c = 15000", "7:44", "c = 15000 is outside the bounds [0, 3000] the part gives it");
  at("c =", "7:43", "'use' is missing the NUMBER of 'c ='");
}

// ---- limits (issue 28): refused before the work, with FILE:LINE:COL --------------------------------

/// Sets an environment variable for one scope.
struct ScopedEnv {
  std::string name;
  ScopedEnv(const char* n, const char* value) : name(n) { ::setenv(n, value, 1); }
  ~ScopedEnv() { ::unsetenv(name.c_str()); }
};

class ComposeLimits : public Compose {
 protected:
  // A chain of `n` files, each using the next; the last holds one damper. Returns the first.
  std::string write_chain(int n) const {
    std::string first;
    for (int k = n - 1; k >= 0; --k) {
      std::string t = "network p" + std::to_string(k) + "\nport a b\n";
      t += k + 1 < n ? "use u p" + std::to_string(k + 1) + ".isd a b\n" : "damper d a b c = 1\n";
      first = write("p" + std::to_string(k) + ".isd", t);
    }
    return first;
  }
};

TEST_F(ComposeLimits, DeepUseNestingIsRefusedAtTheLimitNotACrash) {
  // 1 500 nested files once overflowed the stack (recursive parsing): SIGSEGV.
  const std::string first = write_chain(1500);
  expect_error_at([&] { parse_network_file(first); }, (dir_ / "p63.isd").string() + ":3:7",
                  "'use' nested more than 64 files deep");
  try {
    parse_network_file(first);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ISD_MAX_USE_DEPTH"), std::string::npos) << e.what();
  }
}

TEST_F(ComposeLimits, DeepUseNestingWithinARaisedLimitIsReadIteratively) {
  const std::string first = write_chain(1500);
  const ScopedEnv depth("ISD_MAX_USE_DEPTH", "2000");
  const Network net = parse_network_file(first);
  ASSERT_EQ(net.elements.size(), 1u);
  std::string name;
  for (int k = 0; k < 1499; ++k) name += "u.";
  EXPECT_EQ(net.elements[0].name, name + "d");
  EXPECT_EQ(net.elements[0].a, "a");
  EXPECT_EQ(net.sources.size(), 1500u);  // every file once in the composition's key
}

TEST_F(ComposeLimits, ExponentialCompositionIsRefusedUpFrontWithItsCount) {
  // 15 files, each using the next twice: 2^14 dampers from a few hundred bytes.
  for (int k = 14; k >= 0; --k) {
    std::string t = "network e" + std::to_string(k) + "\nport a b\n";
    t += k < 14 ? "use x e" + std::to_string(k + 1) + ".isd a b\nuse y e" + std::to_string(k + 1) + ".isd a b\n"
                : "damper d a b c = 1\n";
    write("e" + std::to_string(k) + ".isd", t);
  }
  const std::string host = write("host.isd",
                                 "network host\nmass m top 1\nspring k top road k = 1\n"
                                 "use strut e0.isd top road\nroad road\n");
  // Refused where the running count passes the limit: at the `use` that brings e0's 16 384 dampers.
  expect_error_at([&] { parse_network_file(host); }, host + ":4:11", "would have 16386 elements");
  try {
    parse_network_file(host);
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("more than the limit of 5000; set ISD_MAX_ELEMENTS"), std::string::npos) << w;
  }
  // Under a raised limit the same files are only as big as they say: e3 is 2^11 dampers.
  const ScopedEnv elements("ISD_MAX_ELEMENTS", "3000");
  const Network e3 = parse_network_file((dir_ / "e3.isd").string());
  EXPECT_EQ(e3.elements.size(), 2048u);
}

TEST_F(ComposeLimits, TooManyStatementsAreRefusedAtTheFirstOneOverTheLimit) {
  std::string springs = "network many\nmass m top 1\nroad road\n";
  for (int k = 0; k < 100000; ++k) springs += "spring s" + std::to_string(k) + " top road k = 1\n";
  expect_error_at([&] { parse_network(springs, "many.isd"); }, "many.isd:50001:1", "more than 50000 statements");
  std::string params = "network unused\nmass m top 1\nspring s top road k = 1\nroad road\n";
  for (int k = 0; k < 800000; ++k) params += "param p" + std::to_string(k) + " = 1\n";
  expect_error_at([&] { parse_network(params, "unused.isd"); }, "unused.isd:50001:1", "ISD_MAX_STATEMENTS");
  // Within the statement limit, the element and parameter limits hold.
  const ScopedEnv statements("ISD_MAX_STATEMENTS", "1000000");
  expect_error_at([&] { parse_network(springs, "many.isd"); }, "many.isd:5003:1",
                  "would have 100001 elements, more than the limit of 5000");
  expect_error_at([&] { parse_network(params, "unused.isd"); }, "unused.isd:1005:1",
                  "would have 800000 parameters, more than the limit of 1000; set ISD_MAX_PARAMS");
}

TEST_F(ComposeLimits, ALimitSetToNonsenseIsAnError) {
  const ScopedEnv bad("ISD_MAX_ELEMENTS", "lots");
  expect_error_at([] { parse_network("network n\nmass m a 1\nspring s a road k = 1\nroad road\n", "n.isd"); },
                  "ISD_MAX_ELEMENTS", "is not a positive whole number");
}

}  // namespace
}  // namespace isd::synth::test
