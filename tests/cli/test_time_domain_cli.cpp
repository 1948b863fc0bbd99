// peak(), vdv() and mean_square() in `isd optimize` (issue #31, docs/optimization.md), end to end:
// rms() and a peak() constraint mixed in one problem, the measures at the optimum against `isd
// simulate` of the deterministic input alone (the same simulation, so to rounding), NSGA-II on two
// time-domain objectives, and the refusals with their messages.
#include "cli_fixture.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

using nlohmann::json;

namespace {

const std::string kDesign = std::string(ISD_SOURCE_DIR) + "/examples/inputs/car_bump_design.isd";
// The car of car_bump_design.isd over its bump alone, with no problem stated.
const char* kBumpOnly = R"(network bump_only
param ms = 320
param mu = 45
param kt = 190000
param ks = 21770  [5000, 30000]
param cs = 1023   [200, 3000]
mass body zs ms
mass wheel zu mu
spring suspension zs zu k = ks
damper shock zs zu c = cs
spring tyre zu road k = kt
input bump road disp bump height = 0.1 duration = 0.2 at = 0.1
output BA = acc(zs)
output SWS = disp(zs) - disp(zu)
output DTL = force(tyre)
)";

class TimeDomainCli : public isd::test::CliScratchSharedCache<TimeDomainCli> {
 protected:
  TimeDomainCli() : CliScratchSharedCache("time-domain-cli") {}
  void SetUp() override {
    CliScratchSharedCache::SetUp();
    std::ofstream(dir_ / "bump_only.isd") << kBumpOnly;
  }
};

TEST_F(TimeDomainCli, RmsWithAPeakConstraintAgainstSimulate) {
  const auto r = isd("optimize '" + kDesign + "' --population 12 --generations 4 --seed 2 --no-refine --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = isd::test::json_of(r);
  EXPECT_EQ(j["gradient"], "none");
  ASSERT_TRUE(j.contains("time_domain"));
  EXPECT_EQ(j["time_domain"]["inputs"], "deterministic");
  const double T = j["time_domain"]["duration_s"].get<double>(), dt = j["time_domain"]["dt_s"].get<double>();
  EXPECT_GT(T, 0.3);
  EXPECT_GT(j["rms"]["BA"].get<double>(), 0);  // rms() saw the road
  const double peak = j["constraints"][0]["value"].get<double>();
  EXPECT_EQ(j["constraints"][0]["expr"], "peak(SWS) <= 0.08");
  // The same design simulated by `isd simulate` with the road removed: the bump alone.
  std::ostringstream args;
  args.precision(17);
  args << "simulate bump_only.isd --duration " << T << " --dt " << dt << " --set ks=" << j["best"]["ks"].get<double>()
       << " --set cs=" << j["best"]["cs"].get<double>() << " --json";
  const auto sim = isd(args.str());
  ASSERT_EQ(sim.status, 0) << sim.err;
  const json js = isd::test::json_of(sim);
  EXPECT_NEAR(js["peak"]["SWS"].get<double>(), peak, 1e-12 * peak);
}

TEST_F(TimeDomainCli, RefinementIsNumeric) {
  const auto r =
      isd("optimize bump_only.isd --objective 'vdv(BA)' --constraint 'peak(SWS) <= 0.09' --variables cs "
          "--population 8 --generations 2 --refine-starts 1 --duration 1.5 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = isd::test::json_of(r);
  EXPECT_EQ(j["gradient"], "numeric");
  EXPECT_NE(j["refine"]["derivatives"].get<std::string>().find("central differences"), std::string::npos);
  EXPECT_TRUE(j["rms"].empty());  // no rms() and no stochastic input: no RMS analysis
}

TEST_F(TimeDomainCli, TextSaysWhatRan) {
  const auto r =
      isd("optimize bump_only.isd --objective 'peak(BA)' --population 8 --generations 1 --duration 1 --no-refine");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("objective peak(BA) = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time domain: deterministic inputs alone, T = 1 s (--duration), dt = "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("\nBA       -\n"), std::string::npos) << r.out;  // no RMS was taken
}

TEST_F(TimeDomainCli, Nsga2OnTwoTimeDomainObjectives) {
  const auto r =
      isd("optimize bump_only.isd"
          " --objective 'peak(BA)' --objective 'vdv(BA)' --constraint 'mean_square(SWS) <= 1' "
          "--algorithm nsga2 --population 8 --generations 2 --duration 1.5 --no-refine --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = isd::test::json_of(r);
  EXPECT_GT(j["objectives"]["peak(BA)"].get<double>(), 0);
  EXPECT_GT(j["objectives"]["vdv(BA)"].get<double>(), 0);
  EXPECT_GE(j["pareto"].size(), 1u);
  EXPECT_EQ(j["time_domain"]["duration_s"].get<double>(), 1.5);
  EXPECT_EQ(j["gradient"], "none");
}

TEST_F(TimeDomainCli, ErrorsAreNamedWithTheirPlace) {
  const auto none = isd("optimize passive --objective 'peak(BA)'");
  EXPECT_EQ(none.status, 2);
  EXPECT_TRUE(none.out.empty());
  EXPECT_NE(none.err.find("--objective:1:6: error: peak(BA) is over the deterministic inputs (step, bump, harmonic, "
                          "chirp, table, or same of one), and network 'passive' has none"),
            std::string::npos)
      << none.err;
  const auto unknown = isd("optimize bump_only.isd --objective 'vdv(BAA)'");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("--objective:1:5: error: unknown output 'BAA' in 'vdv(...)' (did you mean 'BA'?)"),
            std::string::npos)
      << unknown.err;
  const auto two = isd("optimize bump_only.isd --objective 'peak(BA)' --constraint 'mean_square(SWS, bump) <= 1'");
  EXPECT_EQ(two.status, 2);
  EXPECT_NE(two.err.find("--constraint:1:16: error: mean_square(OUTPUT) takes one output"), std::string::npos)
      << two.err;
  const auto budget = isd("optimize bump_only.isd --objective 'peak(BA)' --duration 100 --dt 1e-5");
  EXPECT_EQ(budget.status, 2);
  EXPECT_NE(budget.err.find("above the budget of 2e+06"), std::string::npos) << budget.err;
}

}  // namespace
