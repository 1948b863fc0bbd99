// The run-time loader: compile, cache reuse, corrupt-cache rebuild, concurrency, compiler errors.
#include "isd/codegen/emit.h"
#include "isd/codegen/loader.h"
#include "isd/generated/registry.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

namespace isd::codegen::detail {
extern const char* const kModelHeaderText;  // model.h as embedded in the loader
}

namespace isd::codegen::test {
namespace {

namespace fs = std::filesystem;

// A network no one ships, written by the test.
// One mass: its singularity reason prints the same in every run (synth prints det = m1*m2 for two
// masses in GiNaC's run-dependent order, which would change the hash between loads).
constexpr const char* kNetwork = R"(network jit_car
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

class Jit : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string t = (fs::temp_directory_path() / "isd-jit-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(t.data()), nullptr);
    root_ = t;
    net_ = (root_ / "jit_car.isd").string();
    std::ofstream(net_) << kNetwork;
    options_.cache_dir = (root_ / "cache").string();
    options_.on_compile = [this](const CompileEvent& e) {
      ++compiles_;
      EXPECT_EQ(e.model, "jit_car");
      EXPECT_GT(e.seconds, 0.0);
    };
  }
  void TearDown() override { fs::remove_all(root_); }

  std::vector<fs::path> objects() const {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(options_.cache_dir))
      if (e.path().extension() == ".so") out.push_back(e.path());
    return out;
  }

  fs::path root_;
  std::string net_;
  LoadOptions options_;
  std::atomic<int> compiles_{0};
};

void expect_usable(const isd::Model& m) {
  const isd::Prepared p = isd::prepare(m, m.defaults());
  std::vector<double> x(static_cast<size_t>(m.n_states()), 0.01), u{0.02, 0, 0}, f(x.size());
  m->rhs(p.cache.data(), x.data(), u.data(), f.data());
  for (double v : f) EXPECT_TRUE(std::isfinite(v));
}

TEST_F(Jit, CompilesOnceThenReusesTheCache) {
  {
    const LoadedNetwork a = load_network(net_, options_);
    EXPECT_EQ(a.origin, "compiled");
    EXPECT_EQ(compiles_, 1);
    expect_usable(a.model);
    EXPECT_EQ(a.model.name(), "jit_car");
  }
  const LoadedNetwork b = load_network(net_, options_);
  EXPECT_EQ(b.origin, "cache");
  EXPECT_EQ(compiles_, 1) << "the second load recompiled";
  expect_usable(b.model);
  EXPECT_EQ(objects().size(), 1u);
}

TEST_F(Jit, TruncatedCacheEntryIsRebuilt) {
  { load_network(net_, options_); }  // the handle is closed before the file is damaged
  ASSERT_EQ(objects().size(), 1u);
  fs::resize_file(objects()[0], 100);
  const LoadedNetwork again = load_network(net_, options_);
  EXPECT_EQ(again.origin, "compiled");
  EXPECT_EQ(compiles_, 2);
  expect_usable(again.model);
}

TEST_F(Jit, ObjectOfAnOlderModelAbiIsRefusedAndRebuilt) {
  // An object built for ABI 2 (its table says so, and its struct has no linear_p) must never be
  // used as an ABI 3 table, even under the file name the current loader looks for. Build such an
  // object from the current source with the table's version field set to 2, put it in the cache
  // slot, and load again: the loader refuses it and compiles afresh.
  fs::path so;
  EmittedCode code;
  {
    const LoadedNetwork first = load_network(net_, options_);
    ASSERT_EQ(objects().size(), 1u);
    so = objects()[0];
    EmitOptions eo;
    eo.shared_object_entry = true;
    code = emit_model(first.derived, eo);
  }
  const fs::path old_dir = root_ / "old";
  fs::create_directories(old_dir / "isd");
  std::ofstream(old_dir / "isd" / "model.h") << detail::kModelHeaderText;
  std::ofstream(old_dir / code.header_file) << code.header;
  std::string src = code.source;
  const std::string field = "    ISD_MODEL_ABI_VERSION,\n";
  ASSERT_NE(src.find(field), std::string::npos);
  src.replace(src.find(field), field.size(), "    2,  // an ABI 2 object\n");
  std::ofstream(old_dir / code.source_file) << src;
  const fs::path old_so = old_dir / "old.so";
  const std::string cmd = "c++ -std=c++17 -O0 -fPIC -shared -I" + old_dir.string() + " -o " + old_so.string() + " " +
                          (old_dir / code.source_file).string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  fs::copy_file(old_so, so, fs::copy_options::overwrite_existing);

  const LoadedNetwork again = load_network(net_, options_);
  EXPECT_EQ(again.origin, "compiled") << "an ABI 2 object was taken from the cache";
  EXPECT_EQ(compiles_, 2);
  EXPECT_EQ(again.model->abi_version, ISD_MODEL_ABI_VERSION);
  EXPECT_NE(again.model->linear_p, nullptr);
  expect_usable(again.model);
}

