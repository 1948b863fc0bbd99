// Reliability and security III (issue 28): checkpoints never resume across a changed input and
// refuse damaged or forged lines; output lost on a full stdout or disk is an error; codegen's files
// are one unit; no usable cache still runs every network; leftovers of other users are kept; long
// network names; absurd GA sizes; a non-network file is never quoted; a cache behind another user's
// symlink is not used. The file-system cases use /dev/full, or a small tmpfs when this process may
// mount one (root), and skip with a message otherwise.
#include "run_isd.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = isd::test::CliResult;

// A quarter car whose strut is a part file beside it (`use`), and that part.
const char* const kVehicle =
    "network relio_vehicle\n"
    "param ms = 250\nparam mu = 35\nparam kt = 150000\n"
    "mass body sprung ms\nmass wheel unsprung mu\n"
    "use strut strut.isd sprung unsprung\n"
    "spring tyre unsprung road k = kt\n"
    "road road\n"
    "output BA = acc(sprung)\noutput SWS = disp(sprung) - disp(unsprung)\n";
std::string strut(double c) {
  return "network strut\nport a b\nparam k = 20000\nparam c = " + std::to_string(c) +
         "\nspring s a b k = k\ndamper d a b c = c\n";
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

class Reliability : public ::testing::Test {
 protected:
  static fs::path cache() { return fs::temp_directory_path() / ("isd-relio-cache-" + std::to_string(::getpid())); }
  static void TearDownTestSuite() { fs::remove_all(cache()); }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("isd-relio-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!mounted_.empty()) ::umount2(mounted_.c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }
  /// `env ENV isd ARGS > STDOUT` in the test's directory (`stdout_to` empty: a file of the directory).
  Result run(const std::string& args, const std::string& env = "", const std::string& stdout_to = "") const {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string line = "cd '" + dir_.string() + "' && env ISD_CACHE_DIR='" + cache().string() + "' " + env +
                             " '" ISD_BINARY "' " + args + " > '" + (stdout_to.empty() ? out.string() : stdout_to) +
                             "' 2> '" + err.string() + "' < /dev/null";
    const int rc = std::system(line.c_str());
    Result r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    if (stdout_to.empty()) r.out = isd::test::slurp(out);
    r.err = isd::test::slurp(err);
    return r;
  }
  /// A tmpfs of `kib` KiB at DIR/small, or "" when this process may not mount one.
  fs::path small_fs(int kib) {
    const fs::path p = dir_ / "small";
    fs::create_directories(p);
    if (::mount("tmpfs", p.c_str(), "tmpfs", 0, ("size=" + std::to_string(kib) + "k").c_str()) != 0) return {};
    mounted_ = p;
    return p;
  }
  fs::path dir_, mounted_;
};

const std::string kSweep = "sweep vehicle.isd --method covariance --param ms --from 200 --to 300 --points 4 --json";

// ---- 1. checkpoints over every file the network reads -----------------------------------------

TEST_F(Reliability, CheckpointIsNotResumedAfterAUsedPartWasEdited) {
  write(dir_ / "vehicle.isd", kVehicle);
  write(dir_ / "strut.isd", strut(1500));
  const Result first = run(kSweep + " --checkpoint ck");
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string before = isd::test::slurp(dir_ / "ck");

  // The part changes, the files named on the command line do not: the old points must not come back.
  write(dir_ / "strut.isd", strut(3000));
  const Result resumed = run(kSweep + " --checkpoint ck");
  EXPECT_EQ(resumed.status, 2) << resumed.err;
  EXPECT_NE(resumed.err.find("different command or inputs"), std::string::npos) << resumed.err;
  EXPECT_EQ(resumed.out, "");
  EXPECT_EQ(isd::test::slurp(dir_ / "ck"), before);  // left as it was

  // The edit does change the numbers (so resuming would have printed stale ones).
  const Result fresh = run(kSweep);
  ASSERT_EQ(fresh.status, 0) << fresh.err;
  EXPECT_NE(json::parse(fresh.out)["rms"], json::parse(first.out)["rms"]);

  // Back to the original part: the checkpoint matches again and resumes to the first run's output.
  write(dir_ / "strut.isd", strut(1500));
  const Result again = run(kSweep + " --checkpoint ck");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find("resuming from ck: 4/4 points"), std::string::npos) << again.err;
  EXPECT_EQ(again.out, first.out);
}

TEST_F(Reliability, CheckpointIsNotResumedWhenIsdPartsDirFindsAnotherPart) {
  // `use strut my_strut …` by name: ISD_PARTS_DIR decides which file that is.
  std::string vehicle = kVehicle;
  vehicle.replace(vehicle.find("strut.isd"), 9, "my_strut");
  write(dir_ / "vehicle.isd", vehicle);
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  write(dir_ / "a" / "my_strut.isd", strut(1500));
  write(dir_ / "b" / "my_strut.isd", strut(2500));
  ASSERT_EQ(run(kSweep + " --checkpoint ck", "ISD_PARTS_DIR=a").status, 0);
  const Result other = run(kSweep + " --checkpoint ck", "ISD_PARTS_DIR=b");
  EXPECT_EQ(other.status, 2) << other.err;
}

TEST_F(Reliability, CheckpointIsNotResumedAfterTheBaselineFileWasEdited) {
  // optimize --starts with a `baseline FILE` line: the baseline's text is an input too.
  write(dir_ / "base.isd", isd::test::slurp(fs::path(ISD_NETWORKS_DIR) / "passive.isd"));
  std::string net = isd::test::slurp(fs::path(ISD_NETWORKS_DIR) / "passive.isd");
  ASSERT_NE(net.find("baseline passive.isd"), std::string::npos);
  net.replace(net.find("baseline passive.isd"), 20, "baseline base.isd");
  write(dir_ / "net.isd", net);
  const std::string cmd =
      "optimize net.isd --algorithm paper-ga --method covariance --starts 2 --population 8 "
      "--generations 2 --seed 3 --json --checkpoint ck";
  const Result first = run(cmd);
  ASSERT_EQ(first.status, 0) << first.err;
  std::string base = isd::test::slurp(dir_ / "base.isd");
  base += "\n# edited\n";
  write(dir_ / "base.isd", base);
  const Result second = run(cmd);
  EXPECT_EQ(second.status, 2) << second.err;
}

// ---- 7. every checkpoint line validated ---------------------------------------------------------

class DamagedCheckpoint : public Reliability {
 protected:
  void SetUp() override {
    Reliability::SetUp();
    const Result r =
        run("sweep passive --method covariance --param k1 --from 10000 --to 20000 --points 3 --json "
            "--checkpoint ck");
    ASSERT_EQ(r.status, 0) << r.err;
    good_ = r.out;
    std::ifstream f(dir_ / "ck");
    for (std::string l; std::getline(f, l);) lines_.push_back(l);
    ASSERT_EQ(lines_.size(), 4u);
  }
  /// The checkpoint with line `n` (1-based) replaced, and the rerun's result.
  Result with_line(size_t n, const std::string& text) {
    std::string all;
    for (size_t i = 0; i < lines_.size(); ++i) all += (i + 1 == n ? text : lines_[i]) + "\n";
    write(dir_ / "ck", all);
    return run(
        "sweep passive --method covariance --param k1 --from 10000 --to 20000 --points 3 --json "
        "--checkpoint ck");
  }
  void expect_refused(const Result& r, size_t line, const std::string& why) {
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("--checkpoint ck:" + std::to_string(line) + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
  }
  std::string good_;
  std::vector<std::string> lines_;
};

TEST_F(DamagedCheckpoint, NegativeRmsIsRefusedWithItsLine) {
  json j = json::parse(lines_[2]);
  j["result"]["rms"][0] = -1.0;
  expect_refused(with_line(3, j.dump()), 3, "negative");
}

TEST_F(DamagedCheckpoint, UnknownStatusIsRefused) {
  json j = json::parse(lines_[1]);
  j["result"]["status"] = 17;
  expect_refused(with_line(2, j.dump()), 2, "unknown status");
}

TEST_F(DamagedCheckpoint, WronglyTypedFieldIsACleanError) {
  json j = json::parse(lines_[1]);
  j["result"]["rms"] = "lots";
  expect_refused(with_line(2, j.dump()), 2, "\"rms\"");
  j = json::parse(lines_[1]);
  j["result"]["rms"][1] = json::object();
  expect_refused(with_line(2, j.dump()), 2, "not a number");
  j = json::parse(lines_[1]);
  j["task"] = "0";
  expect_refused(with_line(2, j.dump()), 2, "task number");
  expect_refused(with_line(3, "{not json"), 3, "not a JSON line");
}

TEST_F(DamagedCheckpoint, TaskOutOfRangeOrGivenTwiceDifferentlyIsRefused) {
  json j = json::parse(lines_[1]);
  j["task"] = 3;
  expect_refused(with_line(2, j.dump()), 2, "does not exist");
  json k = json::parse(lines_[2]);
  k["task"] = json::parse(lines_[1])["task"];
  expect_refused(with_line(3, k.dump()), 3, "twice");
}

TEST_F(DamagedCheckpoint, TornLastLineIsStillDroppedQuietly) {
  std::string all = lines_[0] + "\n" + lines_[1] + "\n" + lines_[2] + "\n" + lines_[3].substr(0, 10);
  write(dir_ / "ck", all);
  const Result r =
      run("sweep passive --method covariance --param k1 --from 10000 --to 20000 --points 3 --json "
          "--checkpoint ck");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, good_);
}

// ---- 2. output lost is an error -----------------------------------------------------------------

TEST_F(Reliability, FullStandardOutputIsExitOneWithAMessage) {
  for (const std::string& args :
       {std::string("rms passive --json"), std::string("simulate passive --duration 2 --csv -"),
        std::string("sweep passive --method covariance --points 5 --json"), std::string("rms passive")}) {
    const Result r = run(args, "", "/dev/full");
    EXPECT_EQ(r.status, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("cannot write the output to standard output"), std::string::npos) << args << "\n" << r.err;
  }
}

TEST_F(Reliability, FullFileSystemForStdoutAndForCsvFile) {
  const fs::path small = small_fs(64);
  if (small.empty()) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root): only /dev/full was checked";
  const Result r = run("simulate passive --duration 20 --csv -", "", (small / "out.csv").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("cannot write the output to standard output"), std::string::npos) << r.err;
  // A file target: nothing partial is left.
  const Result f = run("simulate passive --duration 20 --csv " + (small / "file.csv").string());
  EXPECT_EQ(f.status, 1) << f.err;
  EXPECT_FALSE(fs::exists(small / "file.csv"));
  for (const auto& e : fs::directory_iterator(small))
    EXPECT_EQ(e.path().filename().string().find("file.csv"), std::string::npos) << e.path();
}

