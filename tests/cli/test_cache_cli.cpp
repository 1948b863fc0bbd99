// `isd cache list|clean` (#20): the entries a run-time compile leaves are listed by kind; clean
// removes exactly those (and leftovers of interrupted compiles older than an hour), never a file
// isd did not write, never anything in a cache directory that is not private; the next run
// compiles again and gives the same numbers.
#include "run_isd.h"

#include "isd/support/files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = isd::test::CliResult;

// A command that compiles the network: simulation needs the generated code, while the linear
// answers (covariance RMS, freq, modes, hinf) are interpreted without a compile (docs/codegen.md).
const std::string kCompilingRms = "rms probe.isd --method simulation --duration 10";

const char* kOneMass = R"(network cache_probe
param m = 2
param k = 800
param c = 12
mass body top m
spring spring top road k = k
damper damper top road c = c
road road
output X = disp(top)
)";

class CacheCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("isd-cache-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    cache_ = dir_ / "cache";
    isd::support::write_file((dir_ / "probe.isd").string(), kOneMass);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Result isd(const std::string& args) const { return isd::test::run_isd(dir_, cache_, args); }
  std::set<std::string> kinds(const json& listing) const {
    std::set<std::string> out;
    for (const auto& e : listing["entries"]) out.insert(e["kind"].get<std::string>());
    return out;
  }
  fs::path dir_, cache_;
};

TEST_F(CacheCli, ListShowsWhatACompileLeftAndCleanRemovesOnlyThat) {
  const Result first = isd(kCompilingRms + " --json");
  ASSERT_EQ(first.status, 0) << first.err;
  // Planted: a foreign file, an old and a young build leftover.
  isd::support::write_file((cache_ / "notes.txt").string(), "mine\n");
  fs::create_directories(cache_ / ".build-probe-AbC123");
  fs::create_directories(cache_ / ".build-probe-Young1");
  fs::last_write_time(cache_ / ".build-probe-AbC123", fs::file_time_type::clock::now() - std::chrono::hours(3));

  const Result list = isd("cache list --json");
  ASSERT_EQ(list.status, 0) << list.err;
  const json l = json::parse(list.out);
  EXPECT_EQ(l["directory"], cache_.string());
  EXPECT_EQ(kinds(l),
            (std::set<std::string>{"model", "digest", "lock", "emission", "build leftover", "compiler identity"}));
  EXPECT_EQ(l["foreign"], json({"notes.txt"}));
  for (const auto& e : l["entries"])
    if (e["kind"] == "model") {
      EXPECT_EQ(e["network"], "cache_probe");
    }

  const Result fresh_only = isd("cache clean --older-than 1 --json");  // everything is younger than a day
  ASSERT_EQ(fresh_only.status, 0) << fresh_only.err;
  EXPECT_TRUE(json::parse(fresh_only.out)["removed"].empty()) << fresh_only.out;

  const Result clean = isd("cache clean --json");
  ASSERT_EQ(clean.status, 0) << clean.err;
  const json c = json::parse(clean.out);
  EXPECT_GT(c["bytes"].get<double>(), 0);
  EXPECT_TRUE(fs::exists(cache_ / "notes.txt"));
  EXPECT_TRUE(fs::exists(cache_ / ".build-probe-Young1"));  // may be a compile in progress
  EXPECT_FALSE(fs::exists(cache_ / ".build-probe-AbC123"));
  const json after = json::parse(isd("cache list --json").out);
  EXPECT_EQ(kinds(after), (std::set<std::string>{"build leftover"}));

  const Result again = isd(kCompilingRms + " --json");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.out, first.out);
  EXPECT_NE(again.err.find("compiled network"), std::string::npos) << again.err;
}

TEST_F(CacheCli, CleanRefusesACacheDirectoryThatIsNotPrivate) {
  ASSERT_EQ(isd(kCompilingRms).status, 0);
  ASSERT_EQ(::chmod(cache_.c_str(), 0777), 0);
  const Result clean = isd("cache clean");
  EXPECT_EQ(clean.status, 2);
  EXPECT_NE(clean.err.find("not private"), std::string::npos) << clean.err;
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(cache_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_GE(files, 4u);  // nothing removed
  ::chmod(cache_.c_str(), 0700);
}

TEST_F(CacheCli, ListOfAMissingCacheSaysSo) {
  const Result r = isd("cache list");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("does not exist yet"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(cache_));   // listing creates nothing
  EXPECT_EQ(isd("cache").status, 2);  // a subcommand of cache is required
}

}  // namespace
