// `isd` under the white-velocity road of the H2 literature (--f0 0, --kappa; docs/road.md): accepted,
// --kappa equal to the --f0 0 road of the same κ, its conflicts refused, an absolute displacement
// refused by name with nothing printed, `isd freq` unchanged, the shipped literature quarter car.
#include "run_isd.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = isd::test::CliResult;
using isd::test::slurp;

/// A scratch directory per test; the compiled-model cache is shared by the whole program.
class H2Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cache_ = fs::temp_directory_path() / ("isd-h2-cli-cache-" + std::to_string(::getpid()));
    fs::create_directories(cache_);
  }
  static void TearDownTestSuite() { fs::remove_all(cache_); }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("isd-h2-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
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
  static inline fs::path cache_;
  fs::path dir_;
};

TEST_F(H2Cli, F0ZeroIsAcceptedAndReportsKappa) {
  const Result r = isd("rms series_isd --f0 0 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  EXPECT_EQ(j["road"]["f0_hz"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["road"]["kappa_m3_per_cycle"].get<double>(), 256e-6 * 0.01);  // class C, s = 1
  for (const char* o : {"BA", "SWS", "DTL"}) {
    EXPECT_TRUE(j["rms"][o].is_number()) << o;
    EXPECT_GT(j["rms"][o].get<double>(), 0) << o;
  }
  // A negative cut-off stays bad usage.
  EXPECT_EQ(isd("rms series_isd --f0 -1").status, 2);
}

TEST_F(H2Cli, KappaIsTheF0ZeroRoadOfThatIntensity) {
  for (const char* method : {"covariance", "equivalent-linearization"}) {
    const Result a = isd(std::string("rms series_isd --json --kappa 1e-6 --method ") + method);
    const Result b =
        isd(std::string("rms series_isd --json --f0 0 --g0 4e-4 --intensity-scale 0.25 --method ") + method);
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    const json ja = parse(a), jb = parse(b);
    EXPECT_DOUBLE_EQ(ja["road"]["kappa_m3_per_cycle"].get<double>(), 1e-6);
    for (const char* o : {"BA", "SWS", "DTL"}) {
      const double x = ja["rms"][o].get<double>(), y = jb["rms"][o].get<double>();
      EXPECT_NEAR(x, y, 1e-12 * y) << method << " " << o;
    }
  }
  // ... and the same for the simulation, sample for sample (the same seed, the same held noise).
  const Result a = isd("rms series_isd --json --kappa 1e-6 --method simulation --duration 20 --seed 5");
  const Result b =
      isd("rms series_isd --json --f0 0 --g0 4e-4 --intensity-scale 0.25 --method simulation --duration 20 --seed 5");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NEAR(parse(a)["rms"]["BA"].get<double>(), parse(b)["rms"]["BA"].get<double>(),
              1e-12 * parse(b)["rms"]["BA"].get<double>());
}

TEST_F(H2Cli, KappaRefusesTheOptionsItReplaces) {
  for (const char* extra : {"--g0 1e-4", "--intensity-scale 0.5", "--road D", "--f0 0.01"}) {
    const Result r = isd(std::string("rms series_isd --kappa 1e-6 ") + extra);
    EXPECT_EQ(r.status, 2) << extra;
    EXPECT_NE(r.err.find("--kappa"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(isd("rms series_isd --kappa 1e-6 --f0 0").status, 0);  // redundant, not conflicting
  EXPECT_EQ(isd("rms series_isd --kappa 0").status, 2);
  EXPECT_EQ(isd("rms series_isd --kappa -1e-6").status, 2);
}

TEST_F(H2Cli, AbsoluteDisplacementIsRefusedByNameAndNotPrinted) {
  {
    std::ofstream(dir_ / "abs.isd") << "network abs_car\nparam c = 2000\nmass body sprung 250\nmass wheel unsprung 35\n"
                                       "spring spring sprung unsprung k = 30000\ndamper damper sprung unsprung c = c\n"
                                       "spring tyre unsprung road k = 150000\nroad road\n"
                                       "output BA = acc(sprung)\noutput XB = disp(sprung)\n";
  }
  for (const char* method : {"covariance", "simulation --duration 5", "equivalent-linearization"}) {
    const Result r = isd(std::string("rms abs.isd --f0 0 --json --method ") + method);
    EXPECT_EQ(r.status, 2) << method;
    EXPECT_NE(
        r.err.find("XB is not stationary under a white road velocity (f0 = 0): it follows the road's random walk"),
        std::string::npos)
        << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(isd("rms abs.isd --json").status, 0);  // under the filtered road it has an RMS
}

TEST_F(H2Cli, FreqIsUnchangedByF0Zero) {
  const Result a = isd("freq series_isd --from 0.5 --to 20 --points 7 --json");
  const Result b = isd("freq series_isd --from 0.5 --to 20 --points 7 --json --f0 0");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(parse(a)["magnitude"], parse(b)["magnitude"]);
}

TEST_F(H2Cli, ShippedLiteratureQuarterCarReproducesTheClosedForms) {
  // spring ∥ damper: RMS = 2π √(κ v) ‖G‖₂, ‖G_SWS‖₂² = M/(2c), ‖G_BA‖₂² = (c² kt + k² M)/(2 c ms²).
  const double ms = 250, M = 285, kt = 150000, k = 45000, c = 1800, kappa = 2e-6, v = 25;
  const Result r = isd("rms lit_qc_sd --json --kappa 2e-6 --speed 25 --set k=45000 --set c=1800");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  const double g = 2 * 3.14159265358979323846 * std::sqrt(kappa * v);
  const double sws = g * std::sqrt(M / (2 * c)), ba = g * std::sqrt((c * c * kt + k * k * M) / (2 * c * ms * ms));
  EXPECT_NEAR(j["rms"]["SWS"].get<double>(), sws, 1e-9 * sws);
  EXPECT_NEAR(j["rms"]["BA"].get<double>(), ba, 1e-9 * ba);
  // The simulation integrates the white velocity and agrees within its interval (two half-widths).
  const Result s =
      isd("rms lit_qc_sd --json --kappa 2e-6 --speed 25 --set k=45000 --set c=1800 --method simulation "
          "--duration 300 --seed 3");
  ASSERT_EQ(s.status, 0) << s.err;
  const json js = parse(s);
  EXPECT_NEAR(js["rms"]["SWS"].get<double>(), sws, 2 * js["ci95"]["SWS"].get<double>());
  EXPECT_NEAR(js["rms"]["BA"].get<double>(), ba, 2 * js["ci95"]["BA"].get<double>());
}

TEST_F(H2Cli, SimulateStartsTheRandomWalkAtZero) {
  const Result r = isd("simulate series_isd --f0 0 --duration 1 --transient 0 --csv -");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(r.out);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header.rfind("t,q,", 0), 0u) << header;
  EXPECT_EQ(first.substr(0, first.find(',', first.find(',') + 1)), "0,0") << first;
}

}  // namespace