// ---- 8. codegen -o DIR as one unit ----------------------------------------------------------------

TEST_F(Reliability, CodegenOnAFullDiskLeavesTheOldPairWhole) {
  const fs::path small = small_fs(256);
  if (small.empty()) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  const fs::path out = small / "gen";
  ASSERT_EQ(run("codegen passive -o " + out.string()).status, 0);
  std::map<std::string, std::string> old;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.is_regular_file()) old[e.path().string()] = isd::test::slurp(e.path());
  ASSERT_GE(old.size(), 2u);
  // The same network with another output: the same four file names, a new header and source.
  std::string v2 = isd::test::slurp(fs::path(ISD_NETWORKS_DIR) / "passive.isd");
  v2 += "\noutput VEL = vel(sprung)\n";
  write(dir_ / "passive.isd", v2);
  // Fill the disk but for a few KiB: the new header fits, the new source does not.
  {
    std::ofstream fill(small / "fill", std::ios::binary);
    const std::string block(4096, 'x');
    while (fill.write(block.data(), static_cast<std::streamsize>(block.size())) && fill.flush()) {
    }
  }
  fs::resize_file(small / "fill", fs::file_size(small / "fill") - 12 * 1024);
  const Result r = run("codegen ./passive.isd -o " + out.string());
  EXPECT_EQ(r.status, 1) << r.err;
  for (const auto& [p, text] : old) EXPECT_EQ(isd::test::slurp(p), text) << p << " changed: a mismatched pair";
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, old.size()) << "a temporary or a new file was left behind";
  // With room again, the new set is written whole.
  fs::remove(small / "fill");
  ASSERT_EQ(run("codegen ./passive.isd -o " + out.string()).status, 0);
  EXPECT_NE(isd::test::slurp(out / "passive.h"), old[(out / "passive.h").string()]);
  EXPECT_NE(isd::test::slurp(out / "passive.cpp").find("VEL"), std::string::npos);
}

