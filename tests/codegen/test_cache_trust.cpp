// The model cache's trust rules (docs/codegen.md, "Trusting the cache"), one regression test per rule
// of issue #12 items 3 and 4 and the cache parts of items 9 and 10. Each bad cache entry must end in
// a rebuild with a warning and the genuine results, never in loading the bad object: the planted
// objects carry a constructor that leaves a marker file, which would prove that they were dlopen()ed.
#include "isd/codegen/emit.h"
#include "isd/codegen/loader.h"
#include "isd/model.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace isd::codegen::detail {
extern const char* const kModelHeaderText;  // model.h as embedded in the loader
std::string sha256_hex(std::string_view bytes);
}  // namespace isd::codegen::detail

namespace isd::codegen::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kNetwork = R"(network trust_car
param m  = 300
param k  = 16000 [0, 30000]
param c  = 1400 [0, 3000]
mass body sprung m
spring suspension sprung road F = k*x + 2000*x^3
damper damper     sprung road c = c
road road
output BA  = acc(sprung)
output DEF = disp(sprung)
)";

// Appended to the genuine source, this makes the "forged" object: the same table (name, hash, ABI),
// so the old loader took it for a cache hit, plus code that runs as soon as it is loaded.
constexpr const char* kPlantedConstructor = R"(
#include <cstdio>
#include <cstdlib>
__attribute__((constructor)) static void isd_test_planted() {
  if (const char* p = std::getenv("ISD_TEST_MARKER"))
    if (std::FILE* f = std::fopen(p, "w")) std::fclose(f);
}
)";

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_bytes(const fs::path& p, const std::string& bytes,
                 fs::perms mode = fs::perms::owner_read | fs::perms::owner_write) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  fs::permissions(p, mode);
}

void write_script(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  fs::permissions(p, fs::perms::owner_all);
}

std::vector<double> rhs_at_defaults(const isd::Model& m) {
  const isd::Prepared p = isd::prepare(m, m.defaults());
  std::vector<double> x(static_cast<size_t>(m.n_states()), 0.01), u{0.02, 0.1, -0.3}, f(x.size());
  m->rhs(p.cache.data(), x.data(), u.data(), f.data());
  return f;
}

// Runs `body` in a forked child (which exits 0 on success) and fails when it fails or outlives
// `timeout_s` (a hang, e.g. on a FIFO); the child is then killed.
void expect_child_succeeds(const std::function<bool()>& body, int timeout_s, const char* what) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    bool ok = false;
    try {
      ok = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
    }
    ::_exit(ok ? 0 : 1);
  }
  int status = 0;
  for (int i = 0; i < timeout_s * 10; ++i) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << what << ": child status " << status;
      return;
    }
    ::usleep(100000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  ADD_FAILURE() << what << ": still running after " << timeout_s << " s (hung)";
}

// Built once: the emitted code, the genuine object with its cache file name, the forged object.
struct Shared {
  fs::path dir;
  EmittedCode code;
  std::string stem;     // NAME-KEY, as the loader names the default compiler's object
  std::string genuine;  // bytes of the genuine object
  std::string forged;   // bytes of the object with the planted constructor (see forged())
  std::vector<double> f_ref;
};
Shared* S = nullptr;

