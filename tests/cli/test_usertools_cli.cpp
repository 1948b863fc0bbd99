// Issue #20's user tools through the command line: `freq --psd` (its integral against the covariance
// RMS, one road, delayed roads and a force input), the `units` map, `isd report` (the page, its
// sections and numbers, the --out rule), `isd bench` (timings, a hand-written reference that agrees
// and one that does not) and the examples in every subcommand's --help.
#include "run_isd.h"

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

using Result = isd::test::CliResult;

const std::string kNets = ISD_TEST_NETWORKS_DIR;

class UserTools : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cache_ = fs::temp_directory_path() / ("isd-usertools-cache-" + std::to_string(::getpid()));
    fs::create_directories(cache_);
  }
  static void TearDownTestSuite() { fs::remove_all(cache_); }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("isd-usertools-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Result isd(const std::string& args) const { return isd::test::run_isd(dir_, cache_ / "c", args); }
  static json parse(const Result& r) {
    try {
      return json::parse(r.out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "stdout is not JSON: " << e.what() << "\n" << r.out << "\nstderr: " << r.err;
      return json::object();
    }
  }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }

  /// ∫ PSD df over the log grid of `isd freq --psd` (trapezoids in ln f) against `isd rms`² per output.
  void expect_psd_integrates_to_rms(const std::string& net, double rel_tol) const {
    const Result f = isd(net + " --from 1e-4 --to 1e4 --points 6000 --psd --json");
    const Result r = isd("rms " + net.substr(net.find(' ') + 1) + " --json");
    ASSERT_EQ(f.status, 0) << f.err;
    ASSERT_EQ(r.status, 0) << r.err;
    const json jf = parse(f), jr = parse(r);
    const auto fr = jf["frequency_hz"].get<std::vector<double>>();
    ASSERT_TRUE(jf.contains("psd_units"));
    for (const auto& [name, rms] : jr["rms"].items()) {
      const auto psd = jf["psd"][name].get<std::vector<double>>();
      ASSERT_EQ(psd.size(), fr.size());
      double integral = 0;
      for (size_t i = 1; i < fr.size(); ++i) {
        ASSERT_GE(psd[i], 0.0);
        integral += 0.5 * (psd[i] * fr[i] + psd[i - 1] * fr[i - 1]) * std::log(fr[i] / fr[i - 1]);
      }
      const double v = rms.get<double>();
      EXPECT_NEAR(integral, v * v, rel_tol * v * v) << net << " output " << name;
    }
  }

  static inline fs::path cache_;
  fs::path dir_;
};

TEST_F(UserTools, PsdIntegratesToTheCovarianceRmsOneRoad) {
  expect_psd_integrates_to_rms("freq series_isd", 2e-3);
  expect_psd_integrates_to_rms("freq passive --f0 0", 2e-3);  // the white-velocity road: G_q ∝ 1/f²
}

TEST_F(UserTools, PsdIntegratesToTheCovarianceRmsDelayedRoadsAndForces) {
  expect_psd_integrates_to_rms("freq " + kNets + "/two_wheel.isd", 2e-3);
  expect_psd_integrates_to_rms("freq " + kNets + "/msd_force.isd", 2e-3);
}

TEST_F(UserTools, PsdTextColumnsAndRefusals) {
  const Result t = isd("freq passive --from 1 --to 10 --points 3 --psd");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_EQ(t.out.substr(0, t.out.find('\n')), "f_hz,BA,SWS,DTL,psd_BA,psd_SWS,psd_DTL");
  const Result plain = isd("freq passive --from 1 --to 10 --points 3");
  EXPECT_EQ(plain.out.substr(0, plain.out.find('\n')), "f_hz,BA,SWS,DTL");  // unchanged without --psd
  const Result nl = isd("freq passive --from 1 --to 10 --points 3 --psd --method harmonic-balance");
  EXPECT_EQ(nl.status, 2);
  EXPECT_NE(nl.err.find("--psd"), std::string::npos) << nl.err;
}

