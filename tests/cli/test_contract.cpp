// The `isd` command line as users' scripts see it: exit statuses, stdout vs stderr, the JSON keys of
// the contract (docs/contract.md), error locations, no partial files, interruption.
#include <gtest/gtest.h>
#include <ginac/ginac.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

/// A scratch directory per test, removed afterwards; ISD_CACHE_DIR points into it.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("isd-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `isd ARGS` with the cache in the scratch directory.
  Result isd(const std::string& args, const std::string& env = "") const {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string cmd = "cd '" + dir_.string() + "' && env ISD_CACHE_DIR='" + (dir_ / "cache").string() + "' " +
                            env + " '" ISD_BINARY "' " + args + " > '" + out.string() + "' 2> '" + err.string() +
                            "' < /dev/null";
    const int rc = std::system(cmd.c_str());
    Result r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

json parse(const Result& r) {
  try {
    return json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "stdout is not JSON: " << e.what() << "\n" << r.out << "\nstderr: " << r.err;
    return json::object();
  }
}

TEST_F(Cli, HelpAndVersionGoToStdoutWithStatusZero) {
  const Result r = isd("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* sub : {"derive", "rms", "freq", "simulate", "optimize", "calibrate", "reproduce", "codegen"})
    EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
  EXPECT_EQ(isd("rms --help").status, 0);
  EXPECT_EQ(isd("--version").status, 0);
}

TEST_F(Cli, UnknownOptionOrSubcommandIsUsageError) {
  Result r = isd("rms passive --no-such-option");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("error"), std::string::npos);
  EXPECT_EQ(isd("frobnicate").status, 2);
  EXPECT_EQ(isd("rms no_such_network").status, 2);
}

TEST_F(Cli, DeriveSeriesJsonHasTheContractKeysAndTheSeriesAdmittance) {
  const Result r = isd("derive series_isd --port sprung unsprung --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  for (const char* key : {"states", "equations", "transfer_functions", "admittance"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["states"].size(), 5u);  // x, v of body and wheel; v of the massless inerter–damper node
  EXPECT_EQ(j["transfer_functions"].size(), 3u);
  // Y(s) = k1/s + b c s/(b s + c), evaluated at a random point from the printed expression.
  GiNaC::symtab table;
  GiNaC::symbol s("s"), k1("k1"), b("b"), c("c");
  table["s"] = s, table["k1"] = k1, table["b"] = b, table["c"] = c;
  GiNaC::parser reader(table);
  const GiNaC::ex y = reader(j["admittance"].get<std::string>());
  const GiNaC::exmap at{
      {s, GiNaC::numeric(3, 7) + GiNaC::I * GiNaC::numeric(11, 5)}, {k1, 17706}, {b, 298.64}, {c, 1297}};
  const GiNaC::ex expected = (k1 / s + b * c * s / (b * s + c)).subs(at).evalf();
  EXPECT_LT(GiNaC::abs((y.subs(at).evalf() - expected) / expected).evalf(), GiNaC::numeric(1e-12));
}

TEST_F(Cli, DeriveTextIsReadable) {
  const Result r = isd("derive parallel_isd");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("d/dt v_sprung"), std::string::npos);
  EXPECT_NE(r.out.find("BA(s)/Q(s)"), std::string::npos);
}

TEST_F(Cli, RmsCovarianceJson) {
  const Result r = isd("rms passive --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  EXPECT_EQ(j["method"], "covariance");
  for (const char* o : {"BA", "SWS", "DTL"}) EXPECT_GT(j["rms"][o].get<double>(), 0) << o;
}

TEST_F(Cli, RmsScalesWithTheRoadIntensity) {
  const json a = parse(isd("rms passive --json"));
  const json b = parse(isd("rms passive --json --intensity-scale 0.25"));
  const json c = parse(isd("rms passive --json --road D"));  // G0 ×4
  for (const char* o : {"BA", "SWS", "DTL"}) {
    EXPECT_NEAR(b["rms"][o].get<double>() / a["rms"][o].get<double>(), 0.5, 1e-9) << o;
    EXPECT_NEAR(c["rms"][o].get<double>() / a["rms"][o].get<double>(), 2.0, 1e-9) << o;
  }
}

TEST_F(Cli, RmsSimulationIsSeededAndHasConfidenceIntervals) {
  const std::string args = "rms parallel_isd --method simulation --duration 40 --seed 3 --json";
  const Result r1 = isd(args), r2 = isd(args),
               r3 = isd("rms parallel_isd --method simulation --duration 40 --seed 4 --json");
  ASSERT_EQ(r1.status, 0) << r1.err;
  EXPECT_EQ(r1.out, r2.out);
  EXPECT_NE(r1.out, r3.out);
  const json j = parse(r1);
  EXPECT_EQ(j["method"], "simulation");
  for (const char* o : {"BA", "SWS", "DTL"}) EXPECT_GT(j["ci95"][o].get<double>(), 0) << o;
}

TEST_F(Cli, FreqJsonHasOneMagnitudePerFrequency) {
  const Result r = isd("freq series_isd --from 0.5 --to 20 --points 60 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  ASSERT_EQ(j["frequency_hz"].size(), 60u);
  EXPECT_NEAR(j["frequency_hz"][0].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["frequency_hz"][59].get<double>(), 20, 1e-9);
  for (const char* o : {"BA", "SWS", "DTL"}) EXPECT_EQ(j["magnitude"][o].size(), 60u) << o;
  // Static limit: SWS per unit road displacement → 0, DTL → 0 at low frequency; BA peaks near 1 Hz.
  EXPECT_LT(j["magnitude"]["SWS"][0].get<double>(), 1.0);
}

TEST_F(Cli, SimulateWritesTheContractCsv) {
  const Result r = isd("simulate passive --duration 2 --csv out.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream f(dir_ / "out.csv");
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header, "t,q,BA,SWS,DTL");
  int rows = 0;
  for (std::string line; std::getline(f, line);) ++rows;
  EXPECT_GE(rows, 1999);
}

TEST_F(Cli, NetworkFileErrorHasFileLineColumnAndStatusTwo) {
  write("bad.isd", "network bad\nparam m = 1\nmass body n1 m\nspring s n1 ground k = m *\nroad road\n");
  const Result r = isd("derive bad.isd");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(r.err.rfind("bad.isd:4:", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(": error: "), std::string::npos) << r.err;
}

TEST_F(Cli, BadSetValuesAreRefusedAndOutOfBoundsOnlyWarns) {
  Result r = isd("rms passive --set nope=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nope"), std::string::npos);
  r = isd("rms passive --set k1=abc");
  EXPECT_EQ(r.status, 2);
  r = isd("rms passive --set m1=-1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unphysical"), std::string::npos) << r.err;
  r = isd("rms passive --set k1=40000 --json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos);
  EXPECT_NO_THROW(json::parse(r.out));
}

TEST_F(Cli, UnstableAndInadmissibleDesignsHaveNamedReasons) {
  Result r = isd("rms passive --set k1=0 --set c=0");  // no suspension at all: the body floats
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nstable"), std::string::npos) << r.err;
  r = isd("rms series_isd --set b=0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("singular"), std::string::npos) << r.err;
}

TEST_F(Cli, FailedRunLeavesNoPartialFile) {
  const Result r = isd("simulate series_isd --duration 1 --set b=0 --csv never.csv");
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(dir_ / "never.csv"));
}

TEST_F(Cli, OptimizeIsDeterministicForAnyThreadCount) {
  const std::string args = "optimize parallel_isd --algorithm paper-ga --variables k1,b,c --seed 5 --json";
  const Result a = isd(args + " --threads 1"), b = isd(args + " --threads 2");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  const json j = parse(a);
  for (const char* key : {"best", "J", "rms"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["best"].size(), 3u);
  EXPECT_TRUE(std::isfinite(j["J"].get<double>()));
}

TEST_F(Cli, Nsga2ReturnsAParetoFront) {
  const Result r =
      isd("optimize series_isd --algorithm nsga2 --variables k1,b,c --population 40 --generations 10 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  ASSERT_TRUE(j.contains("pareto"));
  ASSERT_GT(j["pareto"].size(), 1u);
  for (const auto& p : j["pareto"]) {
    EXPECT_EQ(p["params"].size(), 3u);
    EXPECT_EQ(p["rms"].size(), 3u);
  }
}

// Regression (#13 item 2): front members were printed with nothing saying whether they are
// admissible. Every member carries `feasible` (and `reason` when not), and the RMS of every
// feasible member is what a fresh `isd rms` of that design says.
TEST_F(Cli, Nsga2FeasibleMembersAgreeWithAFreshRms) {
  const Result r =
      isd("optimize parallel_isd --algorithm nsga2 --variables k1,b,c --population 24 --generations 6 "
          "--seed 4 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  ASSERT_TRUE(j.contains("pareto_dropped"));
  EXPECT_EQ(j["final_population"], 24);
  size_t checked = 0;
  for (const auto& p : j["pareto"]) {
    ASSERT_TRUE(p.contains("feasible"));
    if (!p["feasible"].get<bool>()) {
      EXPECT_FALSE(p.value("reason", std::string()).empty());
      continue;
    }
    EXPECT_FALSE(p.contains("reason"));
    std::string sets;
    for (const auto& [name, v] : p["params"].items()) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", v.get<double>());
      sets += " --set " + name + "=" + buf;
    }
    const Result f = isd("rms parallel_isd" + sets + " --json");
    ASSERT_EQ(f.status, 0) << f.err;
    const json fr = parse(f);
    for (const char* out : {"BA", "SWS", "DTL"})
      EXPECT_NEAR(p["rms"][out].get<double>(), fr["rms"][out].get<double>(), 1e-9 * fr["rms"][out].get<double>())
          << out << sets;
    ++checked;
  }
  EXPECT_GT(checked, 1u);
}

TEST_F(Cli, InterruptedOptimizationLeavesTheBestDesignSoFar) {
  const fs::path out = dir_ / "partial.json";
  const std::string cmd =
      "exec env ISD_CACHE_DIR='" + (dir_ / "cache").string() +
      "' '" ISD_BINARY
      "' optimize parallel_isd --algorithm paper-ga --variables k1,b,c --generations 200000 --output '" +
      out.string() + "' > /dev/null 2> '" + (dir_ / "err").string() + "'";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ASSERT_TRUE(fs::exists(out));
  const json j = json::parse(slurp(out));
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_EQ(j["best"].size(), 3u);
  EXPECT_NE(slurp(dir_ / "err").find("interrupted"), std::string::npos);
}

TEST_F(Cli, CalibratePaperReportsTheUnstatedQuantities) {
  const Result r = isd("calibrate paper --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  for (const char* key : {"passive_k1", "passive_c", "intensity_scale", "f0"})
    EXPECT_TRUE(j["estimates"].contains(key)) << key;
  EXPECT_EQ(j["residuals"].size(), 15u);
  EXPECT_LT(j["max_relative_residual"].get<double>(), 0.1);
}

TEST_F(Cli, UserNetworkIsCompiledOnceAndThenLoadedFromTheCache) {
  write("maxwell.isd",
        "network maxwell_car\n"
        "param m1 = 300\nparam m2 = 40\nparam k2 = 180000\nparam k1 = 20000 [1000, 40000]\n"
        "param c = 1500 [100, 4000]\nparam kd = 50000\n"
        "mass body sprung m1\nmass wheel unsprung m2\n"
        "spring main sprung unsprung k = k1\n"
        "spring mount sprung mid k = kd\ndamper damper mid unsprung c = c\n"
        "spring tyre unsprung road k = k2\nroad road\n"
        "output BA = acc(sprung)\noutput SWS = disp(sprung) - disp(unsprung)\noutput DTL = force(tyre)\n");
  // Simulation needs the compiled model (the covariance RMS would interpret the network).
  const Result first = isd("rms maxwell.isd --method simulation --duration 10 --json");
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_NE(first.err.find("compiled"), std::string::npos) << first.err;
  const Result second = isd("rms maxwell.isd --method simulation --duration 10 --json");
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_EQ(second.err.find("compiled"), std::string::npos) << second.err;
  EXPECT_EQ(first.out, second.out);
  // A missing compiler is a clear error, not a crash (fresh cache so it must compile).
  const Result none = isd("rms maxwell.isd --method simulation --duration 10",
                          "ISD_CXX=/nonexistent/c++ ISD_CACHE_DIR='" + (dir_ / "cache2").string() + "'");
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("/nonexistent/c++"), std::string::npos) << none.err;
  // The covariance RMS is interpreted: no compiler, the same numbers as the compiled model's.
  const Result linear =
      isd("rms maxwell.isd --json", "ISD_CXX=/nonexistent/c++ ISD_CACHE_DIR='" + (dir_ / "cache3").string() + "'");
  ASSERT_EQ(linear.status, 0) << linear.err;
  EXPECT_EQ(linear.err.find("compiled"), std::string::npos) << linear.err;
}

TEST_F(Cli, CodegenWritesHeaderAndSource) {
  const Result r = isd("codegen series_isd -o gen");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "gen" / "series_isd.h"));
  EXPECT_TRUE(fs::exists(dir_ / "gen" / "series_isd.cpp"));
}

TEST_F(Cli, SweepOfEpsReportsTheCubicShare) {
  const Result r = isd("sweep parallel_isd --param eps --from 0 --to 1 --points 3 --set k3=300 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  EXPECT_EQ(j["values"].size(), 3u);
  ASSERT_TRUE(j.contains("cubic_share"));
  EXPECT_EQ(j["cubic_share"][0].get<double>(), 0.0);
  // Gaussian deflection: RMS(eps k3 x³)/RMS(k1 x) = √15·eps·k3·σ²/k1, tiny for k3 ≤ 300 N/m³ at cm strokes.
  const double sigma = j["rms"]["SWS"][2].get<double>();
  EXPECT_NEAR(j["cubic_share"][2].get<double>(), std::sqrt(15.0) * 300 * sigma * sigma / 13005, 1e-9);
  EXPECT_LT(j["cubic_share"][2].get<double>(), 1e-3);
}

}  // namespace