TEST_F(Jit, ConcurrentLoadsBothSucceed) {
  // Both threads race through compile → rename → dlopen on an empty cache. The emitted code is
  // made up front: the threads touch no GiNaC object (GiNaC is not thread-safe).
  EmittedCode code;
  {
    const LoadedNetwork probe = load_network(net_, [&] {
      LoadOptions o = options_;
      o.cache_dir = (root_ / "probe").string();
      o.on_compile = nullptr;
      return o;
    }());
    EmitOptions eo;
    eo.shared_object_entry = true;
    code = emit_model(probe.derived, eo);
  }
  std::vector<std::string> origin(2), error(2);
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i)
    threads.emplace_back([&, i] {
      try {
        std::string o;
        const isd::Model m = load_emitted(code, options_, &o);
        expect_usable(m);
        origin[static_cast<size_t>(i)] = o;
      } catch (const std::exception& e) {
        error[static_cast<size_t>(i)] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(error[static_cast<size_t>(i)], "");
    EXPECT_TRUE(origin[static_cast<size_t>(i)] == "compiled" || origin[static_cast<size_t>(i)] == "cache");
  }
  EXPECT_EQ(objects().size(), 1u);
  // No temporary build directory is left behind.
  for (const auto& e : fs::directory_iterator(options_.cache_dir)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n.rfind(".build-", 0) != 0 && n.rfind(".tmp-", 0) != 0) << e.path();
  }
}

TEST_F(Jit, MissingCompilerIsAClearError) {
  options_.compiler = "/nonexistent";
  try {
    load_network(net_, options_);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(objects().empty());
}

TEST_F(Jit, EnvironmentChoosesTheCompiler) {
  ::setenv("ISD_CXX", "/nonexistent", 1);
  EXPECT_THROW(load_network(net_, options_), std::runtime_error);
  ::unsetenv("ISD_CXX");
}

TEST_F(Jit, FailingCompilerReportsItsOutput) {
  const fs::path fake = root_ / "fake-cxx";
  std::ofstream(fake) << "#!/bin/sh\necho 'fake-cxx: error: this compiler only complains' >&2\nexit 3\n";
  fs::permissions(fake, fs::perms::owner_all);
  options_.compiler = fake.string();
  try {
    load_network(net_, options_);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fake.string()), std::string::npos) << what;
    EXPECT_NE(what.find("exit status 3"), std::string::npos) << what;
    EXPECT_NE(what.find("this compiler only complains"), std::string::npos) << what;
  }
}

