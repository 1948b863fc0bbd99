// The H∞ norm (issue #31) against references written independently (tmd_reference.h): a dense scan
// with golden-section refinement of the tuned-mass-damper transfers, closed forms of first-order
// transfers with D ≠ 0, refusal of undamped designs, and the Danskin derivative against central
// differences — and, at the exact minimax absorber, the balance of the two equal peaks.
#include "scratch_dir.h"
#include "tmd_reference.h"
#include "isd/codegen/loader.h"
#include "isd/sim/hinf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace isd::sim;
using isd::test::Tmd;
using isd::test::TmdOutput;

namespace {

/// tests/networks/tmd_force.isd with the primary's acceleration as a third output, A1 = acc(x1):
/// the force reaches it directly (d = 1/m1 ≠ 0).
const isd::Model& tmd_model() {
  static isd::codegen::LoadedNetwork net = [] {
    std::ifstream in(std::string(ISD_TEST_NETWORKS_DIR) + "/tmd_force.isd");
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    s.replace(s.find("network tmd_force"), 17, "network tmd_force_acc");
    const std::filesystem::path path = isd::test::scratch_dir() / "tmd_force_acc.isd";
    std::ofstream(path) << s << "output A1 = acc(x1)\n";
    isd::codegen::LoadOptions o;
    o.cache_dir = (isd::test::scratch_dir() / "cache").string();
    return isd::codegen::load_network(path.string(), o);
  }();
  return net.model;
}

/// The parameter vector of tmd_force.isd for t (m1 k1 mu f z kr I).
std::vector<double> params_of(const isd::Model& m, const Tmd& t) {
  std::vector<double> p = m.defaults();
  p[static_cast<size_t>(m.param_index("m1"))] = t.m1;
  p[static_cast<size_t>(m.param_index("k1"))] = t.k1;
  p[static_cast<size_t>(m.param_index("mu"))] = t.mu;
  p[static_cast<size_t>(m.param_index("f"))] = t.f;
  p[static_cast<size_t>(m.param_index("z"))] = t.z;
  p[static_cast<size_t>(m.param_index("kr"))] = t.kr;
  return p;
}

int force_input(const isd::Model& m) {
  const auto names = hinf_input_names(m);
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == "load") return static_cast<int>(i);
  return -2;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(Hinf, TunedMassDamperMatchesDenseScanToOneInABillion) {
  const isd::Model& m = tmd_model();
  const int in = force_input(m);
  ASSERT_GE(in, 0);
  const std::vector<Tmd> designs = {{1, 1, 0.05, 0.95, 0.12, 1e-9},
                                    {1, 1, 0.05, 0.90, 0.05, 1e-9},
                                    {1, 1, 0.05, 1.05, 0.02, 1e-9},
                                    {2, 800, 0.1, 1 / 1.1, 0.168, 1e-9},
                                    {1, 1, 0.01, 0.99, 0.3, 1e-9}};
  const TmdOutput outs[] = {TmdOutput::X1, TmdOutput::REL, TmdOutput::A1};  // the model's order
  for (const Tmd& t : designs) {
    const HinfResult r = hinf(m, params_of(m, t), in);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.from, "load");
    ASSERT_EQ(r.value.size(), 3u);
    for (int o = 0; o < 3; ++o) {
      double w_ref = 0;
      const double ref = isd::test::tmd_scan_norm(t, outs[o], &w_ref);
      EXPECT_LT(rel(r.value[static_cast<size_t>(o)], ref), 1e-9)
          << "output " << o << " f " << t.f << " z " << t.z << ": " << r.value[static_cast<size_t>(o)] << " vs " << ref;
      // The frequency of the peak: the value is flat there, so only to √ε-ish; and a peak of
      // another frequency within 1e-9 would be a tie (none of these designs is one).
      EXPECT_LT(rel(2 * M_PI * r.frequency_hz[static_cast<size_t>(o)], w_ref), 1e-5) << "output " << o;
    }
    EXPECT_LE(r.eigen_solves, 3 * 8);
  }
}