// ---- 6. no creatable cache directory ------------------------------------------------------------

TEST_F(Reliability, NoCacheDirectoryStillRunsShippedAndUserNetworks) {
  write(dir_ / "vehicle.isd", kVehicle);
  write(dir_ / "strut.isd", strut(1500));
  // No HOME at all, and a HOME under which nothing can be made, even by root (/dev/null is no folder).
  for (const std::string& env : {std::string("-u ISD_CACHE_DIR -u HOME -u XDG_CACHE_HOME"),
                                 std::string("-u ISD_CACHE_DIR -u XDG_CACHE_HOME HOME=/dev/null/home")}) {
    // run() sets ISD_CACHE_DIR first; a second `env -u` removes it again.
    const Result shipped = run("rms passive --json", "env " + env);
    EXPECT_EQ(shipped.status, 0) << env << "\n" << shipped.err;
    // Simulation compiles (privately); the covariance RMS needs no compile, hence no cache.
    const Result user = run("rms vehicle.isd --method simulation --duration 10 --json", "env " + env);
    EXPECT_EQ(user.status, 0) << env << "\n" << user.err;
    EXPECT_NE(user.err.find("privately without caching"), std::string::npos) << user.err;
    const Result linear = run("rms vehicle.isd --method covariance --json", "env " + env);
    EXPECT_EQ(linear.status, 0) << env << "\n" << linear.err;
    EXPECT_EQ(linear.err.find("warning"), std::string::npos) << linear.err;
  }
}