class CacheTrust : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    S = new Shared;
    std::string t = (fs::temp_directory_path() / "isd-trust-suite-XXXXXX").string();
    ASSERT_NE(::mkdtemp(t.data()), nullptr);
    S->dir = t;
    std::ofstream(S->dir / "trust_car.isd") << kNetwork;
    LoadOptions lo;
    lo.cache_dir = (S->dir / "cache").string();
    const LoadedNetwork first = load_network((S->dir / "trust_car.isd").string(), lo);
    ASSERT_EQ(first.origin, "compiled");
    S->f_ref = rhs_at_defaults(first.model);
    EmitOptions eo;
    eo.shared_object_entry = true;
    S->code = emit_model(first.derived, eo);
    for (const auto& e : fs::directory_iterator(lo.cache_dir))
      if (e.path().extension() == ".so") {
        S->stem = e.path().stem().string();
        S->genuine = read_bytes(e.path());
      }
    ASSERT_FALSE(S->stem.empty());
  }
  // The forged object, compiled on first use (only the tests that plant it pay for it; ctest runs
  // each test in its own process).
  static const std::string& forged() {
    if (S->forged.empty()) {
      const fs::path f = S->dir / "forged";
      fs::create_directories(f / "isd");
      std::ofstream(f / "isd" / "model.h") << detail::kModelHeaderText;
      std::ofstream(f / S->code.header_file) << S->code.header;
      std::ofstream(f / S->code.source_file) << S->code.source << kPlantedConstructor;
      const std::string cmd = "c++ -std=c++17 -O0 -fPIC -shared -I" + f.string() + " -o " + (f / "forged.so").string() +
                              " " + (f / S->code.source_file).string() + " 2>&1";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot build the forged object: " + cmd);
      S->forged = read_bytes(f / "forged.so");
    }
    return S->forged;
  }
  static void TearDownTestSuite() {
    fs::remove_all(S->dir);
    delete S;
  }

  void SetUp() override {
    ASSERT_FALSE(S->stem.empty());
    std::string t = (fs::temp_directory_path() / "isd-trust-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(t.data()), nullptr);
    root_ = t;
    cache_ = root_ / "cache";
    marker_ = root_ / "planted-constructor-ran";
    ::setenv("ISD_TEST_MARKER", marker_.c_str(), 1);
    options_.cache_dir = cache_.string();
    options_.on_compile = [this](const CompileEvent&) { ++compiles_; };
  }
  void TearDown() override {
    ::unsetenv("ISD_TEST_MARKER");
    fs::remove_all(root_);
  }

  fs::path so() const { return cache_ / (S->stem + ".so"); }
  fs::path sum() const { return cache_ / (S->stem + ".so.sha256"); }

  // A private cache holding the genuine object and its digest, as a previous run leaves it.
  void seed_cache() {
    fs::create_directories(cache_);
    fs::permissions(cache_, fs::perms::owner_all);
    write_bytes(so(), S->genuine);
    write_bytes(sum(), detail::sha256_hex(S->genuine) + "  " + so().filename().string() + "\n");
  }
  // The forged object in the slot; with its own correct digest beside it when `matching_digest`.
  void plant_forged(bool matching_digest) {
    write_bytes(so(), forged());
    if (matching_digest) write_bytes(sum(), detail::sha256_hex(forged()) + "  " + so().filename().string() + "\n");
  }

  // Loads and checks the outcome every rule demands: a rebuild, a warning naming `reason` on
  // stderr, the genuine results, and the planted code never run.
  void expect_rebuilt_with_warning(const std::string& reason) {
    const int before = compiles_;
    ::testing::internal::CaptureStderr();
    std::string origin;
    isd::Model m;
    try {
      m = load_emitted(S->code, options_, &origin);
    } catch (...) {
      ::testing::internal::GetCapturedStderr();
      throw;
    }
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(origin, "compiled");
    EXPECT_EQ(compiles_, before + 1);
    EXPECT_NE(err.find("isd: warning:"), std::string::npos) << err;
    EXPECT_NE(err.find(reason), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(marker_)) << "the planted object was loaded (its constructor ran)";
    const std::vector<double> f = rhs_at_defaults(m);
    ASSERT_EQ(f.size(), S->f_ref.size());
    for (size_t i = 0; i < f.size(); ++i) EXPECT_DOUBLE_EQ(f[i], S->f_ref[i]) << i;
  }

  fs::path root_, cache_, marker_;
  LoadOptions options_;
  std::atomic<int> compiles_{0};
};

TEST_F(CacheTrust, SeededCacheIsAHitWithoutWarning) {
  // The baseline the other tests perturb: the genuine object and its digest are reused silently.
  seed_cache();
  ::testing::internal::CaptureStderr();
  std::string origin;
  const isd::Model m = load_emitted(S->code, options_, &origin);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(origin, "cache");
  EXPECT_EQ(compiles_, 0);
  EXPECT_EQ(rhs_at_defaults(m), S->f_ref);
}

TEST_F(CacheTrust, ObjectOwnedByAnotherUserIsNeverLoaded) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to chown a file to another user";
  seed_cache();
  plant_forged(true);  // a planter writes a matching digest too: only the owner gives it away
  ASSERT_EQ(::chown(so().c_str(), 65534, 65534), 0);
  ASSERT_EQ(::chown(sum().c_str(), 65534, 65534), 0);
  expect_rebuilt_with_warning("owned by uid 65534");
  struct stat st {};
  ASSERT_EQ(::stat(so().c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, ::geteuid()) << "the foreign object was not replaced";
}