TEST(Hinf, DirectFeedthroughClosedForms) {
  // G(s) = d + c b/(s + a), |G(jω)|² = ((d(a² + ω²) + cb a)² + (cb ω)²)/(a² + ω²)² ...
  // with d = 0.5, cb = 1, a = 1 the supremum is |G(0)| = 1.5 at ω = 0.
  {
    const double A = -1, b = 1, c = 1, d = 0.5;
    const HinfSiso s = hinf_siso(1, &A, &b, &c, d);
    ASSERT_TRUE(s.ok) << s.why;
    EXPECT_LT(rel(s.value, 1.5), 1e-12);
    EXPECT_EQ(s.omega, 0.0);
  }
  // d = 1, cb = −0.5: |G| rises from 0.5 at ω = 0 to |d| = 1 as ω → ∞, never reaching it.
  {
    const double A = -1, b = 1, c = -0.5, d = 1;
    const HinfSiso s = hinf_siso(1, &A, &b, &c, d);
    ASSERT_TRUE(s.ok) << s.why;
    EXPECT_LT(rel(s.value, 1.0), 1e-12);
    EXPECT_TRUE(std::isinf(s.omega));
  }
  // A lightly damped second-order mode plus a feedthrough: d − 0.3 + ω0²/(s² + 2ζω0 s + ω0²), against the scan.
  {
    const double w0 = 3, zeta = 0.02, d = -0.3;
    const double A[4] = {0, 1, -w0 * w0, -2 * zeta * w0}, b[2] = {0, 1}, c[2] = {w0 * w0, 0};
    const HinfSiso s = hinf_siso(2, A, b, c, d);
    ASSERT_TRUE(s.ok) << s.why;
    const auto ref = isd::test::scan_norm(
        [&](double w) { return std::abs(d + w0 * w0 / std::complex<double>(w0 * w0 - w * w, 2 * zeta * w0 * w)); });
    EXPECT_LT(rel(s.value, ref.second), 1e-9);
    EXPECT_LT(rel(s.omega, ref.first), 1e-6);
  }
}

TEST(Hinf, RandomStableModelsMatchTheScan) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 7;
    // A = S − shift I with S random: stable by construction after the shift past its spectrum.
    std::vector<double> A(static_cast<size_t>(n * n)), b(static_cast<size_t>(n)), c(static_cast<size_t>(n));
    for (auto& v : A) v = N(rng);
    for (auto& v : b) v = N(rng);
    for (auto& v : c) v = N(rng);
    double row = 0;
    for (int i = 0; i < n; ++i) {
      double s = 0;
      for (int j = 0; j < n; ++j) s += std::abs(A[static_cast<size_t>(i * n + j)]);
      row = std::max(row, s);
    }
    for (int i = 0; i < n; ++i) A[static_cast<size_t>(i * n + i)] -= row + 0.05;  // Gershgorin: Re λ < −0.05
    const double d = trial % 3 == 0 ? 0.0 : N(rng);
    const HinfSiso s = hinf_siso(n, A.data(), b.data(), c.data(), d);
    ASSERT_TRUE(s.ok) << s.why;
    const auto G = [&](double w) {
      // c (jωI − A)⁻¹ b + d by Gaussian elimination with partial pivoting, written out here.
      std::vector<std::complex<double>> M(static_cast<size_t>(n * n)), x(b.begin(), b.end());
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          M[static_cast<size_t>(i * n + j)] =
              std::complex<double>(i == j ? 0 : 0, i == j ? w : 0) - A[static_cast<size_t>(i * n + j)];
      for (int k = 0; k < n; ++k) {
        int p = k;
        for (int i = k + 1; i < n; ++i)
          if (std::abs(M[static_cast<size_t>(i * n + k)]) > std::abs(M[static_cast<size_t>(p * n + k)])) p = i;
        for (int j = 0; j < n; ++j) std::swap(M[static_cast<size_t>(k * n + j)], M[static_cast<size_t>(p * n + j)]);
        std::swap(x[static_cast<size_t>(k)], x[static_cast<size_t>(p)]);
        for (int i = k + 1; i < n; ++i) {
          const auto l = M[static_cast<size_t>(i * n + k)] / M[static_cast<size_t>(k * n + k)];
          for (int j = k; j < n; ++j) M[static_cast<size_t>(i * n + j)] -= l * M[static_cast<size_t>(k * n + j)];
          x[static_cast<size_t>(i)] -= l * x[static_cast<size_t>(k)];
        }
      }
      for (int i = n - 1; i >= 0; --i) {
        auto acc = x[static_cast<size_t>(i)];
        for (int j = i + 1; j < n; ++j) acc -= M[static_cast<size_t>(i * n + j)] * x[static_cast<size_t>(j)];
        x[static_cast<size_t>(i)] = acc / M[static_cast<size_t>(i * n + i)];
      }
      std::complex<double> y = d;
      for (int i = 0; i < n; ++i) y += c[static_cast<size_t>(i)] * x[static_cast<size_t>(i)];
      return std::abs(y);
    };
    const auto ref = isd::test::scan_norm(G, 1e-4, 1e4, 20000);
    const double sup = std::max(ref.second, std::abs(d));
    EXPECT_LT(rel(s.value, sup), 1e-9) << "trial " << trial << " n " << n;
    EXPECT_GE(s.value, ref.second * (1 - 1e-13)) << "a certified value is never below a point of |G|";
  }
}