TEST_F(UserTools, UnitsFromWhatEachOutputMeasures) {
  const json r = parse(isd("rms series_isd --json"));
  EXPECT_EQ(r["units"], json::parse(R"({"BA": "m/s²", "SWS": "m", "DTL": "N"})"));
  const json f = parse(isd("freq series_isd --from 1 --to 2 --points 2 --psd --json"));
  EXPECT_EQ(f["units"], r["units"]);
  EXPECT_EQ(f["psd_units"], json::parse(R"({"BA": "(m/s²)²/Hz", "SWS": "m²/Hz", "DTL": "N²/Hz"})"));
  const json s = parse(isd("simulate passive --duration 1 --json"));
  EXPECT_EQ(s["units"], r["units"]);
  const Result text = isd("rms passive");
  EXPECT_NE(text.out.find(" m/s²"), std::string::npos) << text.out;
  // A body's pitch is an angle; a parameter times a displacement has no unit isd can tell.
  write("pitch.isd",
        "network pitchy\nparam k = 20000\nbody car m = 500 Iy = 800\npoint f car x = 1\npoint r car x = -1.2\n"
        "spring sf f ground k = k\nspring sr r ground k = k\ndamper df f ground c = 900\ndamper dr r ground c = 900\n"
        "spring tyre f road k = 1e5\nroad road\n"
        "output P = pitch(car)\noutput PV = pitch_vel(car)\noutput PA = pitch_acc(car)\noutput H = heave_acc(car)\n"
        "output KF = k*disp(f)\noutput MIX = disp(f) + vel(f)\noutput F2 = 2*force(sf) - force(sr)\n");
  const Result p = isd("rms pitch.isd --json");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(parse(p)["units"], json::parse(R"({"P": "rad", "PV": "rad/s", "PA": "rad/s²", "H": "m/s²",
                                               "KF": null, "MIX": null, "F2": "N"})"));
}

TEST_F(UserTools, ReportHasEverySectionAndTheRmsOfIsdRms) {
  const Result r = isd("report passive --quick --out rep");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir_ / "rep" / "report.html"));
  ASSERT_TRUE(fs::exists(dir_ / "rep" / "summary.json"));
  const std::string html = isd::test::slurp(dir_ / "rep" / "report.html");
  for (const char* id : {"drawing", "model", "modes", "rms", "frequency", "hinf", "psd", "time", "optimum"})
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  EXPECT_NE(html.find("<svg"), std::string::npos);  // the drawing, inline
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // self-contained
  // The page's numbers are those of `isd rms` (the same road, the same parameters).
  const json summary = json::parse(isd::test::slurp(dir_ / "rep" / "summary.json"));
  const json rms = parse(isd("rms passive --json"));
  for (const auto& [name, v] : rms["rms"].items()) {
    EXPECT_EQ(summary["rms"]["covariance"][name].get<double>(), v.get<double>()) << name;
    EXPECT_TRUE(summary["ci95"].contains(name));
    EXPECT_TRUE(summary["rms"]["simulation"].contains(name));
  }
  const json modes = parse(isd("modes passive --json"));
  ASSERT_EQ(summary["modes"].size(), modes["modes"].size() + modes.value("real_modes", json::array()).size());
  EXPECT_DOUBLE_EQ(summary["modes"][0]["frequency_hz"].get<double>(), modes["modes"][0]["frequency_hz"].get<double>());
  // The exact H∞ norms are those of `isd hinf`, value and frequency.
  const json hinf = parse(isd("hinf passive --json"));
  for (const auto& [name, v] : hinf["hinf"].items()) {
    EXPECT_EQ(summary["hinf"]["road"][name]["hinf"].get<double>(), v.get<double>()) << name;
    EXPECT_EQ(summary["hinf"]["road"][name]["frequency_hz"].get<double>(), hinf["frequency_hz"][name].get<double>())
        << name;
  }
  EXPECT_TRUE(summary["optimum"].contains("best"));  // passive.isd states the paper's objective
  // A second run replaces the directory isd made.
  EXPECT_EQ(isd("report passive --quick --out rep").status, 0);
}

TEST_F(UserTools, ReportNeverReplacesAFolderIsdDidNotMake) {
  fs::create_directories(dir_ / "mine");
  write("mine/notes.txt", "keep me");
  const Result r = isd("report passive --quick --out mine");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(isd::test::slurp(dir_ / "mine" / "notes.txt"), "keep me");
  EXPECT_FALSE(fs::exists(dir_ / "mine" / "report.html"));
}