TEST_F(CacheTrust, ObjectWritableByGroupOrOthersIsNeverLoaded) {
  for (const fs::perms extra : {fs::perms::group_write, fs::perms::others_write}) {
    seed_cache();
    plant_forged(true);
    fs::permissions(so(), extra, fs::perm_options::add);
    expect_rebuilt_with_warning("writable by group or others");
  }
}

TEST_F(CacheTrust, ForgedObjectWithTheExpectedNameIsNeverLoaded) {
  seed_cache();
  plant_forged(false);  // the recorded digest is the genuine one's
  expect_rebuilt_with_warning("SHA-256 does not match");
  seed_cache();
  plant_forged(false);
  fs::remove(sum());  // no digest at all
  expect_rebuilt_with_warning("digest file");
}

TEST_F(CacheTrust, TruncatedObjectIsRebuiltNotLoaded) {
  // Cut in the middle, the headers are intact and the old loader mapped pages past the end of the
  // file (SIGBUS on first touch, on every run).
  seed_cache();
  fs::resize_file(so(), S->genuine.size() / 2);
  expect_rebuilt_with_warning("SHA-256 does not match");
  EXPECT_EQ(fs::file_size(so()), S->genuine.size());
}

TEST_F(CacheTrust, FifoInPlaceOfTheObjectDoesNotHang) {
  seed_cache();
  fs::remove(so());
  ASSERT_EQ(::mkfifo(so().c_str(), 0600), 0);
  expect_child_succeeds(
      [&] {
        std::string warning, origin;
        options_.on_warning = [&](const std::string& w) { warning = w; };
        const isd::Model m = load_emitted(S->code, options_, &origin);
        return origin == "compiled" && warning.find("a FIFO") != std::string::npos && rhs_at_defaults(m) == S->f_ref &&
               fs::is_regular_file(so());
      },
      120, "load with a FIFO in the cache slot");
}

TEST_F(CacheTrust, ObjectBuiltForAnotherCpuIsNotReused) {
#if !defined(__x86_64__)
  GTEST_SKIP() << "simulates another CPU with -march=x86-64";
#else
  // The same compiler command on a CPU with fewer extensions: the wrapper makes -march=native
  // resolve to the x86-64 baseline. Its object must not be taken for this CPU's.
  const fs::path cxx = root_ / "cxx";
  write_script(cxx, "#!/bin/sh\nexec c++ \"$@\" $ISD_TEST_MARCH\n");
  options_.compiler = cxx.string();
  // The identity probe is kept under the compiler's fingerprint and this CPU's /proc/cpuinfo flags
  // (compiler.h), which a real other CPU changes. The simulation changes only what the wrapper
  // prints, so it changes the wrapper's file times too: on each side, a fingerprint of its own.
  fs::last_write_time(cxx, fs::last_write_time(cxx) - std::chrono::hours(1));
  expect_child_succeeds(
      [&] {
        ::setenv("ISD_TEST_MARCH", "-march=x86-64", 1);
        std::string origin;
        load_emitted(S->code, options_, &origin);
        return origin == "compiled";
      },
      300, "compile on the 'other CPU'");
  ::unsetenv("ISD_TEST_MARCH");
  fs::last_write_time(cxx, fs::last_write_time(cxx) + std::chrono::hours(2));
  std::string origin;
  const isd::Model m = load_emitted(S->code, options_, &origin);
  EXPECT_EQ(origin, "compiled") << "the other CPU's object was reused";
  EXPECT_EQ(compiles_, 1);
  EXPECT_EQ(rhs_at_defaults(m), S->f_ref);
  int objects = 0;
  for (const auto& e : fs::directory_iterator(cache_)) objects += e.path().extension() == ".so";
  EXPECT_EQ(objects, 2);
#endif
}

TEST_F(CacheTrust, CacheDirectoryWritableByOthersIsNotUsed) {
  // Everything in it passes the file checks (ours, 0600, matching digest), but anyone could have
  // put it there: nothing is read from the directory and nothing is written into it.
  seed_cache();
  plant_forged(true);
  fs::permissions(cache_, fs::perms::others_write | fs::perms::others_exec, fs::perm_options::add);
  expect_rebuilt_with_warning("is not private: it is writable by group or others");
  EXPECT_EQ(read_bytes(so()), forged());
  if (::geteuid() == 0) {
    fs::permissions(cache_, fs::perms::owner_all, fs::perm_options::replace);
    ASSERT_EQ(::chown(cache_.c_str(), 65534, 65534), 0);
    expect_rebuilt_with_warning("is not private: it is owned by uid 65534");
  }
  for (const auto& e : fs::directory_iterator(cache_))
    EXPECT_TRUE(e.path() == so() || e.path() == sum()) << "written into an untrusted cache: " << e.path();
}

