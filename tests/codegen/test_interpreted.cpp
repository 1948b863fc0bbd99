// Linear answers without a compiler: synth::Tape against closed forms, and the interpreted model
// table (isd/codegen/interpreted.h) against GiNaC's own evaluation of every shipped network and
// example, against the built-in generated tables, and through the loader with a compiler that
// cannot run. (Against a run-time compiled table for every network: test_interpreted_compiled.)
#include "check.h"
#include "interpreted_check.h"
#include "isd/codegen/interpreted.h"
#include "isd/codegen/loader.h"
#include "isd/generated/registry.h"
#include "isd/synth/tape.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen::test {
namespace {

using GiNaC::ex;
using GiNaC::symbol;
namespace fs = std::filesystem;

// ---- the tape ----

TEST(Tape, ValuesAndDerivativesMatchTheClosedForms) {
  const symbol a("a"), b("b"), c("c");
  const std::vector<ex> exprs{pow(a - b, 3) / c + GiNaC::tanh(a) * sqrt(c),
                              GiNaC::exp(-a * b) - GiNaC::log(c) + GiNaC::atan(b) / (1 + pow(a, 2)), ex(0),
                              pow(c, ex(3) / 2) + pow(a, -2), GiNaC::abs(b - a) + GiNaC::sin(a) * GiNaC::cos(c)};
  const synth::Tape t(exprs, {a, b, c});
  ASSERT_EQ(t.n_outputs(), exprs.size());
  EXPECT_TRUE(t.output_is_zero(2));
  EXPECT_FALSE(t.output_is_zero(0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.3, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double va = U(rng), vb = U(rng), vc = U(rng);
    const double v[3] = {va, vb, vc};
    double out[5], dout[15];
    std::vector<double> work(t.work_size() * 4);
    t.eval(v, out, work.data());
    const double want[5] = {std::pow(va - vb, 3) / vc + std::tanh(va) * std::sqrt(vc),
                            std::exp(-va * vb) - std::log(vc) + std::atan(vb) / (1 + va * va), 0.0,
                            std::pow(vc, 1.5) + 1 / (va * va), std::fabs(vb - va) + std::sin(va) * std::cos(vc)};
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(out[i], want[i], 1e-14 * std::max(1.0, std::fabs(want[i]))) << i;
    const int wrt[3] = {0, 1, 2};
    double out2[5];
    t.eval_derivatives(v, wrt, 3, out2, dout, work.data());
    for (int i = 0; i < 5; ++i) EXPECT_EQ(out2[i], out[i]) << i;  // the same arithmetic for the values
    const double th = std::tanh(va), s = va - vb, sg = (vb - va) > 0 ? 1.0 : -1.0;
    const double dwant[15] = {3 * s * s / vc + (1 - th * th) * std::sqrt(vc), -3 * s * s / vc,
                              -s * s * s / (vc * vc) + th / (2 * std::sqrt(vc)),
                              // exp(−ab) − log c + atan(b)/(1 + a²)
                              -vb * std::exp(-va * vb) - std::atan(vb) * 2 * va / std::pow(1 + va * va, 2),
                              -va * std::exp(-va * vb) + 1 / ((1 + vb * vb) * (1 + va * va)), -1 / vc,
                              // 0
                              0, 0, 0,
                              // c^(3/2) + a^−2
                              -2 / (va * va * va), 0, 1.5 * std::sqrt(vc),
                              // |b − a| + sin a cos c
                              -sg + std::cos(va) * std::cos(vc), sg, -std::sin(va) * std::sin(vc)};
    for (int i = 0; i < 15; ++i)
      EXPECT_NEAR(dout[i], dwant[i], 1e-13 * std::max(1.0, std::fabs(dwant[i]))) << "derivative " << i;
  }
}

TEST(Tape, NonSmoothFunctionsFollowGinacsDerivatives) {
  // max(a, b), min(a, b), sign(a) through the network language's functions (synth/src/nonsmooth.h):
  // a force law `F = max(k*x, 0)` derives to isd_max; the tape's derivative is GiNaC's
  // (1 + sign(a − b))/2, i.e. 1/2 exactly at the tie.
  const std::string text =
      "network kink\nparam m = 2\nparam k = 3\nmass body top m\n"
      "spring s top road F = max(k*x, 0) + min(x, 0) + abs(x)\nroad road\noutput F = force(s)\n";
  const synth::DerivedModel dm = synth::derive(synth::parse_network(text, "kink.isd"));
  ASSERT_TRUE(dm.nonsmooth);
  std::vector<symbol> vars(dm.params.begin(), dm.params.end());
  vars.insert(vars.end(), dm.states.begin(), dm.states.end());
  vars.insert(vars.end(), dm.inputs.begin(), dm.inputs.end());
  const synth::Tape t(dm.outputs, vars);
  const size_t nv = vars.size();
  const int wrt_x = static_cast<int>(dm.params.size());  // the first state: the displacement
  ASSERT_EQ(dm.state_names[0].rfind("x_", 0), 0u) << dm.state_names[0];
  for (const double x : {0.2, -0.2}) {
    std::vector<double> v(nv, 0.0), work(t.work_size() * 2);
    v[0] = 2, v[1] = 3, v[static_cast<size_t>(wrt_x)] = x;
    double out, d;
    t.eval_derivatives(v.data(), &wrt_x, 1, &out, &d, work.data());
    // F(x) with the road at 0: x > 0: kx + 0 + x; x < 0: 0 + x − x = 0.
    EXPECT_DOUBLE_EQ(out, x > 0 ? 3 * x + x : 0.0) << x;
    EXPECT_DOUBLE_EQ(d, x > 0 ? 4.0 : 0.0) << x;
  }
}

TEST(Tape, OrientedSumsShareOneInstructionAndNegateExactly) {
  const symbol a("a"), b("b"), c("c");
  // (a − b)·c and (b − a)·c: whichever sign GiNaC leaves on each sum (it depends on symbol serial
  // numbers), the tape orients both, so the second is the first's sum again and the results are
  // exact negatives.
  const ex e1 = (a - b) * c, e2 = (b - a) * c;
  const synth::Tape both({e1, e2}, {a, b, c});
  const synth::Tape one({e1}, {a, b, c});
  EXPECT_LE(both.n_instructions(), one.n_instructions() + 1);  // one negation at most
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-5, 5);
  for (int trial = 0; trial < 20; ++trial) {
    const double v[3] = {U(rng), U(rng), U(rng)};
    double out[2];
    std::vector<double> work(both.work_size());
    both.eval(v, out, work.data());
    EXPECT_EQ(out[1], -out[0]) << out[0] << " vs " << out[1];
    EXPECT_EQ(out[0], (v[0] - v[1]) * v[2]);
  }
}

TEST(Tape, ResultDoesNotDependOnGinacsTermOrder) {
  // Symbols created in the opposite order sort sums and products the other way inside GiNaC; the
  // tape combines operands by their content, so the doubles are the same to the bit. Terms of very
  // different sizes make the order of additions visible in the rounding.
  auto build = [](bool reverse) {
    std::vector<symbol> s;
    for (int i = 0; i < 6; ++i) s.emplace_back("p" + std::to_string(reverse ? 5 - i : i));
    if (reverse) std::reverse(s.begin(), s.end());
    ex sum = 0;
    for (int i = 0; i < 6; ++i) sum += pow(s[static_cast<size_t>(i)], i % 3 + 1) * (i + 1) / 7;
    const ex prod = s[0] * s[1] * s[2] / (s[3] * s[4] + s[5]);
    return std::make_pair(synth::Tape({sum, prod, sum * prod}, s), s);
  };
  const auto [t1, s1] = build(false);
  const auto [t2, s2] = build(true);
  ASSERT_EQ(s1[0].get_name(), s2[0].get_name());
  EXPECT_EQ(t1.digest(), t2.digest());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> E(-8, 8);
  for (int trial = 0; trial < 50; ++trial) {
    double v[6];
    for (double& x : v) x = std::pow(10.0, E(rng));
    double o1[3], o2[3];
    std::vector<double> w1(t1.work_size()), w2(t2.work_size());
    t1.eval(v, o1, w1.data());
    t2.eval(v, o2, w2.data());
    for (int i = 0; i < 3; ++i) EXPECT_EQ(std::memcmp(&o1[i], &o2[i], sizeof(double)), 0) << o1[i] << " vs " << o2[i];
  }
}

TEST(Tape, UnknownSymbolOrFunctionIsAClearError) {
  const symbol a("a"), b("b");
  try {
    synth::Tape t({a + b}, {a});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(synth::Tape({GiNaC::zeta(a)}, {a}), std::invalid_argument);
}

// ---- the interpreted table against GiNaC, for every network that ships ----

struct NetworkCase {
  std::string path;
  std::vector<std::pair<std::string, std::string>> fills;
};

// Every networks/*.isd and examples/inputs/*.isd; a network with a slot gets a shipped strut.
std::vector<NetworkCase> all_networks() {
  std::vector<NetworkCase> out;
  for (const fs::path& dir : {fs::path(ISD_NETWORKS_DIR), fs::path(ISD_EXAMPLES_DIR) / "inputs"})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".isd") out.push_back({e.path().string(), {}});
  std::sort(out.begin(), out.end(), [](const NetworkCase& x, const NetworkCase& y) { return x.path < y.path; });
  for (NetworkCase& c : out) {
    const synth::Network net = synth::parse_network_file(c.path);
    for (const synth::Slot& slot : net.slots) c.fills.emplace_back(slot.name, "parallel_strut");
  }
  return out;
}

TEST(Interpreted, EveryShippedNetworkAgreesWithGinac) {
  const std::vector<NetworkCase> cases = all_networks();
  ASSERT_GE(cases.size(), 20u);
  unsigned seed = 100;
  for (const NetworkCase& c : cases) {
    SCOPED_TRACE(c.path);
    const synth::DerivedModel dm = derive_with_fills(c.path, c.fills);
    const isd::Model m = interpreted_model(dm);
    if (!dm.several_inputs) {
      check_against_ginac(dm, m.raw(), seed++, 2);
      continue;
    }
    // Several inputs (check_against_ginac drives one road): A, B, C, D, the delays and the force
    // intensities against GiNaC's evaluation at random parameters.
    std::mt19937_64 rng(seed++);
    for (int t = 0; t < 2; ++t) {
      const Point pt = random_point(dm, rng);
      GiNaC::exmap sub;
      for (size_t i = 0; i < dm.params.size(); ++i) sub[dm.params[i]] = pt.p[i];
      std::vector<double> cache(static_cast<size_t>(m->n_cache));
      ASSERT_EQ(m->prepare(pt.p.data(), cache.data()), 0);
      const size_t n = dm.states.size(), ny = dm.outputs.size(), nu = dm.inputs.size();
      std::vector<double> A(n * n), B(n * nu), C(ny * n), D(ny * nu);
      m->linear(pt.p.data(), cache.data(), A.data(), B.data(), C.data(), D.data());
      auto matrix = [&](const GiNaC::matrix& M) {
        std::vector<double> v;
        for (unsigned r = 0; r < M.rows(); ++r)
          for (unsigned col = 0; col < M.cols(); ++col) v.push_back(ginac_value(M(r, col), sub));
        return v;
      };
      expect_close(A, matrix(dm.A), 1e-12, "A");
      expect_close(B, matrix(dm.B), 1e-12, "B");
      expect_close(C, matrix(dm.C), 1e-12, "C");
      expect_close(D, matrix(dm.D), 1e-12, "D");
      GiNaC::exmap with_speed = sub;
      with_speed[dm.speed] = 17.0;
      std::vector<double> tau_want, int_want;
      for (const ex& e : dm.road_delay) tau_want.push_back(ginac_value(e, with_speed));
      for (const ex& e : dm.force_intensity) int_want.push_back(ginac_value(e, sub));
      expect_close(sim::road_delays(m, pt.p, 17.0), tau_want, 1e-12, "road delays");
      expect_close(sim::force_intensities(m, pt.p), int_want, 1e-12, "force intensities");
    }
  }
}

// ---- against the built-in generated tables (the emitted code, compiled with the build) ----

TEST(Interpreted, AgreesWithTheBuiltInTables) {
  unsigned seed = 300;
  for (const char* name : {"passive", "parallel_isd", "series_isd"}) {
    SCOPED_TRACE(name);
    const isd_model* builtin = isd_generated_model(name);
    ASSERT_NE(builtin, nullptr);
    const synth::DerivedModel dm = derive_shipped(name);
    compare_interpreted(dm, isd::Model(builtin), interpreted_model(dm), seed++, 4);
  }
}

TEST(Interpreted, NonAdmissibleParametersGiveTheCompiledReason) {
  const isd_model* builtin = isd_generated_model("series_isd");
  const synth::DerivedModel dm = derive_shipped("series_isd");
  const isd::Model m = interpreted_model(dm);
  std::vector<double> p = m.defaults();
  p[static_cast<size_t>(m.param_index("b"))] = 0.0;  // a singular inertance matrix
  std::vector<double> cm(static_cast<size_t>(m->n_cache)), cc(static_cast<size_t>(std::max(builtin->n_cache, 1)));
  const int k = m->prepare(p.data(), cm.data());
  ASSERT_GT(k, 0);
  EXPECT_EQ(k, builtin->prepare(p.data(), cc.data()));
  EXPECT_STREQ(m->reasons[k - 1], builtin->reasons[k - 1]);
  p[static_cast<size_t>(m.param_index("b"))] = NAN;
  EXPECT_EQ(m->prepare(p.data(), cm.data()), builtin->prepare(p.data(), cc.data()));
}

TEST(Interpreted, SlotsRunOutClearlyAndAreGivenBack) {
  const synth::DerivedModel dm = derive_shipped("passive");
  std::vector<isd::Model> held;
  for (int i = 0; i < kInterpretedSlots; ++i) held.push_back(interpreted_model(dm));
  EXPECT_THROW((void)interpreted_model(dm), std::invalid_argument);
  // Each model still evaluates as its own (its slot's function).
  for (const isd::Model& m : held) EXPECT_NO_THROW((void)isd::prepare(m, m.defaults()));
  held.pop_back();
  EXPECT_NO_THROW((void)interpreted_model(dm));
}

// ---- through the loader ----

// A compiler that fails and leaves a marker: a run of it is visible.
struct FailingCompiler {
  fs::path dir, marker, program;
  FailingCompiler() {
    dir = private_cache_dir("isd-interpreted");
    marker = dir / "compiler-ran";
    program = dir / "failing-c++";
    std::FILE* f = std::fopen(program.c_str(), "w");
    std::fprintf(f, "#!/bin/sh\ntouch '%s'\nexit 1\n", marker.c_str());
    std::fclose(f);
    fs::permissions(program, fs::perms::owner_all);
  }
};

TEST(Interpreted, LoaderInterpretsAUserNetworkWithoutACompilerAndWritesNothing) {
  const FailingCompiler cxx;
  const fs::path cache = cxx.dir / "empty-cache";
  LoadOptions lo;
  lo.interpret = true;
  lo.want_derived = false;
  lo.cache_dir = cache.string();
  lo.compiler = cxx.program.string();
  lo.on_compile = [](const CompileEvent&) { ADD_FAILURE() << "a compile"; };
  const LoadedNetwork ln = load_network(std::string(ISD_NETWORKS_DIR) + "/half_car.isd", lo);
  EXPECT_EQ(ln.origin, "interpreted");
  EXPECT_FALSE(fs::exists(cxx.marker));
  EXPECT_TRUE(!fs::exists(cache) || fs::is_empty(cache));
  const sim::RmsResult r = sim::rms_covariance(ln.model, ln.model.defaults(), sim::RoadSpec{});
  ASSERT_TRUE(r.ok()) << r.message;
  // A shipped network with a current built-in table keeps it.
  const LoadedNetwork builtin = load_network("series_isd", lo);
  EXPECT_EQ(builtin.origin, "built-in");
  EXPECT_FALSE(fs::exists(cxx.marker));
}

TEST(Interpreted, LoaderCompilesWhenNoSlotIsLeft) {
  // The fallback: with every slot taken the loader compiles, as without LoadOptions::interpret
  // (here with the failing compiler, so the attempt is seen without paying for a compile).
  const FailingCompiler cxx;
  const synth::DerivedModel dm = derive_shipped("passive");
  std::vector<isd::Model> held;
  try {
    for (;;) held.push_back(interpreted_model(dm));
  } catch (const std::invalid_argument&) {
  }
  ASSERT_EQ(held.size(), static_cast<size_t>(kInterpretedSlots));
  LoadOptions lo;
  lo.interpret = true;
  lo.cache_dir = (cxx.dir / "fallback-cache").string();
  lo.compiler = cxx.program.string();
  EXPECT_THROW((void)load_network(std::string(ISD_NETWORKS_DIR) + "/lit_qc_sd.isd", lo), std::runtime_error);
  EXPECT_TRUE(fs::exists(cxx.marker));
  held.clear();
  lo.compiler.clear();
  EXPECT_EQ(load_network(std::string(ISD_NETWORKS_DIR) + "/lit_qc_sd.isd", lo).origin, "interpreted");
}

}  // namespace
}  // namespace isd::codegen::test
