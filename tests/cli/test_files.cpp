// `isd` and the files it writes (docs/files.md): --out never replaces what isd did not make, output
// temporaries never follow planted symlinks, input is bounded, an all-infeasible optimisation says
// so, and Ctrl-C stops every subcommand within a second, with exit 130 and nothing left behind.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("isd-files-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    dir_ = root_ / "work";
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // `isd ARGS` run in dir_ (the cache, stdout and stderr live outside it, in root_).
  std::string command(const std::string& args, const std::string& prefix = "") const {
    return prefix + "cd '" + dir_.string() + "' && exec env ISD_CACHE_DIR='" + (root_ / "cache").string() +
           "' '" ISD_BINARY "' " + args + " > '" + (root_ / "stdout").string() + "' 2> '" +
           (root_ / "stderr").string() + "' < /dev/null";
  }
  Result isd(const std::string& args, const std::string& prefix = "") const {
    const int rc = std::system(("timeout 120 sh -c " + quote(command(args, prefix))).c_str());
    Result r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(root_ / "stdout");
    r.err = slurp(root_ / "stderr");
    return r;
  }
  static std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  // Every name under dir_ (recursively), to show that nothing was added or removed.
  std::set<std::string> listing() const {
    std::set<std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) s.insert(fs::relative(e.path(), dir_).string());
    return s;
  }

  // Starts `isd ARGS`; waits until stderr contains `ready` (or `after` passed), sends SIGINT and
  // returns the exit status; `stop_ms` is how long the process took to end after the signal.
  int interrupt(const std::string& args, std::chrono::milliseconds after, double& stop_ms,
                const std::string& ready = "") const {
    const std::string cmd = command(args);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto start = Clock::now();
    while (Clock::now() - start < std::chrono::seconds(60)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (ready.empty() ? Clock::now() - start >= after : slurp(root_ / "stderr").find(ready) != std::string::npos)
        break;
    }
    if (!ready.empty()) std::this_thread::sleep_for(after);
    int status = 0;
    EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "isd " << args << " ended before the signal";
    const auto sent = Clock::now();
    ::kill(pid, SIGINT);
    ::waitpid(pid, &status, 0);
    stop_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
  }
  void expect_stops(const std::string& args, std::chrono::milliseconds after, const std::string& ready = "") const {
    const auto before = listing();
    double ms = 0;
    EXPECT_EQ(interrupt(args, after, ms, ready), 130) << args << "\n" << slurp(root_ / "stderr");
    EXPECT_LT(ms, 1000.0) << args;
    EXPECT_EQ(listing(), before) << args << ": files were added or removed";
  }

  fs::path root_, dir_;
};

// ---- 1. --out DIR never replaces what isd did not make ------------------------------------------

TEST_F(Files, ReproduceOutRefusesAFolderTheCurrentDirectoryAndAFile) {
  fs::create_directory(dir_ / "mine");
  put(dir_ / "mine" / "thesis.tex", "years of work");
  put(dir_ / "notes.txt", "notes");
  const auto before = listing();
  for (const char* out : {"mine", ".", "notes.txt", "mine/"}) {
    const Result r = isd(std::string("reproduce --quick --out ") + out);
    EXPECT_EQ(r.status, 2) << out << "\n" << r.err;
    EXPECT_NE(r.err.find("isd"), std::string::npos) << r.err;
  }
  EXPECT_EQ(listing(), before);
  EXPECT_EQ(slurp(dir_ / "mine" / "thesis.tex"), "years of work");
  EXPECT_EQ(slurp(dir_ / "notes.txt"), "notes");
}

TEST_F(Files, ReproduceOutReplacesItsOwnOutputAndAnEmptyDirectory) {
  fs::create_directory(dir_ / "empty");
  Result r = isd("reproduce --quick --out empty");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "empty" / ".isd-output"));
  EXPECT_TRUE(fs::exists(dir_ / "empty" / "report.html"));
  r = isd("reproduce --quick --out empty");  // isd's own: replaced
  EXPECT_EQ(r.status, 0) << r.err;
  std::set<std::string> top;
  for (const auto& e : fs::directory_iterator(dir_)) top.insert(e.path().filename().string());
  EXPECT_EQ(top, std::set<std::string>{"empty"});  // no temporaries or old copies beside it
}

// ---- 6. output temporaries never follow planted symlinks ----------------------------------------

TEST_F(Files, SimulateCsvDoesNotFollowASymlinkPlantedAtTheTemporaryName) {
  // Another user plants symlinks at the names older versions used (FILE.tmp.PID) and the victim's
  // file is overwritten through them. The child's PID is the one isd runs with (exec keeps it).
  put(root_ / "victim", "precious");
  const std::string cmd = command("simulate passive --duration 1 --csv out.csv");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string me = std::to_string(::getpid());
    for (const std::string& name : {"out.csv.tmp." + me, ".out.csv.tmp." + me})
      if (::symlink((root_ / "victim").c_str(), (dir_ / name).c_str()) != 0) ::_exit(126);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << slurp(root_ / "stderr");
  EXPECT_EQ(slurp(root_ / "victim"), "precious");
  EXPECT_FALSE(fs::is_symlink(dir_ / "out.csv"));
  EXPECT_EQ(slurp(dir_ / "out.csv").rfind("t,q,", 0), 0u);
}