// $ISD_MARCH chooses the run-time target: each target is its own cache entry, its table names it,
// and its batch kernel has that target's block width (one vector register of doubles), with every
// member's result that of the scalar kernel of the same object (targets this CPU cannot run are
// left out).
TEST_F(Jit, EachTargetHasItsOwnObjectAndBlockWidth) {
  struct Target {
    const char* march;
    const char* name;
    int lanes;
    bool runs;
  };
  __builtin_cpu_init();
  const Target targets[] = {{"x86-64", "sse2", 4, true},
                            {"x86-64-v3", "avx2", 4, __builtin_cpu_supports("avx2") != 0},
                            {"x86-64-v4", "avx512", 8, __builtin_cpu_supports("avx512f") != 0}};
  std::vector<double> first;  // member 0's sums on the first target
  int n_compiled = 0;
  for (const Target& t : targets) {
    SCOPED_TRACE(t.march);
    if (!t.runs) continue;  // loading it would fault on an instruction this CPU lacks
    ::setenv("ISD_MARCH", t.march, 1);
    const LoadedNetwork l = load_network(net_, options_);
    ::unsetenv("ISD_MARCH");
    ++n_compiled;
    EXPECT_EQ(l.origin, "compiled");
    const isd_model& m = l.model.raw();
    ASSERT_NE(m.target, nullptr);
    EXPECT_STREQ(m.target, t.name);
    EXPECT_EQ(m.batch_lanes, t.lanes);
    ASSERT_NE(m.simulate_road_batch, nullptr);
    const size_t cnt = 13, n = static_cast<size_t>(m.n_states), ny = static_cast<size_t>(m.n_outputs),
                 nc = static_cast<size_t>(m.n_cache);
    std::vector<double> w(3000);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> N(0.0, std::sqrt(1000.0));
    for (double& v : w) v = N(rng);
    std::vector<double> cache(nc * cnt), x(n * cnt, 0.0), sy(ny * cnt, 0.0), sy2(ny * cnt, 0.0);
    std::vector<std::vector<double>> caches;
    for (size_t i = 0; i < cnt; ++i) {
      std::vector<double> p = l.model.defaults();
      p[static_cast<size_t>(l.model.param_index("c"))] *= 0.6 + 0.05 * static_cast<double>(i);
      caches.push_back(isd::prepare(l.model, p).cache);
      for (size_t k = 0; k < nc; ++k) cache[k * cnt + i] = caches.back()[k];
    }
    std::vector<unsigned char> alive(cnt, 1);
    std::vector<size_t> fail(cnt, 0);
    double q = 0.01;
    ASSERT_EQ(m.simulate_road_batch(cnt, cache.data(), x.data(), &q, w.data(), w.size(), 1e-3, 0.06, 0.05, 1e6,
                                    alive.data(), fail.data(), sy.data(), sy2.data()),
              w.size());
    for (size_t i = 0; i < cnt; ++i) {
      std::vector<double> z(n + 1, 0.0), s1(ny, 0.0), s2(ny, 0.0);
      z[n] = 0.01;
      ASSERT_EQ(
          m.simulate_road(caches[i].data(), z.data(), w.data(), w.size(), 1e-3, 0.06, 0.05, 1e6, s1.data(), s2.data()),
          w.size());
      EXPECT_EQ(alive[i], 1);
      for (size_t o = 0; o < ny; ++o)  // rounding only: FMA contraction may differ between the kernels
        EXPECT_NEAR(sy2[o * cnt + i], s2[o], 1e-12 * std::fabs(s2[o])) << "member " << i << " output " << o;
    }
    // The targets differ in rounding only.
    if (first.empty())
      for (size_t o = 0; o < ny; ++o) first.push_back(sy2[o * cnt]);
    else
      for (size_t o = 0; o < ny; ++o) EXPECT_NEAR(sy2[o * cnt], first[o], 1e-9 * std::fabs(first[o]));
  }
  EXPECT_EQ(objects().size(), static_cast<size_t>(n_compiled)) << "one cache entry a target";
  EXPECT_EQ(compiles_, n_compiled);
}

TEST_F(Jit, MarchThatIsNotACpuNameIsRefused) {
  ::setenv("ISD_MARCH", "native -fplugin=/tmp/x.so", 1);
  try {
    load_network(net_, options_);
    ::unsetenv("ISD_MARCH");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    ::unsetenv("ISD_MARCH");
    EXPECT_NE(std::string(e.what()).find("ISD_MARCH"), std::string::npos) << e.what();
  }
  EXPECT_EQ(compiles_, 0);
}

TEST_F(Jit, ShippedNetworkIsBuiltInUnlessDisabled) {
  ASSERT_NE(isd_generated_model("passive"), nullptr)
      << "generated/ has no built-in passive (run the regenerate target)";
  EXPECT_EQ(load_network("passive", options_).origin, "built-in");
  LoadOptions forced = options_;
  forced.no_builtin = true;
  // The fixture's callback expects jit_car; this compile is of passive.
  forced.on_compile = [](const CompileEvent& e) { EXPECT_EQ(e.model, "passive"); };
  EXPECT_EQ(load_network("passive", forced).origin, "compiled");
}

TEST(Resolve, UnknownNameListsThePlacesSearched) {
  try {
    resolve_network("no_such_network_here");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_network_here.isd"), std::string::npos);
  }
  EXPECT_NE(resolve_network("series_isd").find("series_isd.isd"), std::string::npos);
}

}  // namespace
}  // namespace isd::codegen::test
