// Emitted code of the M-form route (docs/codegen.md, "Implicit inertance blocks"): prepare()
// computes W = M⁻¹ by an LDLᵀ, and every table function reads it through the cache. Checked
// against synth's numeric_linearisation() (an LU of M evaluated by GiNaC, an independent route):
// linear() equal to 1e-12, rhs() equal to A·x + B·u on the linear chain, jac_p() and linear_p()
// against central differences, a singular M refused by its condition. The 20-storey building is
// slow_implicit_building.cpp's.
#include "check.h"
#include "implicit_check.h"
#include "isd/synth/chain.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/implicit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace isd::codegen::test {
namespace {

using isd::synth::DerivedModel;

struct Lin {
  std::vector<double> A, B, C, D;
};

Lin linear_of(const isd_model& m, const std::vector<double>& p) {
  const size_t n = static_cast<size_t>(m.n_states), ny = static_cast<size_t>(m.n_outputs), nu = 3;
  std::vector<double> cache(static_cast<size_t>(std::max(m.n_cache, 1)));
  EXPECT_EQ(m.prepare(p.data(), cache.data()), 0);
  Lin L{std::vector<double>(n * n), std::vector<double>(n * nu), std::vector<double>(ny * n),
        std::vector<double>(ny * nu)};
  m.linear(p.data(), cache.data(), L.A.data(), L.B.data(), L.C.data(), L.D.data());
  return L;
}

TEST(ImplicitCode, ChainOfFiveAgreesWithTheNumericLinearisation) {
  const DerivedModel dm = isd::synth::derive_linear(isd::synth::parse_network(isd::synth::chain_network_text(5)));
  ASSERT_EQ(dm.implicit_blocks.size(), 1u);
  const isd::Model model = compile(dm);
  const isd_model& m = model.raw();
  ASSERT_NE(m.linear_p, nullptr);  // small enough for linear_p
  std::mt19937_64 rng(33);
  for (int t = 0; t < 3; ++t) {
    const Point pt = random_point(dm, rng);
    const isd::synth::NumericLinearisation ref = isd::synth::numeric_linearisation(dm, pt.p);
    const Lin L = linear_of(m, pt.p);
    expect_equal(L.A, ref.A, 1e-12, "A");
    expect_equal(L.B, ref.B, 1e-12, "B");
    expect_equal(L.C, ref.C, 1e-12, "C");
    expect_equal(L.D, ref.D, 1e-12, "D");
    // The chain is linear: rhs(x, u) = A x + B u, outputs = C x + D u.
    std::vector<double> cache(static_cast<size_t>(m.n_cache));
    ASSERT_EQ(m.prepare(pt.p.data(), cache.data()), 0);
    const size_t n = pt.x.size(), ny = static_cast<size_t>(m.n_outputs);
    std::vector<double> f(n), y(ny), fr(n, 0.0), yr(ny, 0.0);
    m.rhs(cache.data(), pt.x.data(), pt.u.data(), f.data());
    m.outputs(cache.data(), pt.x.data(), pt.u.data(), y.data());
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) fr[i] += ref.A[i * n + j] * pt.x[j];
      for (size_t k = 0; k < 3; ++k) fr[i] += ref.B[i * 3 + k] * pt.u[k];
    }
    for (size_t i = 0; i < ny; ++i) {
      for (size_t j = 0; j < n; ++j) yr[i] += ref.C[i * n + j] * pt.x[j];
      for (size_t k = 0; k < 3; ++k) yr[i] += ref.D[i * 3 + k] * pt.u[k];
    }
    expect_equal(f, fr, 1e-12, "rhs");
    expect_equal(y, yr, 1e-12, "outputs");
    // jac_p and linear_p against central differences of rhs and of the numeric linearisation.
    const size_t np = pt.p.size();
    std::vector<double> Jp(n * np), dA(np * n * n), dB(np * n * 3), dC(np * ny * n), dD(np * ny * 3);
    m.jac_p(pt.p.data(), cache.data(), pt.x.data(), pt.u.data(), Jp.data());
    m.linear_p(pt.p.data(), cache.data(), dA.data(), dB.data(), dC.data(), dD.data());
    for (size_t k = 0; k < np; ++k) {
      const double h = 1e-5 * std::fabs(pt.p[k]);
      std::vector<double> up = pt.p, down = pt.p;
      up[k] += h;
      down[k] -= h;
      std::vector<double> cu(cache.size()), cd(cache.size()), fu(n), fd(n);
      ASSERT_EQ(m.prepare(up.data(), cu.data()), 0);
      ASSERT_EQ(m.prepare(down.data(), cd.data()), 0);
      m.rhs(cu.data(), pt.x.data(), pt.u.data(), fu.data());
      m.rhs(cd.data(), pt.x.data(), pt.u.data(), fd.data());
      std::vector<double> jp(n), jfd(n);
      for (size_t i = 0; i < n; ++i) jp[i] = Jp[i * np + k], jfd[i] = (fu[i] - fd[i]) / (2 * h);
      expect_equal(jp, jfd, 1e-6, "jac_p column " + dm.param_names[k]);
      const isd::synth::NumericLinearisation lu = isd::synth::numeric_linearisation(dm, up),
                                             ld = isd::synth::numeric_linearisation(dm, down);
      std::vector<double> ex(dA.begin() + static_cast<long>(k * n * n),
                             dA.begin() + static_cast<long>((k + 1) * n * n)),
          fdA(n * n);
      for (size_t i = 0; i < n * n; ++i) fdA[i] = (lu.A[i] - ld.A[i]) / (2 * h);
      expect_equal(ex, fdA, 1e-6, "dA/d" + dm.param_names[k]);
    }
  }
  // A singular M (the top mass and its inerter zero) is refused by the block's condition.
  std::vector<double> bad = dm.param_default;
  for (size_t i = 0; i < bad.size(); ++i)
    if (dm.param_names[i] == "m5" || dm.param_names[i] == "b5") bad[i] = 0;
  std::vector<double> cache(static_cast<size_t>(m.n_cache));
  const int rc = m.prepare(bad.data(), cache.data());
  ASSERT_GT(rc, 0);
  EXPECT_NE(std::string(m.reasons[rc - 1]).find("inertance matrix is singular"), std::string::npos)
      << m.reasons[rc - 1];
}

}  // namespace
}  // namespace isd::codegen::test