TEST_F(Files, OutputFileRefusesToReplaceADirectoryOrASymlink) {
  fs::create_directory(dir_ / "d");
  put(root_ / "victim", "precious");
  fs::create_symlink(root_ / "victim", dir_ / "link.csv");
  EXPECT_EQ(isd("simulate passive --duration 1 --csv d").status, 2);
  EXPECT_EQ(isd("simulate passive --duration 1 --csv link.csv").status, 2);
  EXPECT_EQ(isd("optimize passive --variables k1,c --generations 1 --population 4 --output d").status, 2);
  EXPECT_TRUE(fs::is_directory(dir_ / "d"));
  EXPECT_EQ(slurp(root_ / "victim"), "precious");
}

// ---- 7. unbounded memory ------------------------------------------------------------------------

TEST_F(Files, RmsOfDevZeroIsRefusedNotReadUntilMemoryRunsOut) {
  // ulimit: older versions read /dev/zero until the limit and failed with bad_alloc (exit 1).
  // Under AddressSanitizer the binary reserves terabytes of shadow address space at start, which a
  // virtual-memory limit forbids: there the refusal alone is checked (timeout 120 still bounds it).
#if defined(__SANITIZE_ADDRESS__)
  const std::string limit;
#else
  const std::string limit = "ulimit -v 4000000; ";
#endif
  const Result r = isd("rms /dev/zero", limit);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
}

TEST_F(Files, NetworkFileOverSixteenMebibytesIsRefused) {
  {
    std::ofstream f(dir_ / "big.isd");
    f << "network big\n";
    const std::string comment = "# " + std::string(1000, 'x') + "\n";
    for (int i = 0; i < 17 * 1024; ++i) f << comment;
  }
  const Result r = isd("rms big.isd");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("16 MiB"), std::string::npos) << r.err;
}

TEST_F(Files, FreqAndSweepPointsAreCapped) {
  Result r = isd("freq passive --from 1 --to 10 --points 100001");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("at most 100000"), std::string::npos) << r.err;
  r = isd("sweep passive --points 2000000000");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(isd("freq passive --from 1 --to 10 --points 5 --json").status, 0);
}

TEST_F(Files, SimulateCsvToStdoutStreamsTheContractHeader) {
  const Result r = isd("simulate passive --duration 1 --csv -");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("t,q,", 0), 0u);
  EXPECT_TRUE(listing().empty());
}

// ---- 5. every design infeasible ----------------------------------------------------------------