TEST(Hinf, UndampedAbsorberIsRefusedByName) {
  const isd::Model& m = tmd_model();
  Tmd t;
  t.z = 0;
  const HinfResult r = hinf(m, params_of(m, t), force_input(m));
  EXPECT_EQ(r.status, Status::Unstable);
  EXPECT_EQ(r.reason, "unstable");
  EXPECT_NE(r.message.find("Re >= 0"), std::string::npos) << r.message;
  EXPECT_TRUE(r.value.empty());
}

TEST(Hinf, SeveralInputsNeedOneNamed) {
  const isd::Model& m = tmd_model();
  EXPECT_THROW(hinf(m, m.defaults()), std::invalid_argument);  // a road and a force
  EXPECT_THROW(hinf(m, m.defaults(), 7), std::invalid_argument);
}

TEST(Hinf, DanskinDerivativeMatchesCentralDifferences) {
  const isd::Model& m = tmd_model();
  const int in = force_input(m);
  Tmd t;
  t.f = 0.9, t.z = 0.05;  // one clear peak per output: the norm is smooth here
  const std::vector<double> p = params_of(m, t);
  const std::vector<int> wrt = {m.param_index("f"), m.param_index("z"), m.param_index("mu"), m.param_index("k1"),
                                m.param_index("m1")};
  const HinfGradient g = hinf_gradient(m, p, in, {}, wrt);
  ASSERT_TRUE(g.ok()) << g.value.message;
  for (int o = 0; o < 3; ++o) {
    EXPECT_EQ(g.value.active_peaks[static_cast<size_t>(o)], 1);
    for (size_t w = 0; w < wrt.size(); ++w) {
      std::vector<double> up = p, dn = p;
      const double h = 1e-5 * std::abs(p[static_cast<size_t>(wrt[w])]);
      up[static_cast<size_t>(wrt[w])] += h;
      dn[static_cast<size_t>(wrt[w])] -= h;
      const HinfResult a = hinf(m, up, in), b = hinf(m, dn, in);
      ASSERT_TRUE(a.ok() && b.ok());
      const double fd = (a.value[static_cast<size_t>(o)] - b.value[static_cast<size_t>(o)]) / (2 * h);
      const double ex = g.d_value[static_cast<size_t>(o) * wrt.size() + w];
      EXPECT_NEAR(ex, fd, 1e-6 * std::max(1.0, std::abs(fd))) << "output " << o << " param " << wrt[w];
    }
  }
}

TEST(Hinf, MinimaxAbsorberHasTwoBalancedPeaksAndAZeroSubgradient) {
  const isd::Model& m = tmd_model();
  const int in = force_input(m);
  double norm = 0;
  const auto [f, z] = isd::test::tmd_minimax(0.05, &norm);
  // Den Hartog's fixed-point design is close to, not at, the exact optimum.
  EXPECT_NEAR(f, 1 / 1.05, 2e-2);
  EXPECT_NEAR(z, std::sqrt(3 * 0.05 / (8 * std::pow(1.05, 3))), 2e-2);
  Tmd t;
  t.f = f, t.z = z;
  const std::vector<double> p = params_of(m, t);
  const std::vector<int> wrt = {m.param_index("f"), m.param_index("z")};
  const HinfGradient g = hinf_gradient(m, p, in, {}, wrt);
  ASSERT_TRUE(g.ok()) << g.value.message;
  EXPECT_LT(rel(g.value.value[0], norm), 1e-9);
  EXPECT_EQ(g.value.active_peaks[0], 2) << "the minimax absorber balances two peaks";
  // 0 is in the convex hull of the two peaks' gradients: the minimum-norm subgradient vanishes
  // (to the accuracy of the reference's optimum) while each peak's own gradient is O(1).
  EXPECT_LT(std::hypot(g.d_value[0], g.d_value[1]), 2e-3) << g.d_value[0] << ", " << g.d_value[1];
  // Away from the optimum it does not.
  t.f = f * 1.01;
  const HinfGradient g2 = hinf_gradient(m, params_of(m, t), in, {}, wrt);
  ASSERT_TRUE(g2.ok());
  EXPECT_GT(std::hypot(g2.d_value[0], g2.d_value[1]), 0.1);
}

}  // namespace
