// `isd modes` and `isd derive --numeric` (#20, numeric linear analysis) against closed forms:
// one mass on a spring and a damper (ωn = √(k/m), ζ = c/(2√(km))), the undamped quarter car (the
// roots of m1 m2 ω⁴ − (k1 m1 + k1 m2 + k2 m1) ω² + k1 k2 = 0), the numeric A against the symbolic
// A of `derive --json` evaluated by hand, the transfer function's poles against the eigenvalues of
// A, and `derive --set` substituting the value in the symbolic model.
#include "run_isd.h"

#include "isd/support/files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = isd::test::CliResult;
constexpr double kPi = 3.14159265358979323846;

const char* kOneMass = R"(network one_mass
param m = 2
param k = 800
param c = 12
mass body top m
spring spring top road k = k
damper damper top road c = c
road road
output ACC = acc(top)
output X = disp(top)
)";

class LinearCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cache_ = fs::temp_directory_path() / ("isd-linear-cli-cache-" + std::to_string(::getpid()));
    fs::create_directories(cache_);
  }
  static void TearDownTestSuite() { fs::remove_all(cache_); }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("isd-linear-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    isd::support::write_file((dir_ / "one_mass.isd").string(), kOneMass);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Result isd(const std::string& args) const { return isd::test::run_isd(dir_, cache_, args); }
  fs::path dir_;
  static fs::path cache_;
};
fs::path LinearCli::cache_;