TEST_F(CacheTrust, UmaskZeroStillGivesPrivateFiles) {
  const mode_t old = ::umask(0);
  options_.cache_dir = (root_ / "xdg" / "isd").string();  // created by the loader, parents included
  std::string origin;
  EXPECT_NO_THROW(load_emitted(S->code, options_, &origin));
  ::umask(old);
  EXPECT_EQ(origin, "compiled");
  auto mode = [](const fs::path& p) {
    struct stat st {};
    EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
    return st.st_mode & 07777;
  };
  EXPECT_EQ(mode(root_ / "xdg"), 0700u);
  EXPECT_EQ(mode(options_.cache_dir), 0700u);
  int files = 0;
  for (const auto& e : fs::directory_iterator(options_.cache_dir)) {
    EXPECT_EQ(mode(e.path()), 0600u) << e.path();
    ++files;
  }
  EXPECT_EQ(files, 3) << "object, digest, lock";
}

TEST_F(CacheTrust, ConcurrentFirstLoadsCompileOnce) {
  std::vector<std::string> origin(2), error(2);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < 2; ++i)
    threads.emplace_back([&, i] {
      try {
        const isd::Model m = load_emitted(S->code, options_, &origin[i]);
        if (rhs_at_defaults(m) != S->f_ref) error[i] = "wrong results";
      } catch (const std::exception& e) {
        error[i] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(error[0] + error[1], "");
  EXPECT_EQ(compiles_, 1) << "both loads ran the compiler";
  EXPECT_TRUE((origin[0] == "compiled" && origin[1] == "cache") || (origin[0] == "cache" && origin[1] == "compiled"))
      << origin[0] << " " << origin[1];
}

TEST_F(CacheTrust, SigtermDuringCompileLeavesNoBuildDirectory) {
  const fs::path cxx = root_ / "slow-cxx";  // answers the identity probe, then hangs in the "compile"
  write_script(cxx, "#!/bin/sh\ncase \"$*\" in *-dM*) exec c++ \"$@\";; esac\nexec sleep 60\n");
  options_.compiler = cxx.string();
  fs::create_directories(cache_);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      load_emitted(S->code, options_);
    } catch (...) {
    }
    ::_exit(3);
  }
  auto build_dirs = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(cache_)) n += e.path().filename().string().rfind(".build-", 0) == 0;
    return n;
  };
  for (int i = 0; i < 600 && build_dirs() == 0; ++i) ::usleep(100000);
  ASSERT_EQ(build_dirs(), 1) << "the compile never started";
  ::usleep(300000);  // let the compiler start
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_EQ(build_dirs(), 0) << "SIGTERM left the build directory in the cache";
}

TEST_F(CacheTrust, StaleBuildLeftoversAreRemovedAtStart) {
  seed_cache();
  const auto two_hours_ago = fs::file_time_type::clock::now() - std::chrono::hours(2);
  fs::create_directories(cache_ / ".build-trust_car-OLD123" / "isd");
  std::ofstream(cache_ / ".build-trust_car-OLD123" / "trust_car.cpp") << "x";
  fs::last_write_time(cache_ / ".build-trust_car-OLD123", two_hours_ago);
  std::ofstream(cache_ / ".tmp-trust_car.so-OLD456") << "x";
  fs::last_write_time(cache_ / ".tmp-trust_car.so-OLD456", two_hours_ago);
  fs::create_directories(cache_ / ".build-trust_car-NEW789");  // maybe another run's compile, now
  std::string origin;
  load_emitted(S->code, options_, &origin);
  EXPECT_EQ(origin, "cache");
  EXPECT_FALSE(fs::exists(cache_ / ".build-trust_car-OLD123"));
  EXPECT_FALSE(fs::exists(cache_ / ".tmp-trust_car.so-OLD456"));
  EXPECT_TRUE(fs::exists(cache_ / ".build-trust_car-NEW789"));
}