// ---- 10. the smaller ones ---------------------------------------------------------------------------

TEST_F(Reliability, LongNetworkNameWorksInTheCache) {
  const std::string name(240, 'n');
  std::string text = isd::test::slurp(fs::path(ISD_NETWORKS_DIR) / "passive.isd");
  text.replace(text.find("network passive"), 15, "network " + name);
  const std::string file = std::string(200, 'f') + ".isd";
  write(dir_ / file, text);
  const fs::path own_cache = dir_ / "cache";
  // Simulation compiles the network (the covariance RMS would interpret it, with no cache entry).
  const Result r =
      run("rms " + file + " --method simulation --duration 10 --json", "ISD_CACHE_DIR=" + own_cache.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  size_t objects = 0;
  for (const auto& e : fs::directory_iterator(own_cache)) {
    EXPECT_LT(e.path().filename().string().size(), 128u) << e.path();
    objects += e.path().extension() == ".so" ? 1 : 0;
  }
  EXPECT_EQ(objects, 1u);
  const Result again =
      run("rms " + file + " --method simulation --duration 10 --json", "ISD_CACHE_DIR=" + own_cache.string());
  EXPECT_EQ(again.out, r.out);
  EXPECT_EQ(again.err.find("compiled"), std::string::npos) << again.err;  // from the cache this time
}

TEST_F(Reliability, AbsurdPopulationIsRefusedUpFrontNamingTheOption) {
  for (const std::string& args : {std::string("optimize passive --algorithm paper-ga --population 1e9"),
                                  std::string("optimize passive --algorithm paper-ga --population 1000000000"),
                                  std::string("optimize passive --algorithm nsga2 --generations 99999999999"),
                                  std::string("enumerate qc_slot --slot strut --population 0")}) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_TRUE(r.err.find("--population must be a whole number from 1 to 100000") != std::string::npos ||
                r.err.find("--generations must be a whole number from 1 to 1000000") != std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  }
}

TEST_F(Reliability, ErrorNeverQuotesAFileThatIsNotANetworkFile) {
  write(dir_ / "secret.txt", "root:$6$s3cr3tHash:19000:0:99999:7:::\n");
  std::string net = kVehicle;
  net.replace(net.find("strut.isd"), 9, "./secret.txt");
  write(dir_ / "vehicle.isd", net);
  const Result r = run("rms vehicle.isd");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("not a network file"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("s3cr3t"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("root:"), std::string::npos) << r.err;
}

TEST_F(Reliability, OtherUsersLeftoversInASharedFolderAreKept) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (to own files as another user)";
  const fs::path shared = dir_ / "shared";
  fs::create_directories(shared);
  ::chmod(shared.c_str(), 01777);
  // Names of leftovers of a process that is gone (PID 999999999), two hours old.
  const fs::path theirs = shared / ".out.csv.isd-tmp.999999999.AbCdEf",
                 mine = shared / ".old.csv.isd-tmp.999999998.AbCdEf";
  write(theirs, "theirs");
  write(mine, "mine");
  ASSERT_EQ(::chown(theirs.c_str(), 65534, 65534), 0);
  const struct timeval old[2] = {{::time(nullptr) - 7200, 0}, {::time(nullptr) - 7200, 0}};
  ::utimes(theirs.c_str(), old);
  ::utimes(mine.c_str(), old);
  const Result r = run("simulate passive --duration 1 --csv " + (shared / "out.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(theirs)) << "another user's file was removed as a leftover";
  EXPECT_FALSE(fs::exists(mine)) << "the user's own leftover should be removed";
}

TEST_F(Reliability, CacheBehindAnotherUsersSymlinkIsNotUsed) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (to own a symlink as another user)";
  write(dir_ / "vehicle.isd", kVehicle);
  write(dir_ / "strut.isd", strut(1500));
  const fs::path real = dir_ / "real-cache";
  fs::create_directories(real);
  ::chmod(real.c_str(), 0700);
  fs::create_directory_symlink(real, dir_ / "link");
  ASSERT_EQ(::lchown((dir_ / "link").c_str(), 65534, 65534), 0);
  const Result r =
      run("rms vehicle.isd --method simulation --duration 10 --json", "ISD_CACHE_DIR=" + (dir_ / "link").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("symbolic link"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(real)) << "the cache behind the foreign link was written";
}

}  // namespace
