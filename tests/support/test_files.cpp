// isd_support's files: temporaries never follow planted symlinks, only isd's own directories are
// replaced, input files are regular and bounded, stale temporaries of dead processes go away.
#include "isd/support/files.h"
#include "isd/support/interrupt.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using namespace isd::support;

namespace {

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("isd-support-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  size_t entries() const {
    return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
};

// A process id that does not run (for names of a dead process's temporaries).
long dead_pid() {
  for (long p = 4000000; p > 1000; --p)
    if (::kill(static_cast<pid_t>(p), 0) != 0 && errno == ESRCH) return p;
  return 0;
}

void age(const fs::path& p, int seconds) {
  fs::last_write_time(p, fs::last_write_time(p) - std::chrono::seconds(seconds));
}

TEST_F(Files, WriteFileReplacesARegularFileAndLeavesNoTemporary) {
  put(dir_ / "a.txt", "old");
  write_file((dir_ / "a.txt").string(), "new");
  EXPECT_EQ(slurp(dir_ / "a.txt"), "new");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(Files, OutputFileWithoutCommitLeavesThePreviousFileAndNoTemporary) {
  put(dir_ / "a.txt", "old");
  {
    OutputFile f((dir_ / "a.txt").string());
    f.stream() << "partial";
    EXPECT_TRUE(fs::exists(f.temp_path()));
  }
  EXPECT_EQ(slurp(dir_ / "a.txt"), "old");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(Files, OutputFileRefusesADirectoryASymlinkAndADevice) {
  fs::create_directory(dir_ / "d");
  put(dir_ / "victim", "mine");
  fs::create_symlink(dir_ / "victim", dir_ / "link");
  EXPECT_THROW(write_file((dir_ / "d").string(), "x"), RefusedOutput);
  EXPECT_THROW(write_file((dir_ / "link").string(), "x"), RefusedOutput);
  EXPECT_THROW(write_file("/dev/null", "x"), RefusedOutput);
  EXPECT_EQ(slurp(dir_ / "victim"), "mine");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link"));
}

TEST_F(Files, TemporaryIsPrivateAndNeverAPlantedName) {
  OutputFile f((dir_ / "a.csv").string());
  const fs::path t = f.temp_path();
  EXPECT_EQ(t.parent_path(), dir_);  // same file system as the target: rename is atomic
  struct stat st {};
  ASSERT_EQ(::lstat(t.c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  EXPECT_EQ(t.filename().string().rfind(".a.csv.isd-tmp." + std::to_string(::getpid()) + ".", 0), 0u) << t;
}

TEST_F(Files, OutputDirReplacesOnlyItsOwnOrAnEmptyDirectory) {
  const fs::path out = dir_ / "out";
  {
    OutputDir d(out);  // missing: fine
    put(d.path() / "report.html", "one");
    d.commit();
  }
  EXPECT_TRUE(fs::exists(out / kOutputMarker));
  {
    OutputDir d(out);  // isd's own: replaced
    put(d.path() / "report.html", "two");
    d.commit();
  }
  EXPECT_EQ(slurp(out / "report.html"), "two");
  fs::create_directory(dir_ / "empty");
  {
    OutputDir d(dir_ / "empty");
    d.commit();
  }
  EXPECT_TRUE(fs::exists(dir_ / "empty" / kOutputMarker));
  fs::create_directory(dir_ / "users");
  put(dir_ / "users" / "thesis.tex", "years of work");
  EXPECT_THROW(OutputDir{dir_ / "users"}, RefusedOutput);
  put(dir_ / "notes.txt", "notes");
  EXPECT_THROW(OutputDir{dir_ / "notes.txt"}, RefusedOutput);
  fs::create_directory_symlink(out, dir_ / "link");
  EXPECT_THROW(OutputDir{dir_ / "link"}, RefusedOutput);
  EXPECT_EQ(slurp(dir_ / "users" / "thesis.tex"), "years of work");
  EXPECT_EQ(slurp(dir_ / "notes.txt"), "notes");
  // Nothing but the outputs: no temporaries or old copies left beside them.
  EXPECT_EQ(entries(), 5u);
}

TEST_F(Files, OutputDirWithoutCommitIsRemovedAndThePreviousOutputStays) {
  {
    OutputDir d(dir_ / "out");
    put(d.path() / "report.html", "one");
    d.commit();
  }
  {
    OutputDir d(dir_ / "out");
    put(d.path() / "report.html", "partial");
  }
  EXPECT_EQ(slurp(dir_ / "out" / "report.html"), "one");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(Files, ReadInputFileRefusesDevicesDirectoriesAndLargeFiles) {
  EXPECT_THROW(read_input_file("/dev/zero"), BadInputFile);
  EXPECT_THROW(read_input_file(dir_.string()), BadInputFile);
  EXPECT_THROW(read_input_file((dir_ / "missing").string()), BadInputFile);
  put(dir_ / "big", std::string(2000, '#'));
  EXPECT_THROW(read_input_file((dir_ / "big").string(), 1000), BadInputFile);
  EXPECT_EQ(read_input_file((dir_ / "big").string(), 2000).size(), 2000u);
}

TEST_F(Files, StaleTemporariesOfDeadProcessesAreRemoved) {
  const long dead = dead_pid();
  ASSERT_GT(dead, 0);
  const std::string d = std::to_string(dead), me = std::to_string(::getpid());
  put(dir_ / (".a.csv.isd-tmp." + d + ".AbCdEf"), "stale");
  fs::create_directory(dir_ / (".out.isd-tmp." + d + ".XyZ123"));
  fs::create_directory(dir_ / (".reproduce-out.tmp-" + d));   // older versions' name
  put(dir_ / (".b.csv.isd-tmp." + d + ".AbCdEf"), "recent");  // young: may still be written by a restart
  put(dir_ / (".c.csv.isd-tmp." + me + ".AbCdEf"), "live");   // its process runs
  put(dir_ / ".hidden.isd-tmp.notes", "user's");              // not our pattern
  for (const char* n : {".a.csv.isd-tmp.", ".out.isd-tmp.", ".reproduce-out.tmp-"})
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().rfind(n, 0) == 0) age(e.path(), 2 * kStaleSeconds);
  age(dir_ / (".c.csv.isd-tmp." + me + ".AbCdEf"), 2 * kStaleSeconds);
  age(dir_ / ".hidden.isd-tmp.notes", 2 * kStaleSeconds);
  remove_stale_temporaries(dir_);
  EXPECT_EQ(entries(), 3u);
  EXPECT_TRUE(fs::exists(dir_ / (".b.csv.isd-tmp." + d + ".AbCdEf")));
  EXPECT_TRUE(fs::exists(dir_ / (".c.csv.isd-tmp." + me + ".AbCdEf")));
  EXPECT_TRUE(fs::exists(dir_ / ".hidden.isd-tmp.notes"));
}

TEST_F(Files, RegisteredTemporariesAreRemovedOnRequest) {
  OutputFile f((dir_ / "a.csv").string());
  OutputDir d(dir_ / "out");
  remove_registered_temporaries();  // what the interrupt watcher does before _exit(130)
  EXPECT_EQ(entries(), 0u);
}

TEST(Interrupt, StopFlagIsSharedAndThrows) {
  clear_stop();
  EXPECT_NO_THROW(throw_if_stopped());
  request_stop();
  EXPECT_TRUE(stop_requested());
  EXPECT_THROW(throw_if_stopped(), Interrupted);
  clear_stop();
}

}  // namespace

namespace {

TEST(Interrupt, ASignalInsideAStopScopeOnlySetsTheFlags) {
  install_interrupt_handlers();
  clear_stop();
  StopScope scope;  // unlimited grace: the work stops itself
  ASSERT_EQ(::raise(SIGINT), 0);
  EXPECT_TRUE(stop_requested());
  clear_stop();  // what an optimiser does when it starts
  EXPECT_TRUE(interrupt_received());
}

}  // namespace

namespace {

// codegen -o DIR (#28 item 8): several files as one unit.
class FileSet : public Files {};

TEST_F(FileSet, WriteFilesReplacesEveryFileAndLeavesNoTemporary) {
  put(dir_ / "a.h", "old header");
  put(dir_ / "a.cpp", "old source");
  write_files({{(dir_ / "a.h").string(), "new header"},
               {(dir_ / "a.cpp").string(), "new source"},
               {(dir_ / "b.txt").string(), "new file"}});
  EXPECT_EQ(slurp(dir_ / "a.h"), "new header");
  EXPECT_EQ(slurp(dir_ / "a.cpp"), "new source");
  EXPECT_EQ(slurp(dir_ / "b.txt"), "new file");
  EXPECT_EQ(entries(), 3u);
}

TEST_F(FileSet, ARefusedTargetLeavesEveryFileAsItWas) {
  put(dir_ / "a.h", "old header");
  fs::create_directories(dir_ / "a.cpp");  // not a file isd may replace
  EXPECT_THROW(write_files({{(dir_ / "a.h").string(), "new header"}, {(dir_ / "a.cpp").string(), "new source"}}),
               RefusedOutput);
  EXPECT_EQ(slurp(dir_ / "a.h"), "old header");
  EXPECT_EQ(entries(), 2u);
}

TEST(Interrupt, SigintToStopSetsTheFlagsAndGivesTheHostsHandlerBack) {
  static volatile sig_atomic_t host_saw = 0;
  struct sigaction host {
  }, saved{};
  host.sa_handler = [](int) { host_saw = 1; };
  sigemptyset(&host.sa_mask);
  ASSERT_EQ(::sigaction(SIGINT, &host, &saved), 0);
  {
    SigintToStop outer;
    {
      SigintToStop inner;  // nested scopes share one installation
      EXPECT_FALSE(abandon_requested());
      ASSERT_EQ(::raise(SIGINT), 0);
      EXPECT_TRUE(inner.interrupted());
      EXPECT_TRUE(abandon_requested());
      EXPECT_TRUE(stop_requested());
      EXPECT_THROW(throw_if_abandoned(), Interrupted);
    }
    EXPECT_TRUE(outer.interrupted());
    EXPECT_TRUE(abandon_requested());  // until the last scope ends
    EXPECT_EQ(host_saw, 0);
  }
  EXPECT_FALSE(abandon_requested());
  EXPECT_FALSE(stop_requested());
  ASSERT_EQ(::raise(SIGINT), 0);
  EXPECT_EQ(host_saw, 1);  // the host's handler is back
  SigintToStop later;
  EXPECT_FALSE(later.interrupted());
  ::sigaction(SIGINT, &saved, nullptr);
}

}  // namespace
