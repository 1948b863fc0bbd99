// `isd hinf` and hinf() in design problems (issue #31), end to end: the tuned mass damper of
// tests/networks/tmd_force.isd against the independent scan of tests/sim/tmd_reference.h, the
// refusals (several inputs and none named, an undamped absorber), a one-road car against `isd
// freq`'s sampled peaks, and `isd optimize` reaching the exact minimax absorber.
#include "run_isd.h"

#include "../sim/tmd_reference.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kTmd = std::string(ISD_TEST_NETWORKS_DIR) + "/tmd_force.isd";

class HinfCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cache_ = fs::temp_directory_path() / ("isd-hinf-cli-cache-" + std::to_string(::getpid()));
    fs::create_directories(cache_);
  }
  static void TearDownTestSuite() { fs::remove_all(cache_); }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("isd-hinf-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  isd::test::CliResult isd(const std::string& args) { return isd::test::run_isd(dir_, cache_, args); }

  static fs::path cache_;
  fs::path dir_;
};
fs::path HinfCli::cache_;

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST_F(HinfCli, JsonKeysAndValuesAgainstTheScan) {
  const auto r = isd("hinf " + kTmd + " --from load --set f=0.9 --set z=0.05 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["from"], "load");
  EXPECT_EQ(j["linearised"], false);
  isd::test::Tmd t;
  t.f = 0.9, t.z = 0.05;
  const std::pair<const char*, isd::test::TmdOutput> outs[] = {{"X1", isd::test::TmdOutput::X1},
                                                               {"REL", isd::test::TmdOutput::REL}};
  for (const auto& [name, o] : outs) {
    double w = 0;
    const double ref = isd::test::tmd_scan_norm(t, o, &w);
    EXPECT_LT(rel(j["hinf"][name].get<double>(), ref), 1e-9) << name;
    EXPECT_LT(rel(j["frequency_hz"][name].get<double>(), w / (2 * M_PI)), 1e-5) << name;
  }
  EXPECT_GE(j["eigen_solves"].get<int>(), 2);  // at least one a norm
}

TEST_F(HinfCli, TextIsCsvAndRefusalsAreNamed) {
  const auto text = isd("hinf " + kTmd + " --from load");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_EQ(text.out.rfind("output,hinf,frequency_hz\nX1,", 0), 0u) << text.out;
  const auto none = isd("hinf " + kTmd);
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("--from"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("load"), std::string::npos) << none.err;
  const auto bad = isd("hinf " + kTmd + " --from nothing");
  EXPECT_EQ(bad.status, 2);
  const auto undamped = isd("hinf " + kTmd + " --from load --set z=0 --json");
  EXPECT_EQ(undamped.status, 2);
  EXPECT_NE(undamped.err.find("unstable"), std::string::npos) << undamped.err;
  EXPECT_TRUE(undamped.out.empty());
}

TEST_F(HinfCli, OneRoadCarBoundsTheSampledPeaksOfFreq) {
  const auto h = isd("hinf passive --json");
  ASSERT_EQ(h.status, 0) << h.err;
  const json jh = json::parse(h.out);
  EXPECT_EQ(jh["from"], "road");
  const auto f = isd("freq passive --from 0.05 --to 50 --points 20000 --json");
  ASSERT_EQ(f.status, 0) << f.err;
  const json jf = json::parse(f.out);
  for (const auto& [name, mags] : jf["magnitude"].items()) {
    double top = 0;
    for (const auto& v : mags) top = std::max(top, v.get<double>());
    const double norm = jh["hinf"][name].get<double>();
    EXPECT_GE(norm, top * (1 - 1e-12)) << name;  // a norm is above every sample
    EXPECT_LT(norm, top * (1 + 1e-4)) << name;   // and the dense samples come close to it
  }
}

// The GA and the refinement come near the exact minimax absorber, not to 1e-4 yet: the refinement
// (one residual, Levenberg–Marquardt) stalls at the kink where the two peaks are equal (docs/hinf.md).
TEST_F(HinfCli, OptimizeComesNearTheExactMinimaxAbsorber) {
  double norm = 0;
  const auto [f, z] = isd::test::tmd_minimax(0.05, &norm);
  const auto r = isd("optimize " + kTmd +
                     " --algorithm paper-ga --objective \"hinf(X1, load)\" --variables f,z --refine --seed 1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["best"]["f"].get<double>(), f, 1e-3) << r.out;
  EXPECT_NEAR(j["best"]["z"].get<double>(), z, 5e-3) << r.out;
  const double J = j["J"].get<double>();
  EXPECT_GE(J, norm * (1 - 1e-9));  // nothing beats the exact minimax
  EXPECT_LT(rel(J, norm), 1e-3);
}

TEST_F(HinfCli, HinfConstraintMixesWithRms) {
  // Minimise the stroke's RMS under the force while the primary's peak stays below 8.
  const auto r = isd("optimize " + kTmd +
                     " --algorithm paper-ga --objective \"rms(REL)\" --constraint \"hinf(X1, load) <= 8\" "
                     "--variables f,z --seed 1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j["feasible"].get<bool>()) << r.out;
  const double v = j["constraints"][0]["value"].get<double>();
  EXPECT_LE(v, 8.0);
  isd::test::Tmd t;
  t.f = j["best"]["f"].get<double>(), t.z = j["best"]["z"].get<double>();
  EXPECT_LT(rel(v, isd::test::tmd_scan_norm(t, isd::test::TmdOutput::X1)), 1e-9);
}

}  // namespace
