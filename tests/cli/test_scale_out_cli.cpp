// Scale-out (issue 19, docs/scale-out.md): `mpirun -n R isd …` gives the same JSON for R = 1, 2, 3
// as one process, for enumerate, a grid sweep and a multi-start optimize; a checkpoint written by a
// run ended midway resumes to the same result (also on another number of ranks); a checkpoint of
// another command is refused with exit status 2 and left as it was. All seeded, all small.
#include "run_isd.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = isd::test::CliResult;

const std::string kMpiexec = ISD_MPIEXEC;  // empty: isd was configured without MPI

class ScaleOut : public ::testing::Test {
 protected:
  static fs::path cache() { return fs::temp_directory_path() / ("isd-scale-out-cache-" + std::to_string(::getpid())); }
  static void TearDownTestSuite() { fs::remove_all(cache()); }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("isd-scale-out-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// `isd ARGS` in one process (ranks == 0) or under `mpirun -n ranks`, with `env` before it.
  Result run(int ranks, const std::string& args, const std::string& env = "") const {
    std::string cmd;
    if (ranks > 0)
      cmd = "'" + kMpiexec + "' -n " + std::to_string(ranks) +
            " --oversubscribe --allow-run-as-root --bind-to none --mca btl self,vader '" ISD_BINARY "' ";
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string line = "cd '" + dir_.string() + "' && env ISD_CACHE_DIR='" + cache().string() + "' " + env + " " +
                             (ranks > 0 ? cmd : std::string("'" ISD_BINARY "' ")) + args + " > '" + out.string() +
                             "' 2> '" + err.string() + "' < /dev/null";
    const int rc = std::system(line.c_str());
    Result r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = isd::test::slurp(out);
    r.err = isd::test::slurp(err);
    return r;
  }
  /// The JSON of one process and of mpirun -n 1, 2, 3 must be the same text.
  json same_on_every_rank_count(const std::string& args) const {
    const Result one = run(0, args + " --json");
    EXPECT_EQ(one.status, 0) << args << "\n" << one.err;
    if (kMpiexec.empty()) {
      std::cerr << "isd was configured without MPI: only the one-process run is checked\n";
      return json::parse(one.out);
    }
    for (int ranks : {1, 2, 3}) {
      const Result r = run(ranks, args + " --json");
      EXPECT_EQ(r.status, 0) << "mpirun -n " << ranks << " isd " << args << "\n" << r.err;
      EXPECT_EQ(r.out, one.out) << "mpirun -n " << ranks << " isd " << args;
    }
    return json::parse(one.out);
  }
  fs::path dir_;
};

// Two-element candidates, a tiny GA: a handful of tasks that cost a few tens of milliseconds.
const std::string kEnumerate =
    "enumerate qc_slot --slot strut --max-elements 2 --f0 0 --starts 1 --population 12 --generations 3 --threads 1";

TEST_F(ScaleOut, EnumerateIsTheSameOnEveryNumberOfRanks) {
  const json j = same_on_every_rank_count(kEnumerate);
  ASSERT_GE(j["count"].get<int>(), 4);  // several tasks, so three ranks all get work
  EXPECT_EQ(j["candidates"].size(), j["count"].get<size_t>());
  EXPECT_EQ(j["candidates"][0]["rank"], 1);
}

TEST_F(ScaleOut, TwoParameterSweepOverSpeedsAndRoadClassesIsTheSameOnEveryNumberOfRanks) {
  const json j = same_on_every_rank_count(
      "sweep series_isd --method covariance --grid c=1000,3000,3 --grid b=100,300,2 --speeds 10,20 --road-classes B,C");
  ASSERT_EQ(j["axes"].size(), 4u);
  EXPECT_EQ(j["axes"][0]["name"], "c");
  EXPECT_EQ(j["axes"][3]["values"], json::array({"B", "C"}));
  ASSERT_EQ(j["points"].size(), 3u * 2 * 2 * 2);
  // The first axis varies slowest, the road class fastest; class C has 4x the G0 of B, so every RMS
  // of this linear model doubles (the covariance method: exact).
  const json& b = j["points"][0];
  const json& c = j["points"][1];
  EXPECT_EQ(b["c"], 1000.0);
  EXPECT_EQ(b["b"], 100.0);
  EXPECT_EQ(b["speed"], 10.0);
  EXPECT_EQ(b["road"], "B");
  EXPECT_EQ(c["road"], "C");
  for (const auto& [out, v] : b["rms"].items())
    EXPECT_NEAR(c["rms"][out].get<double>(), 2 * v.get<double>(), 1e-9 * v.get<double>()) << out;
  EXPECT_EQ(j["points"][23]["c"], 3000.0);
}

TEST_F(ScaleOut, MultiStartOptimizeIsTheSameOnEveryNumberOfRanksAndKeepsTheBestStart) {
  const std::string args = "optimize series_isd --population 12 --generations 3 --threads 1";
  const json j = same_on_every_rank_count(args + " --starts 3");
  EXPECT_EQ(j["starts"], 3);
  ASSERT_EQ(j["start_J"].size(), 3u);
  double best = j["start_J"][0].get<double>();
  for (const auto& v : j["start_J"]) best = std::min(best, v.get<double>());
  EXPECT_EQ(j["J"].get<double>(), best);
  EXPECT_EQ(j["start_J"][j["start"].get<size_t>()].get<double>(), best);
  // Start i is seeded SEED + i, not from the rank: start 0 is the plain run with --seed 1.
  const Result plain = run(0, args + " --json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_EQ(json::parse(plain.out)["J"].get<double>(), j["start_J"][0].get<double>());
}

// Signal inputs (`input` statements, docs/inputs.md) reach every rank: each rank rebuilds them from
// the network file and the command line, so a multi-start optimisation of a tuned mass damper under
// white force and a base acceleration, one of them added with --input, is the same on every rank count.
TEST_F(ScaleOut, SignalInputsAreTheSameOnEveryNumberOfRanks) {
  std::ofstream(dir_ / "tmd.isd") << "network tmd\nparam m = 1000\nparam k = 4e5\nparam mu = 0.05\n"
                                     "param f = 0.96 [0.8, 1.1]\nparam zeta = 0.1 [0.01, 0.3]\nmass floor x m\n"
                                     "mass absorber xa mu*m\nspring structure x base k = k\n"
                                     "spring tuning xa x k = mu*m*(f^2)*k/m\n"
                                     "damper tuning_d xa x c = 2*zeta*mu*m*f*(k/m)^(1/2)\n"
                                     "input quake base acc white intensity = 0.1 filter = 30/(s + 30)\n"
                                     "output drift = disp(x) - disp(base)\noutput stroke = disp(xa) - disp(x)\n";
  const json j = same_on_every_rank_count(
      "optimize tmd.isd --input 'wind x force white intensity = 1e4' --objective 'rms(drift, quake) + "
      "1e-3*rms(stroke, wind)' --population 8 --generations 2 --threads 1 --starts 2");
  EXPECT_EQ(j["starts"], 2);
  EXPECT_TRUE(std::isfinite(j["J"].get<double>()));
}

TEST_F(ScaleOut, CheckpointOfARunEndedMidwayResumesToTheSameResult) {
  const Result reference = run(0, kEnumerate + " --json");
  ASSERT_EQ(reference.status, 0) << reference.err;
  const std::string ck = (dir_ / "search.ckpt").string();
  // The hook ends the process abruptly (std::_Exit, as a kill) after two recorded tasks.
  const Result killed = run(0, kEnumerate + " --json --checkpoint " + ck, "ISD_DISTRIB_STOP_AFTER=2");
  ASSERT_NE(killed.status, 0);
  EXPECT_TRUE(killed.out.empty());
  {
    std::ifstream f(ck);
    std::string line;
    int lines = 0;
    while (std::getline(f, line)) ++lines;
    EXPECT_EQ(lines, 3) << "a header and two finished tasks";
  }
  // A kill in the middle of a write leaves a torn last line: dropped on reading, not an error.
  std::ofstream(ck, std::ios::app) << "{\"task\":3,\"resu";
  // No temporaries left beside it.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find("isd-tmp"), std::string::npos) << e.path();
  const Result resumed = run(kMpiexec.empty() ? 0 : 2, kEnumerate + " --json --checkpoint " + ck);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming"), std::string::npos) << resumed.err;
  EXPECT_EQ(resumed.out, reference.out);
  // Complete now: a third run only reads it.
  const Result again = run(0, kEnumerate + " --json --checkpoint " + ck);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.out, reference.out);
}

TEST_F(ScaleOut, MismatchedCheckpointIsRefusedAndLeftAsItWas) {
  const std::string ck = (dir_ / "sweep.ckpt").string();
  const std::string sweep = "sweep series_isd --method covariance --grid c=1000,3000,3 --grid b=100,300,2";
  ASSERT_EQ(run(0, sweep + " --json --checkpoint " + ck).status, 0);
  const std::string before = isd::test::slurp(ck);
  for (int ranks : {0, 2}) {
    if (ranks > 0 && kMpiexec.empty()) continue;
    const Result r = run(ranks, sweep + " --speeds 30 --json --checkpoint " + ck);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_NE(r.err.find("different command or inputs"), std::string::npos) << r.err;
    EXPECT_EQ(isd::test::slurp(ck), before);
  }
  // A file that is not a checkpoint is not overwritten either.
  const std::string other = (dir_ / "notes.txt").string();
  std::ofstream(other) << "my notes\n";
  const Result r = run(0, sweep + " --json --checkpoint " + other);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(isd::test::slurp(other), "my notes\n");
}

TEST_F(ScaleOut, MpiexecIsThereWhenIsdWasBuiltWithMpi) {
  if (kMpiexec.empty()) GTEST_SKIP() << "configured without MPI";
  // Built with MPI: the launcher found at configure time must still run (no silent skipping).
  EXPECT_TRUE(fs::exists(kMpiexec)) << kMpiexec;
}

}  // namespace