TEST_F(LinearCli, OneMassModeIsTheClosedForm) {
  for (const std::string c : {"12", "0.5", "60"}) {
    const Result r = isd("modes one_mass.isd --set c=" + c + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(r.out);
    ASSERT_EQ(j["modes"].size(), 1u) << r.out;
    const double m = 2, k = 800, cv = std::stod(c);
    EXPECT_NEAR(j["modes"][0]["frequency_hz"].get<double>(), std::sqrt(k / m) / (2 * kPi), 1e-12 * std::sqrt(k / m));
    EXPECT_NEAR(j["modes"][0]["damping_ratio"].get<double>(), cv / (2 * std::sqrt(k * m)), 1e-12);
    EXPECT_EQ(j["modes"][0]["shape"]["x_top"]["magnitude"].get<double>(), 1.0);
    EXPECT_TRUE(j["real_modes"].empty());
  }
}

TEST_F(LinearCli, OverdampedMassHasTwoRealModesWithTheirTimeConstants) {
  // c = 200 > 2√(km) = 80: λ = (−c ± √(c² − 4km))/(2m).
  const Result r = isd("modes one_mass.isd --set c=200 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["modes"].empty());
  ASSERT_EQ(j["real_modes"].size(), 2u);
  const double disc = std::sqrt(200.0 * 200.0 - 4 * 800.0 * 2);
  const double slow = (-200 + disc) / 4, fast = (-200 - disc) / 4;
  EXPECT_NEAR(j["real_modes"][0]["time_constant_s"].get<double>(), -1 / slow, 1e-12);
  EXPECT_NEAR(j["real_modes"][1]["time_constant_s"].get<double>(), -1 / fast, 1e-12);
}

TEST_F(LinearCli, UndampedQuarterCarModesAreTheRootsOfItsCharacteristicPolynomial) {
  const Result r = isd("modes passive --set c=0 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["modes"].size(), 2u) << r.out;
  // passive.isd: m1 = 320, m2 = 45, k1 = 21770, k2 = 190000 (read back from derive).
  const json d = json::parse(isd("derive passive --json").out);
  const double m1 = d["parameters"]["m1"]["value"], m2 = d["parameters"]["m2"]["value"],
               k1 = d["parameters"]["k1"]["value"], k2 = d["parameters"]["k2"]["value"];
  const double a = m1 * m2, b = -(k1 * m1 + k1 * m2 + k2 * m1), cc = k1 * k2;
  const double w2_low = (-b - std::sqrt(b * b - 4 * a * cc)) / (2 * a), w2_high = cc / (a * w2_low);
  EXPECT_NEAR(j["modes"][0]["frequency_hz"].get<double>(), std::sqrt(w2_low) / (2 * kPi), 1e-9);
  EXPECT_NEAR(j["modes"][1]["frequency_hz"].get<double>(), std::sqrt(w2_high) / (2 * kPi), 1e-9);
  for (const auto& mode : j["modes"]) EXPECT_NEAR(mode["damping_ratio"].get<double>(), 0.0, 1e-12);
  // The body mode moves the body most, the wheel-hop mode the wheel.
  EXPECT_EQ(j["modes"][0]["shape"]["x_sprung"]["magnitude"].get<double>(), 1.0);
  EXPECT_EQ(j["modes"][1]["shape"]["x_unsprung"]["magnitude"].get<double>(), 1.0);
}

TEST_F(LinearCli, NumericAIsTheSymbolicAEvaluated) {
  const Result r = isd("derive one_mass.isd --numeric --set k=1000 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["states"], json({"x_top", "v_top"}));
  EXPECT_EQ(j["A"], json({{0.0, 1.0}, {-500.0, -6.0}}));
  EXPECT_EQ(j["B"], json({{0.0, 0.0, 0.0}, {500.0, 6.0, 0.0}}));
  EXPECT_EQ(j["D"][1], json({0.0, 0.0, 0.0}));
  // X/Q = (c s + k)/(m s² + c s + k), monic: (6 s + 500)/(s² + 6 s + 500); zero at −500/6.
  EXPECT_EQ(j["transfer_functions"]["X"]["numerator"], json({6.0, 500.0}));
  EXPECT_EQ(j["transfer_functions"]["X"]["denominator"], json({1.0, 6.0, 500.0}));
  ASSERT_EQ(j["transfer_functions"]["X"]["zeros"].size(), 1u);
  EXPECT_NEAR(j["transfer_functions"]["X"]["zeros"][0][0].get<double>(), -500.0 / 6, 1e-12);
  // The poles of X/Q are the eigenvalues of A: −3 ± j√491.
  for (const auto& key : {"poles"}) {
    const auto& p = j["transfer_functions"]["X"][key];
    ASSERT_EQ(p.size(), 2u);
    for (const auto& z : p) {
      EXPECT_NEAR(z[0].get<double>(), -3.0, 1e-12);
      EXPECT_NEAR(std::abs(z[1].get<double>()), std::sqrt(491.0), 1e-12);
    }
  }
  for (const auto& z : j["eigenvalues"]) EXPECT_NEAR(z[0].get<double>(), -3.0, 1e-12);
}

TEST_F(LinearCli, NumericFormatsMatlabAndCsvCarryTheSameNumbers) {
  const Result m = isd("derive one_mass.isd --numeric --format matlab");
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_NE(m.out.find("A = [0 1;\n     -400 -6];"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("sys = ss(A, B, C, D"), std::string::npos);
  const Result c = isd("derive one_mass.isd --numeric --format csv");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(c.out.rfind("matrix,row,column,row_name,column_name,value\n", 0), 0u);
  EXPECT_NE(c.out.find("A,1,0,v_top,x_top,-400\n"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("B,1,1,v_top,qd,6\n"), std::string::npos) << c.out;
  const Result bad = isd("derive one_mass.isd --numeric --format xml");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--format must be json, matlab or csv"), std::string::npos) << bad.err;
  const Result without = isd("derive one_mass.isd --format csv");
  EXPECT_EQ(without.status, 2);
  EXPECT_NE(without.err.find("--numeric"), std::string::npos) << without.err;
}

// derive ignored --set before #20: the symbolic model printed k although k had been set.
TEST_F(LinearCli, DeriveSetWasIgnored) {
  const Result r = isd("derive one_mass.isd --set k=1000 --set c=0.5 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["parameters"]["k"]["value"].get<double>(), 1000.0);
  const std::string tf = j["transfer_functions"]["X"];
  EXPECT_EQ(tf.find('k'), std::string::npos) << tf;
  // (c s + k)/(m s² + c s + k) with c = 1/2 exactly, k = 1000, in lowest terms.
  EXPECT_EQ(tf, "(s + 2000)/(2*m*s^2 + s + 2000)");
  EXPECT_NE(tf.find('m'), std::string::npos) << tf;  // m was not set and stays a symbol
  const Result bad = isd("derive one_mass.isd --set kk=1");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("has no parameter 'kk'"), std::string::npos) << bad.err;
}

TEST_F(LinearCli, ModesSayTheRoadOptionsChangeNothing) {
  const Result r = isd("modes one_mass.isd --speed 30");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("does not depend on the road"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("frequency_Hz"), std::string::npos) << r.out;
}

TEST_F(LinearCli, ModesOfAnInadmissibleDesignAreRefusedByName) {
  const Result r = isd("modes one_mass.isd --set m=0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("m"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

// `isd freq` printed magnitudes only (#20): the linear method adds phase_deg, arg H(jω). One mass at
// ω = √(k/m): X/Q = (jcω + k)/(jcω) = 1 − j·k/(cω).
TEST_F(LinearCli, FreqPhaseIsTheArgumentOfTheTransferFunction) {
  const double m = 2, k = 800, c = 12, w = std::sqrt(k / m), f = w / (2 * kPi);
  char args[160];
  std::snprintf(args, sizeof args, "freq one_mass.isd --from %.17g --to %.17g --points 2 --json", f, f * 1.5);
  const Result r = isd(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["phase_deg"]["X"][0].get<double>(), std::atan2(-k / (c * w), 1.0) * 180 / kPi, 1e-9);
  EXPECT_NEAR(j["magnitude"]["X"][0].get<double>(), std::hypot(1.0, k / (c * w)), 1e-9);
  // The nonlinear methods give magnitudes only.
  std::snprintf(args, sizeof args, "freq one_mass.isd --from %.17g --to %.17g --points 2 --method sine-dwell --json", f,
                f * 1.5);
  const Result nl = isd(args);
  ASSERT_EQ(nl.status, 0) << nl.err;
  EXPECT_FALSE(json::parse(nl.out).contains("phase_deg"));
}

// Linear answers without a compiler (docs/codegen.md): with a compiler that fails and leaves a
// marker and an empty cache, every linear answer of a user's network runs, no compiler is run
// and nothing is written; simulation still compiles (and so fails here, naming the compiler). The
// covariance RMS equals the equivalent linearisation's, which runs the compiled model.
TEST_F(LinearCli, LinearAnswersOfAUserNetworkRunNoCompiler) {
  const fs::path marker = dir_ / "compiler-ran", cxx = dir_ / "failing-c++", empty = dir_ / "empty-cache";
  isd::support::write_file(cxx.string(), "#!/bin/sh\ntouch '" + marker.string() + "'\nexit 1\n");
  fs::permissions(cxx, fs::perms::owner_all);
  // A design variable, and only finite outputs (the scorer refuses a design with an infinite one).
  std::string bounded = kOneMass;
  bounded.replace(bounded.find("param c = 12"), 12, "param c = 12 [1, 100]");
  bounded.erase(bounded.find("output ACC"), std::string("output ACC = acc(top)\n").size());
  isd::support::write_file((dir_ / "bounded.isd").string(), bounded);
  auto run = [&](const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && env ISD_CXX='" + cxx.string() + "' ISD_CACHE_DIR='" +
                            empty.string() + "' '" ISD_BINARY "' " + args + " > out 2> err < /dev/null";
    const int rc = std::system(cmd.c_str());
    Result r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = isd::test::slurp(dir_ / "out");
    r.err = isd::test::slurp(dir_ / "err");
    return r;
  };
  const Result cov = run("rms one_mass.isd --method covariance --json");
  ASSERT_EQ(cov.status, 0) << cov.err;
  for (const std::string& args :
       {std::string("freq one_mass.isd --from 0.5 --to 20 --points 30 --psd --json"), std::string("modes one_mass.isd"),
        std::string("hinf one_mass.isd --json"), std::string("derive one_mass.isd --numeric --json"),
        std::string("optimize bounded.isd --objective 'rms(X)' --generations 2 --population 8 --refine --json")}) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(marker)) << "a linear answer ran the compiler";
  EXPECT_TRUE(!fs::exists(empty) || fs::is_empty(empty)) << "a linear answer wrote into the cache";
  EXPECT_EQ(cov.err.find("compiled"), std::string::npos) << cov.err;

  const Result sim = run("rms one_mass.isd --method simulation --duration 10");
  EXPECT_EQ(sim.status, 1) << sim.err;
  EXPECT_NE(sim.err.find(cxx.string()), std::string::npos) << sim.err;
  EXPECT_TRUE(fs::exists(marker));

  const Result eql = isd("rms one_mass.isd --method equivalent-linearization --json");  // compiled
  ASSERT_EQ(eql.status, 0) << eql.err;
  const json a = json::parse(cov.out)["rms"], b = json::parse(eql.out)["rms"];
  EXPECT_NEAR(a["X"].get<double>(), b["X"].get<double>(), 1e-9 * b["X"].get<double>());
  EXPECT_TRUE(a["ACC"].is_null() && b["ACC"].is_null()) << a << b;  // the damper passes the white road velocity
}

}  // namespace
