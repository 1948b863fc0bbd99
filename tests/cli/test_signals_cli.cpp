// `isd` with signal inputs (issue #30, docs/inputs.md): the shipped examples of examples/inputs —
// null + `refused` for a random walk, `--input` driving a shipped car over a bump (replacing its
// road), simulate's peak/vdv/mean_square and CSV columns, optimize on a force-only network, and bad
// inputs refused with FILE:LINE:COL and exit status 2.
#include "cli_fixture.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = isd::test::CliResult;

const std::string kExamples = std::string(ISD_SOURCE_DIR) + "/examples/inputs/";

class SignalsCli : public isd::test::CliScratchSharedCache<SignalsCli> {
 protected:
  SignalsCli() : CliScratchSharedCache("signals-cli") {}
  static json parse(const Result& r) { return isd::test::json_of(r); }
};

TEST_F(SignalsCli, RandomWalkIsNullWithAReason) {
  const Result r = isd("rms '" + kExamples + "tmd_base_acceleration.isd' --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  EXPECT_TRUE(j["rms"]["disp_floor"].is_null());
  EXPECT_NE(j["refused"]["disp_floor"].get<std::string>().find("random walk"), std::string::npos);
  EXPECT_GT(j["rms"]["drift"].get<double>(), 0);
  // The simulation refuses it by the same test.
  const Result s = isd("rms '" + kExamples + "tmd_base_acceleration.isd' --method simulation --duration 20 --json");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_TRUE(parse(s)["rms"]["disp_floor"].is_null());
}

TEST_F(SignalsCli, ShippedCarOverABumpFromTheCommandLine) {
  const Result r = isd(
      "simulate passive --duration 2 --input 'bump road disp bump height = 0.05 duration = 0.1 at = 0.2' --csv out.csv "
      "--json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  for (const char* key : {"peak", "vdv", "mean_square"}) EXPECT_GT(j[key]["BA"].get<double>(), 0) << key;
  std::ifstream csv(dir_ / "out.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header, "t,bump,BA,SWS,DTL");
  EXPECT_EQ(first.substr(0, 4), "0,0,");  // at rest before the bump: no road noise (it was replaced)
  // Nothing before the bump: the body is at rest until t = 0.2 s.
  const Result early =
      isd("simulate passive --duration 0.19 --input 'bump road disp bump height = 0.05 duration = 0.1 "
          "at = 0.2' --json");
  ASSERT_EQ(early.status, 0) << early.err;
  EXPECT_EQ(parse(early)["peak"]["BA"].get<double>(), 0.0);
}

TEST_F(SignalsCli, OptimizeATunedMassDamperUnderWhiteForce) {
  const Result r = isd("optimize '" + kExamples +
                       "tmd_white_force.isd' --algorithm paper-ga --objective 'rms(disp_floor)' --generations 15 "
                       "--population 20 --seed 3 --refine --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  const double mu = 0.05, f_ref = std::sqrt(1 + mu / 2) / (1 + mu);
  EXPECT_NEAR(j["best"]["f"].get<double>(), f_ref, 2e-3) << r.out;
}

// rms(OUT, IN) of a network with several signal inputs names the random signal IN and takes its
// share of the variance: the base acceleration's share is the RMS of the network driven by it alone.
TEST_F(SignalsCli, RmsOfOneSignalInputIsItsShare) {
  const std::string net = "'" + kExamples + "tmd_base_acceleration.isd' --input 'wind x force white intensity = 1e4'";
  const Result r = isd("optimize " + net +
                       " --objective 'rms(drift, quake)' --constraint 'rms(drift, wind) <= 1e9' --variables f,zeta"
                       " --generations 2 --population 6 --no-refine --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = parse(r);
  const double quake = j["J"].get<double>();
  const double wind = j["constraints"][0]["value"].get<double>();
  const double total = j["rms"]["drift"].get<double>();
  EXPECT_NEAR(quake * quake + wind * wind, total * total, 1e-9 * total * total);  // independent shares
  const auto exact = [](double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
  };
  const json alone =
      parse(isd("rms '" + kExamples + "tmd_base_acceleration.isd' --set f=" + exact(j["best"]["f"].get<double>()) +
                " --set zeta=" + exact(j["best"]["zeta"].get<double>()) + " --json"));
  EXPECT_NEAR(alone["rms"]["drift"].get<double>(), quake, 1e-10 * quake);
  // A name that is not one of the signals is refused with the ones there are.
  const Result bad = isd("optimize " + net + " --objective 'rms(drift, quak)' --json");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("did you mean 'quake'"), std::string::npos) << bad.err;
}

TEST_F(SignalsCli, BadInputsExitTwoWithTheirPlace) {
  const Result kind = isd("rms passive --input 'q road acc whte intensity = 1'");
  EXPECT_EQ(kind.status, 2);
  EXPECT_NE(kind.err.find("--input:1:12: error: unknown input kind 'whte'"), std::string::npos) << kind.err;
  EXPECT_NE(kind.err.find("did you mean 'white'?"), std::string::npos) << kind.err;
  const Result mass = isd("rms passive --input 'q sprung disp step amplitude = 1'");
  EXPECT_EQ(mass.status, 2);
  EXPECT_NE(mass.err.find("carries mass"), std::string::npos) << mass.err;
  const Result table = isd("simulate '" + kExamples + "car_profile.isd' --duration 10 --json");
  EXPECT_EQ(table.status, 2);
  EXPECT_NE(table.err.find("longer than the table"), std::string::npos) << table.err;
  // A subcommand that does not take signal inputs says so rather than ignoring them.
  const Result hinf = isd("hinf '" + kExamples + "tmd_white_force.isd'");
  EXPECT_EQ(hinf.status, 2);
}

}  // namespace