TEST_F(CacheTrust, CompilerDiagnosticsSurviveAFullDisk) {
  // A file-size limit stands in for a disk that fills while the compiler writes its diagnostics:
  // they used to go to a log file in the cache, and the message that mattered came last.
  const fs::path cxx = root_ / "noisy-cxx";
  write_script(cxx,
               "#!/bin/sh\ncase \"$*\" in *-dM*) exec c++ \"$@\";; esac\n"
               "i=0; while [ $i -lt 3000 ]; do echo \"noisy-cxx: note: line $i of a long template backtrace\"; "
               "i=$((i+1)); done >&2\necho 'noisy-cxx: error: the reason that matters' >&2\nexit 1\n");
  options_.compiler = cxx.string();
  ASSERT_LT(S->code.source.size(), 60000u) << "the source itself would hit the limit";
  expect_child_succeeds(
      [&] {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit lim{64 * 1024, 64 * 1024};
        ::setrlimit(RLIMIT_FSIZE, &lim);
        try {
          load_emitted(S->code, options_);
        } catch (const std::runtime_error& e) {
          const std::string what = e.what();
          const bool ok = what.find("the reason that matters") != std::string::npos;
          if (!ok)
            std::fprintf(stderr, "message ends: %s\n", what.substr(what.size() > 300 ? what.size() - 300 : 0).c_str());
          return ok;
        }
        return false;
      },
      120, "compile on a full disk");
}

TEST_F(CacheTrust, CompilerCommandWithArgumentsIsSplitOnBlanks) {
  // As ISD_CXX="ccache g++" (ccache itself may not be installed where the tests run).
  const fs::path launcher = root_ / "launcher";
  write_script(launcher, "#!/bin/sh\nexec \"$@\"\n");
  const std::string command = launcher.string() + "  c++";
  ::setenv("ISD_CXX", command.c_str(), 1);
  std::string seen;
  options_.on_compile = [&](const CompileEvent& e) { seen = e.compiler; };
  std::string origin;
  isd::Model m;
  EXPECT_NO_THROW(m = load_emitted(S->code, options_, &origin));
  ::unsetenv("ISD_CXX");
  EXPECT_EQ(origin, "compiled");
  EXPECT_EQ(seen, command);
  if (m.valid()) {
    EXPECT_EQ(rhs_at_defaults(m), S->f_ref);
  }
}

// ---- the run-time compiler (issue 28 item 5): found on trusted ground only --------------------------

// A folder someone else could write, holding a `c++` that leaves a marker and then compiles: were it
// ever run (for the identity probe or the compile), the marker would be there.
struct PlantedCompiler {
  fs::path dir, marker;
  PlantedCompiler(const fs::path& root, mode_t mode) : dir(root / "open"), marker(root / "planted-compiler-ran") {
    fs::create_directories(dir);
    std::ofstream(dir / "c++") << "#!/bin/sh\ntouch '" << marker.string() << "'\nexec /usr/bin/c++ \"$@\"\n";
    ::chmod((dir / "c++").c_str(), 0755);
    ::chmod(dir.c_str(), mode);
    if (::geteuid() == 0) {  // as the attacker: another account owns the folder and the program
      EXPECT_EQ(::chown(dir.c_str(), 65534, 65534), 0);
      EXPECT_EQ(::chown((dir / "c++").c_str(), 65534, 65534), 0);
    }
  }
};

/// Sets PATH (and unsets ISD_CXX) for one scope.
struct ScopedPath {
  std::string old;
  explicit ScopedPath(const std::string& path) {
    const char* p = std::getenv("PATH");
    old = p ? p : "";
    ::setenv("PATH", path.c_str(), 1);
    ::unsetenv("ISD_CXX");
  }
  ~ScopedPath() { ::setenv("PATH", old.c_str(), 1); }
};

std::string current_path_env() {
  const char* p = std::getenv("PATH");
  return p ? p : "/usr/bin:/bin";
}

