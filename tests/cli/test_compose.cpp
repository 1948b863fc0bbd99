// Composable one-ports on the command line (docs/network-format.md "Composing networks", docs/cli.md
// --fill): `use` and `--fill` give the RMS of the same elements written inline, `--set PART.param`
// reaches a part's parameter, `isd derive PORTFILE` prints the admittance, and the refusals exit 2
// with FILE:LINE:COL.
#include "run_isd.h"

#include <ginac/ginac.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kParts = std::string(ISD_NETWORKS_DIR) + "/../parts";

const char* kHead = R"(param m1 = 320
param m2 = 45
param k2 = 190000
mass body sprung m1
mass wheel unsprung m2
spring tyre unsprung road k = k2
road road
output BA = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output DTL = force(tyre)
)";

// parts/series_strut.isd's elements written out, with its parameter names.
const char* kInlineStrut = R"(param k = 17706 [0, 30000]
param b = 298.64 [0, 300]
param c = 1297 [0, 3000]
spring spring sprung unsprung k = k
inerter inerter sprung mid b = b
damper damper mid unsprung c = c
)";

using Result = isd::test::CliResult;

class Compose : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("isd-compose-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write("inline.isd", std::string("network inline_car\n") + kHead + kInlineStrut);
    write("used.isd", std::string("network used_car\n") + kHead + "use strut series_strut sprung unsprung\n");
    write("slotted.isd", std::string("network slotted_car\n") + kHead + "slot strut sprung unsprung\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }
  Result isd(const std::string& args) const { return isd::test::run_isd(dir_, dir_ / "cache", args); }
  json rms(const std::string& args) const {
    const Result r = isd("rms " + args + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
    try {
      return json::parse(r.out).at("rms");
    } catch (const std::exception& e) {
      ADD_FAILURE() << args << ": " << e.what() << "\n" << r.out << r.err;
      return json::object();
    }
  }
  fs::path dir_;
};

void expect_same_rms(const json& a, const json& b) {
  for (const char* o : {"BA", "SWS", "DTL"}) {
    ASSERT_TRUE(a.contains(o) && b.contains(o)) << a << " vs " << b;
    const double x = a[o].get<double>(), y = b[o].get<double>();
    EXPECT_NEAR(x, y, 1e-9 * std::fabs(y)) << o;
  }
}

TEST_F(Compose, UseAndFillGiveTheRmsOfTheInlineElementsAndSetReachesThePart) {
  const json inline_ = rms("inline.isd"), used = rms("used.isd"), filled = rms("slotted.isd --fill strut=series_strut");
  expect_same_rms(used, inline_);
  expect_same_rms(filled, inline_);
  // The part's parameter under its prefixed name: the same change as in the inline car, and a change.
  const json inline_c = rms("inline.isd --set c=2500");
  expect_same_rms(rms("used.isd --set strut.c=2500"), inline_c);
  expect_same_rms(rms("slotted.isd --fill strut=series_strut --set strut.c=2500"), inline_c);
  EXPECT_GT(std::fabs(inline_c["SWS"].get<double>() - inline_["SWS"].get<double>()),
            1e-3 * inline_["SWS"].get<double>());
  // A fill given as a path relative to the working directory.
  expect_same_rms(rms("slotted.isd --fill strut=" + kParts + "/series_strut.isd"), inline_);
}

TEST_F(Compose, DeriveOfAPortFilePrintsItsAdmittance) {
  const Result r = isd("derive " + kParts + "/series_strut.isd --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["port"], json({"a", "b"}));
  EXPECT_TRUE(j["states"].empty());
  GiNaC::symbol k("k"), b("b"), c("c"), s("s");
  GiNaC::symtab table{{"k", k}, {"b", b}, {"c", c}, {"s", s}};
  GiNaC::parser reader(table, true);
  const GiNaC::ex y = reader(j["admittance"].get<std::string>());
  EXPECT_TRUE((y - (k / s + b * c * s / (b * s + c))).normal().is_zero()) << y;
  // The text form says the same, and a vehicle with a port: --port defaults to it.
  const Result text = isd("derive " + kParts + "/series_strut.isd");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("admittance Y(s) = F/V between a and b"), std::string::npos) << text.out;
}

TEST_F(Compose, DeriveShowsThePrefixedNamesOfNestedParts) {
  write("outer.isd",
        "network outer\nport top bottom\nparam kx = 1000\nuse inner series_strut top bottom\n"
        "spring extra top bottom k = kx\n");
  write("nested.isd", std::string("network nested\n") + kHead +
                          "use s outer.isd sprung unsprung\noutput F = force(s.inner.damper)\n");
  const Result r = isd("derive nested.isd --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* p : {"s.kx", "s.inner.k", "s.inner.b", "s.inner.c"}) EXPECT_TRUE(j["parameters"].contains(p)) << p;
  EXPECT_NE(std::find(j["states"].begin(), j["states"].end(), "v_s.inner.mid"), j["states"].end()) << j["states"];
  EXPECT_TRUE(j["transfer_functions"].contains("F"));
}

TEST_F(Compose, CodegenOfAFilledSlotKeepsDottedNamesInStringLiterals) {
  const Result r = isd("codegen slotted.isd --fill strut=parallel_strut -o out");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string source;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "out"))
    if (e.path().extension() == ".cpp") source += isd::test::slurp(e.path());
  ASSERT_NE(source.find("\"strut.c\""), std::string::npos);
  // Every mention of a dotted name is inside a string literal: scan the code, skipping literals
  // (with their escapes) and comments, and look for the part's prefix outside them.
  std::string code;
  for (size_t i = 0; i < source.size(); ++i) {
    if (source[i] == '"') {
      for (++i; i < source.size() && source[i] != '"'; ++i)
        if (source[i] == '\\') ++i;
      code += "\"\"";
    } else if (source.compare(i, 2, "//") == 0) {
      i = source.find('\n', i);
      if (i == std::string::npos) break;
      code += '\n';
    } else {
      code += source[i];
    }
  }
  EXPECT_EQ(code.find("strut"), std::string::npos) << code.substr(code.find("strut") - 40, 80);
  EXPECT_NE(code.find("isd_model"), std::string::npos);  // the scan kept the code
}

// Each refusal: exit 2, and the first line of stderr as given.
void expect_refusal(const Result& r, const std::string& starts, const std::string& contains) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind(starts, 0), 0u) << r.err;
  EXPECT_NE(r.err.find(contains), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(Compose, RefusalsSayWhereAndWhatToDo) {
  // A one-port is not a vehicle.
  const Result port = isd("rms " + kParts + "/series_strut.isd");
  expect_refusal(port, kParts + "/series_strut.isd:6:1: error: 'series_strut' is a one-port", "isd derive");
  EXPECT_NE(port.err.find("--fill"), std::string::npos);
  // An empty slot, in every subcommand that derives.
  for (const char* cmd : {"rms", "derive", "freq --from 1 --to 2 --points 3", "simulate --duration 1"})
    expect_refusal(isd(std::string(cmd) + " slotted.isd"), "slotted.isd:12:1: error: slot 'strut'", "--fill strut=");
  // --fill of a slot that does not exist lists the slots; a malformed --fill; --fill where no network takes it.
  expect_refusal(isd("rms slotted.isd --fill nope=series_strut"), "isd: error: --fill nope:", "its slots: strut");
  expect_refusal(isd("rms used.isd --fill nope=series_strut"), "isd: error: --fill nope:", "it has no slots");
  expect_refusal(isd("rms slotted.isd --fill strut"), "isd: error: --fill expects NAME=FILE", "");
  expect_refusal(isd("rms slotted.isd --fill strut=no_such_part"), "isd: error: --fill strut=no_such_part",
                 "looked for");
  expect_refusal(isd("calibrate paper --fill strut=series_strut"), "isd: error: --fill strut=series_strut", "no slots");
  // use: an unknown file, a cycle (with the chain), a port node that no element names.
  write("unknown.isd", "network unknown\nuse strut nowhere.isd sprung road\nroad road\n");
  expect_refusal(isd("derive unknown.isd"), "unknown.isd:2:11: error: no part file 'nowhere.isd'", "nowhere.isd");
  write("a.isd", "network a\nport p n\nuse inner b.isd p n\n");
  write("b.isd", "network b\nport p n\nuse back a.isd p n\n");
  expect_refusal(isd("derive a.isd"), "b.isd:3:10: error: cycle of 'use': a.isd -> b.isd -> a.isd",
                 "a.isd:3:1: note: in part 'inner' used here");
  write("noport.isd", "network noport\nport p zz\nspring s p n k = 1\n");
  expect_refusal(isd("derive noport.isd"), "noport.isd:2:8: error: port node 'zz'", "no element");
}

TEST_F(Compose, AnExponentialCompositionIsRefusedWithExitTwoBeforeAnyWork) {
  // 15 files each using the next twice (2^14 dampers): refused at once, nothing compiled or cached.
  for (int k = 14; k >= 0; --k) {
    const std::string next = "e" + std::to_string(k + 1) + ".isd";
    write("e" + std::to_string(k) + ".isd",
          "network e" + std::to_string(k) + "\nport a b\n" +
              (k < 14 ? "use x " + next + " a b\nuse y " + next + " a b\n" : std::string("damper d a b c = 1\n")));
  }
  write("exp_car.isd", std::string("network exp_car\n") + kHead + "use strut e0.isd sprung unsprung\n");
  const Result r = isd("rms exp_car.isd");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("exp_car.isd:12:11: error: the network would have 16387 elements"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than the limit of 5000; set ISD_MAX_ELEMENTS"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "cache") && !fs::is_empty(dir_ / "cache")) << "work was done";
}

}  // namespace
