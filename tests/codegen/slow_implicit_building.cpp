// The M-form route's emitted code on a 20-storey inerter building (a minute of emission and
// compile: label slow): the compiled rhs integrated by RK4 against the same RK4 steps on A, B from
// synth::numeric_linearisation() (GiNaC's evaluation and an LU of M, an independent route).
#include "implicit_check.h"
#include "isd/synth/chain.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/implicit.h"

namespace isd::codegen::test {
namespace {

TEST(ImplicitCode, TwentyStoreyBuildingSimulatesAsItsNumericLinearisation) {
  const DerivedModel dm =
      isd::synth::derive_linear(isd::synth::parse_network(isd::synth::shear_building_network_text(20)));
  ASSERT_EQ(dm.implicit_blocks.size(), 1u);
  const isd::Model model = compile(dm);
  const isd_model& m = model.raw();
  EXPECT_EQ(m.linear_p, nullptr);  // 128 000 dense entries: left out (emits_linear_p)
  const std::vector<double> p = dm.param_default;
  const isd::synth::NumericLinearisation ref = isd::synth::numeric_linearisation(dm, p);
  std::vector<double> cache(static_cast<size_t>(m.n_cache));
  ASSERT_EQ(m.prepare(p.data(), cache.data()), 0);
  const size_t n = dm.states.size();
  auto compiled = [&](const std::vector<double>& x, const std::vector<double>& u, std::vector<double>& f) {
    m.rhs(cache.data(), x.data(), u.data(), f.data());
  };
  auto reference = [&](const std::vector<double>& x, const std::vector<double>& u, std::vector<double>& f) {
    for (size_t i = 0; i < n; ++i) {
      double s = 0;
      for (size_t j = 0; j < n; ++j) s += ref.A[i * n + j] * x[j];
      for (size_t k = 0; k < 3; ++k) s += ref.B[i * 3 + k] * u[k];
      f[i] = s;
    }
  };
  std::vector<double> xa(n, 0.0), xb(n, 0.0);
  const double h = 1e-3;
  for (int k = 0; k < 3000; ++k) {  // 3 s of a sinusoidal ground motion
    rk4(compiled, xa, k * h, h);
    rk4(reference, xb, k * h, h);
  }
  EXPECT_GT(max_abs(xb), 1e-4);  // the building moves
  expect_equal(xa, xb, 1e-9, "states after 3 s");
}

}  // namespace
}  // namespace isd::codegen::test