TEST_F(CacheTrust, CompilerPlantedFirstOnPathIsNeverRun) {
  if (!fs::exists("/usr/bin/c++")) GTEST_SKIP() << "needs /usr/bin/c++";
  const PlantedCompiler planted(root_, 0777);
  const ScopedPath path(planted.dir.string() + ":" + current_path_env());
  try {
    load_emitted(S->code, options_);
    FAIL() << "the planted compiler was accepted";
  } catch (const std::runtime_error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("refusing to run the C++ compiler 'c++' (" + (planted.dir / "c++").string() + ")"),
              std::string::npos)
        << w;
    EXPECT_NE(w.find(::geteuid() == 0 ? "owned by uid 65534" : "writable by group or others"), std::string::npos) << w;
  }
  EXPECT_FALSE(fs::exists(planted.marker)) << "the planted compiler ran";
  EXPECT_EQ(compiles_, 0);
}

TEST_F(CacheTrust, EmptyOrDotPathEntryIsNotTheWorkingDirectory) {
  if (!fs::exists("/usr/bin/c++")) GTEST_SKIP() << "needs /usr/bin/c++";
  const PlantedCompiler planted(root_, 0777);
  const fs::path cwd = fs::current_path();
  for (const std::string& entry : {std::string(""), std::string("."), std::string("open")}) {
    fs::remove_all(cache_);
    fs::current_path(entry == "open" ? root_ : planted.dir);
    const ScopedPath path(entry + ":/usr/bin:/bin");
    std::string origin;
    isd::Model m;
    EXPECT_NO_THROW(m = load_emitted(S->code, options_, &origin)) << "PATH entry '" << entry << "'";
    fs::current_path(cwd);
    EXPECT_EQ(origin, "compiled");
    if (m.valid()) {
      EXPECT_EQ(rhs_at_defaults(m), S->f_ref);
    }
    EXPECT_FALSE(fs::exists(planted.marker)) << "PATH entry '" << entry << "' ran the working directory's c++";
  }
}

TEST_F(CacheTrust, CompilerReachedThroughALinkIntoAnOpenFolderIsRefused) {
  if (!fs::exists("/usr/bin/c++")) GTEST_SKIP() << "needs /usr/bin/c++";
  const PlantedCompiler planted(root_, 0777);
  fs::create_directories(root_ / "bin");
  fs::create_symlink(planted.dir / "c++", root_ / "bin" / "c++");
  options_.compiler = (root_ / "bin" / "c++").string();
  try {
    load_emitted(S->code, options_);
    FAIL() << "a link into an open folder was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(planted.dir.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(planted.marker));
  // The same link into a folder only this user can write is run.
  ::chmod(planted.dir.c_str(), 0755);
  if (::geteuid() == 0) {
    ASSERT_EQ(::chown(planted.dir.c_str(), 0, 0), 0);
    ASSERT_EQ(::chown((planted.dir / "c++").c_str(), 0, 0), 0);
  }
  std::string origin;
  EXPECT_NO_THROW(load_emitted(S->code, options_, &origin));
  EXPECT_EQ(origin, "compiled");
  EXPECT_TRUE(fs::exists(planted.marker));
}

TEST_F(CacheTrust, CompilerProbeIsKeptUnderTheCompilersIdentity) {
  // A wrapper that counts its runs: the first process probes and compiles (2 runs); a second one
  // finds both the probe and the object in the cache and runs nothing.
  const fs::path counter = root_ / "runs";
  const fs::path cxx = root_ / "counting-c++";
  write_script(cxx, "#!/bin/sh\necho run >> '" + counter.string() + "'\nexec c++ \"$@\"\n");
  options_.compiler = cxx.string();
  auto load = [&] {
    std::string origin;
    load_emitted(S->code, options_, &origin);
    return origin == "compiled" || origin == "cache";
  };
  expect_child_succeeds(load, 300, "first load");
  auto runs = [&] {
    std::ifstream in(counter);
    std::string l;
    int n = 0;
    while (std::getline(in, l)) ++n;
    return n;
  };
  EXPECT_EQ(runs(), 2);
  bool kept = false;
  for (const auto& e : fs::directory_iterator(cache_))
    kept = kept || e.path().filename().string().rfind("compiler-", 0) == 0;
  EXPECT_TRUE(kept);
  expect_child_succeeds(load, 300, "second load");
  EXPECT_EQ(runs(), 2) << "the second process ran the compiler";
  // A changed compiler (another mtime and size) is another identity: probed again.
  write_script(cxx, "#!/bin/sh\n# changed\necho run >> '" + counter.string() + "'\nexec c++ \"$@\"\n");
  expect_child_succeeds(load, 300, "load after the compiler changed");
  EXPECT_GE(runs(), 3);
}

}  // namespace
}  // namespace isd::codegen::test