TEST_F(Files, OptimizeWithEveryDesignInfeasibleSaysSoInsteadOfCrashing) {
  const std::string args =
      "optimize series_isd --method simulation --dt 0.01 --set k2=5e6 --generations 1 --population 6 "
      "--integrator rk4";
  for (const char* json : {"", " --json"}) {
    const Result r = isd(args + json);
    EXPECT_EQ(r.status, 1) << json << "\n" << r.err;
    EXPECT_NE(r.err.find("no admissible design was found"), std::string::npos) << r.err;
    // RK4 at dt = 0.01 s is unstable for the stiff tyre: every design is refused before it runs,
    // and the count names why (issue #13: the step-size refusal; auto would run CVODE, issue #21).
    EXPECT_NE(r.err.find("unsupported (step-too-large)"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// ---- 8, 9. Ctrl-C -------------------------------------------------------------------------------

TEST_F(Files, EverySubcommandStopsOnSigintWithinASecondAndLeavesNothingBehind) {
  put(dir_ / "out.csv", "previous");
  expect_stops("rms passive --method simulation --duration 50000", std::chrono::milliseconds(700));
  expect_stops("simulate passive --duration 50000 --csv out.csv", std::chrono::milliseconds(700));
  expect_stops("simulate passive --duration 50000 --decimate 10 --csv out.csv", std::chrono::milliseconds(1500));
  expect_stops("sweep passive --method simulation --duration 20000", std::chrono::milliseconds(700));
  expect_stops("freq passive --from 0.1 --to 20 --points 20000 --method sine-dwell", std::chrono::milliseconds(700));
  EXPECT_EQ(slurp(dir_ / "out.csv"), "previous");
}

TEST_F(Files, ReproduceStopsOnSigintAndKeepsThePreviousOutput) {
  fs::create_directory(dir_ / "out");
  put(dir_ / "out" / ".isd-output", "");
  put(dir_ / "out" / "report.html", "previous");
  expect_stops("reproduce --quick --out out", std::chrono::milliseconds(600));
  EXPECT_EQ(slurp(dir_ / "out" / "report.html"), "previous");
}

TEST_F(Files, OptimizeStopsOnSigintAndWritesTheBestDesignSoFar) {
  put(dir_ / "best.json", "previous");
  double ms = 0;
  EXPECT_EQ(interrupt("optimize parallel_isd --variables k1,b,c --generations 200000 --output best.json",
                      std::chrono::milliseconds(1500), ms),
            130);
  EXPECT_LT(ms, 1000.0);
  EXPECT_TRUE(json::parse(slurp(dir_ / "best.json"))["interrupted"].get<bool>());
  EXPECT_EQ(listing(), std::set<std::string>{"best.json"});
}

TEST_F(Files, OptimizeRefineStopsOnSigintInsideCeres) {
  double ms = 0;
  const int status = interrupt(
      "optimize parallel_isd --variables k1,b,c --generations 1 --population 4 --refine "
      "--method simulation --duration 200 --output best.json",
      std::chrono::milliseconds(500), ms, "refining from");
  EXPECT_EQ(status, 130) << slurp(root_ / "stderr");
  EXPECT_LT(ms, 1000.0);
  const json j = json::parse(slurp(dir_ / "best.json"));
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_EQ(j["best"].size(), 3u);
  EXPECT_EQ(listing(), std::set<std::string>{"best.json"});
}

TEST_F(Files, SecondSigintEndsAtOnce) {
  // The GA polls between generations; a second Ctrl-C does not wait for that.
  const std::string cmd = command(
      "optimize parallel_isd --variables k1,b,c --method simulation --duration 20000 --population 200 "
      "--generations 100 --output best.json");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Both signals inside the scoring of the initial population (200 simulations of 20 000 s: many
  // seconds), not before it or at a generation's end: a first Ctrl-C that reaches a poll before the
  // second one is sent stops the run gracefully, with the best design written. The problem block on
  // stderr is printed just before the GA starts.
  const auto start = Clock::now();
  while (slurp(root_ / "stderr").find("road ") == std::string::npos && Clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto sent = Clock::now();
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  EXPECT_LT(ms, 1000.0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_TRUE(listing().empty());
}

// Ctrl-C in a structure search keeps the ranking of the candidates that finished (#34): printed
// and said to be partial, exit 130; the candidate in work is not ranked half-optimised.
TEST_F(Files, CtrlCInEnumerateKeepsTheRankingSoFar) {
  const std::string cmd = command(
      "enumerate qc_slot --slot strut --max-elements 3 --f0 0 --starts 2 --population 40 --generations 40 --json");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first progress line ("isd: K/N candidates, …") comes once a candidate has finished.
  const auto start = Clock::now();
  while (slurp(root_ / "stderr").find(" candidates, ") == std::string::npos &&
         Clock::now() - start < std::chrono::seconds(90))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the search ended before the signal:\n" << slurp(root_ / "stderr");
  ::kill(pid, SIGINT);
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(root_ / "stderr");
  const std::string err = slurp(root_ / "stderr");
  EXPECT_NE(err.find("interrupted: the ranking holds the "), std::string::npos) << err;
  const json j = json::parse(slurp(root_ / "stdout"));
  EXPECT_TRUE(j.at("interrupted").get<bool>());
  const size_t finished = j.at("finished").get<size_t>();
  EXPECT_GE(finished, 1u);
  EXPECT_LT(finished, j.at("count").get<size_t>());
  ASSERT_EQ(j.at("candidates").size(), finished);
  // Ranked: feasible first, then by J.
  for (size_t i = 1; i < finished; ++i) {
    const json &before = j["candidates"][i - 1], &c = j["candidates"][i];
    if (before["feasible"].get<bool>() != c["feasible"].get<bool>()) {
      EXPECT_TRUE(before["feasible"].get<bool>());
    } else if (before["J"].is_number() && c["J"].is_number()) {
      EXPECT_LE(before["J"].get<double>(), c["J"].get<double>());
    }
  }
}

TEST_F(Files, SigtermRemovesTheCsvTemporary) {
  const std::string cmd = command("simulate passive --duration 50000 --csv out.csv");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_TRUE(listing().empty());
}

TEST_F(Files, StaleLeftoversOfDeadRunsAreRemovedAtStart) {
  long dead = 0;
  for (long p = 4000000; p > 1000 && dead == 0; --p)
    if (::kill(static_cast<pid_t>(p), 0) != 0 && errno == ESRCH) dead = p;
  const std::string d = std::to_string(dead);
  fs::create_directory(dir_ / (".reproduce-out.tmp-" + d));         // older versions' reproduce
  put(dir_ / (".out.csv.isd-tmp." + d + ".AbCdEf"), "half a CSV");  // this version's
  for (const auto& e : fs::directory_iterator(dir_))
    fs::last_write_time(e.path(), fs::last_write_time(e.path()) - std::chrono::hours(2));
  EXPECT_EQ(isd("simulate passive --duration 1 --csv out.csv").status, 0);
  EXPECT_EQ(listing(), std::set<std::string>{"out.csv"});
}

}  // namespace