TEST_F(UserTools, ReportParetoFrontHoldsFeasibleMembersOnly) {
  write("two_obj.isd",
        "network two_obj\nparam m1 = 320\nparam m2 = 45\nparam k2 = 190000\nparam k1 = 21770 [5000, 40000]\n"
        "param c = 1023 [300, 4000]\nmass body sprung m1\nmass wheel unsprung m2\n"
        "spring suspension sprung unsprung k = k1\ndamper damper sprung unsprung c = c\n"
        "spring tyre unsprung road k = k2\nroad road\noutput BA = acc(sprung)\n"
        "output SWS = disp(sprung) - disp(unsprung)\noutput DTL = force(tyre)\n"
        "objective comfort = rms(BA)\nobjective holding = rms(DTL)\nconstraint rms(SWS) <= 0.012\n");
  const Result r = isd("report two_obj.isd --quick --out rep");
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(isd::test::slurp(dir_ / "rep" / "summary.json"));
  ASSERT_TRUE(s["optimum"].contains("pareto"));
  ASSERT_FALSE(s["optimum"]["pareto"].empty());
  // Every member shown satisfies the constraint: check it with isd rms at the member's values.
  const json m = s["optimum"]["pareto"][0];
  const json rm = parse(isd("rms two_obj.isd --set k1=" + std::to_string(m["params"]["k1"].get<double>()) +
                            " --set c=" + std::to_string(m["params"]["c"].get<double>()) + " --json"));
  EXPECT_LE(rm["rms"]["SWS"].get<double>(), 0.012 * (1 + 1e-6));
  EXPECT_NE(isd::test::slurp(dir_ / "rep" / "report.html").find("id=\"pareto\""), std::string::npos);
}

// The passive quarter car's rhs by hand, in the documented signature: states x_sprung, v_sprung,
// x_unsprung, v_unsprung (isd derive passive), parameters m1 m2 k2 k1 c eps k3, u = (q, q̇, q̈).
std::string passive_reference(double sign) {
  return "extern \"C\" int isd_reference_n_states() { return 4; }\n"
         "extern \"C\" void isd_reference_rhs(const double* p, const double* x, const double* u, double* d) {\n"
         "  const double m1 = p[0], m2 = p[1], k2 = p[2], k1 = p[3], c = p[4], eps = p[5], k3 = p[6];\n"
         "  const double xs = x[0] - x[2], vs = x[1] - x[3];\n"
         "  const double fs = k1 * xs + eps * k3 * xs * xs * xs + c * vs;\n"
         "  d[0] = x[1];\n  d[1] = -fs / m1;\n  d[2] = x[3];\n"
         "  d[3] = (fs - " +
         std::to_string(sign) + " * k2 * (x[2] - u[0])) / m2;\n}\n";
}

TEST_F(UserTools, BenchTimesTheCompiledModelAndChecksAReference) {
  const json d = parse(isd("derive passive --json"));
  ASSERT_EQ(d["states"], json::parse(R"(["x_sprung", "v_sprung", "x_unsprung", "v_unsprung"])")) << d["states"];
  write("ref.cpp", passive_reference(1.0));
  const Result r = isd("bench passive --reference ref.cpp --min-time 0.01 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  for (const char* k : {"rhs_ns", "rk4_step_ns", "batch64_member_steps_per_s", "covariance_us"})
    EXPECT_GT(j[k].get<double>(), 0.0) << k;
  EXPECT_FALSE(j["isa"].get<std::string>().empty());
  // The compiled table names its target, the run-time compiler's ISA, and its block width.
  EXPECT_EQ(j["target"], j["isa"]);
  const int lanes = j["batch_lanes"].get<int>();
  EXPECT_EQ(lanes, j["isa"] == "avx512" ? 8 : 4) << j["isa"];
  EXPECT_TRUE(j["reference"]["agrees"].get<bool>());
  EXPECT_EQ(j["reference"]["states_checked"], 100);
  EXPECT_LE(j["reference"]["max_relative_difference"].get<double>(), 1e-12);
  EXPECT_TRUE(fs::exists(j["reference"]["object"].get<std::string>()));  // in the model cache
  // A wrong tyre force: the check notices, exit 1.
  write("bad.cpp", passive_reference(-1.0));
  const Result bad = isd("bench passive --reference bad.cpp --min-time 0.01 --json");
  EXPECT_EQ(bad.status, 1) << bad.err;
  EXPECT_FALSE(parse(bad)["reference"]["agrees"].get<bool>());
  // No isd_reference_rhs, or code that does not compile: bad input.
  write("none.cpp", "extern \"C\" int something() { return 1; }\n");
  EXPECT_EQ(isd("bench passive --reference none.cpp --min-time 0.01").status, 2);
  write("broken.cpp", "this is not C++\n");
  const Result br = isd("bench passive --reference broken.cpp --min-time 0.01");
  EXPECT_EQ(br.status, 2);
  EXPECT_NE(br.err.find("compiler"), std::string::npos) << br.err;
}

TEST_F(UserTools, EverySubcommandsHelpHasExamples) {
  for (const char* sub : {"derive", "rms", "freq", "simulate", "sweep", "optimize", "calibrate", "reproduce", "codegen",
                          "draw", "pr-check", "synthesize", "enumerate", "modes", "cache", "report", "bench"}) {
    const Result r = isd(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.out.find("Examples:\n  isd "), std::string::npos) << sub << ":\n" << r.out;
  }
}

}  // namespace
