// Non-smooth force laws (abs, sign, min, max; issue 15) end to end: the emitted kernels (-Werror,
// scalar = batch, = GiNaC), the linearisation at a kink, the exact Gaussian expectations of the
// equivalent linearisation against closed forms and seeded Monte Carlo, and RK4 across the kinks.
#include "check.h"

#include "../../sim/src/analysis_internal.hpp"
#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"

#include <Eigen/Dense>

#include <cstdint>
#include <fstream>
#include <random>

namespace isd::codegen::detail {
extern const char* const kModelHeaderText;
}

namespace isd::codegen::test {
namespace {

using namespace isd::sim;
namespace fs = std::filesystem;

// A quarter car whose damper has a jump, a kink and a slope: F = c v + f0 sign(v) + c3 |v| v.
// f0 = c3 = 0: linear; f0 = 0: the kink-free v|v| law; c3 = 0: pure Coulomb friction.
const char* const kFrictionCar = R"(network friction_car
param m1 = 320
param m2 = 45
param k2 = 190000
param k1 = 21770
param c  = 1023
param f0 = 0
param c3 = 0
mass body  sprung   m1
mass wheel unsprung m2
spring suspension sprung unsprung k = k1
damper damper     sprung unsprung F = c*v + f0*sign(v) + c3*abs(v)*v
spring tyre       unsprung road     k = k2
road road
output BA  = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output DTL = force(tyre)
)";

synth::DerivedModel derive_file(const std::string& name) {
  return synth::derive(synth::parse_network_file(std::string(ISD_NETWORKS_DIR) + "/" + name + ".isd"));
}
synth::DerivedModel derive_friction() { return synth::derive(synth::parse_network(kFrictionCar, "friction_car.isd")); }

const isd::Model& bump() {
  static const isd::Model m = compile_private(derive_file("qc_bump_stop"), "isd-nonsmooth");
  return m;
}
const isd::Model& asym() {
  static const isd::Model m = compile_private(derive_file("qc_asym_damper"), "isd-nonsmooth");
  return m;
}
const isd::Model& friction() {
  static const isd::Model m = compile_private(derive_friction(), "isd-nonsmooth");
  return m;
}
std::vector<double> with(const isd::Model& m, std::vector<std::pair<const char*, double>> set) {
  auto p = m.defaults();
  for (const auto& [name, v] : set) p[static_cast<size_t>(m.param_index(name))] = v;
  return p;
}

// ---- code generation ----

TEST(NonsmoothCodegen, KernelsAgreeWithGinacAndCarryTheNonsmoothFlag) {
  for (const auto& dm : {derive_file("qc_bump_stop"), derive_file("qc_asym_damper"), derive_friction()}) {
    EXPECT_TRUE(dm.nonlinear && dm.nonsmooth) << dm.name;
    const isd::Model m = compile_private(dm, "isd-nonsmooth");
    EXPECT_EQ(m->is_nonlinear, 2);
    check_against_ginac(dm, m.raw(), 5);
  }
  // A smooth nonlinear network keeps is_nonlinear = 1.
  EXPECT_FALSE(derive_shipped("series_isd").nonsmooth);
}

TEST(NonsmoothCodegen, EmittedCodeCompilesWithWallWextraWerror) {
  const fs::path dir = fs::temp_directory_path() / ("isd-nonsmooth-werror-" + std::to_string(::getpid()));
  fs::create_directories(dir / "isd");
  { std::ofstream(dir / "isd" / "model.h") << isd::codegen::detail::kModelHeaderText; }
  for (const auto& dm : {derive_file("qc_bump_stop"), derive_file("qc_asym_damper"), derive_friction()}) {
    const EmittedCode code = emit_model(dm);
    // Only the whitelisted translations reach the text: no GiNaC name is left in it.
    for (const char* fn : {"isd_abs", "isd_max", "isd_min"})
      EXPECT_EQ(code.source.find(fn), std::string::npos) << dm.name << ": " << fn;
    { std::ofstream(dir / code.header_file) << code.header; }
    { std::ofstream(dir / code.source_file) << code.source; }
    for (const char* arch : {"-march=native", ""}) {
      const std::string cmd = "c++ -std=c++17 -O2 -c -o /dev/null -Wall -Wextra -Werror " + std::string(arch) + " -I" +
                              dir.string() + " " + (dir / code.source_file).string() + " 2>&1";
      EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
  }
  EXPECT_NE(emit_model(derive_friction()).source.find("lanes::isd_sign("), std::string::npos);
  EXPECT_NE(emit_model(derive_file("qc_asym_damper")).source.find("lanes::fmax("), std::string::npos);
  fs::remove_all(dir);
}

TEST(NonsmoothCodegen, FusedBatchEqualsItsScalarKernelAcrossTheKinks) {
  // Members differ in kb and gap; the road is large enough that every member hits its stop.
  for (const isd::Model* model : {&bump(), &friction()}) {
    const isd_model& m = model->raw();
    const size_t cnt = 11, n = static_cast<size_t>(m.n_states), ny = static_cast<size_t>(m.n_outputs),
                 nc = static_cast<size_t>(m.n_cache);
    std::vector<double> w(4000);
    std::mt19937_64 rng(37);
    for (double& v : w) {  // Box–Muller on the engine: the same variates with every standard library
      const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1p-53,
                   u2 = static_cast<double>(rng() >> 11) * 0x1p-53;
      v = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2) * std::sqrt(1000.0);
    }
    std::vector<double> cache(nc * cnt), x(n * cnt, 0.0), sy(ny * cnt, 0.0), sy2(ny * cnt, 0.0);
    std::vector<std::vector<double>> caches;
    for (size_t i = 0; i < cnt; ++i) {
      const double k = 0.5 + 0.1 * static_cast<double>(i);
      const auto p = model == &bump() ? with(*model, {{"kb", 2e5 * k}, {"gap", 0.004 * k}})
                                      : with(*model, {{"f0", 100 * k}, {"c3", 500 * k}});
      caches.push_back(isd::prepare(*model, p).cache);
      for (size_t j = 0; j < nc; ++j) cache[j * cnt + i] = caches.back()[j];
    }
    std::vector<unsigned char> alive(cnt, 1);
    std::vector<size_t> fail(cnt, 0);
    double q = 0.02;
    ASSERT_EQ(m.simulate_road_batch(cnt, cache.data(), x.data(), &q, w.data(), w.size(), 1e-3, 0.6, 0.5, 1e6,
                                    alive.data(), fail.data(), sy.data(), sy2.data()),
              w.size());
    for (size_t i = 0; i < cnt; ++i) {
      std::vector<double> z(n + 1, 0.0), s1(ny, 0.0), s2(ny, 0.0);
      z[n] = 0.02;
      ASSERT_EQ(
          m.simulate_road(caches[i].data(), z.data(), w.data(), w.size(), 1e-3, 0.6, 0.5, 1e6, s1.data(), s2.data()),
          w.size());
      EXPECT_EQ(alive[i], 1);
      for (size_t j = 0; j < n; ++j)
        EXPECT_NEAR(x[j * cnt + i], z[j], 1e-11 * std::fabs(z[j]) + 1e-300) << i << " " << j;
      for (size_t o = 0; o < ny; ++o) EXPECT_NEAR(sy2[o * cnt + i], s2[o], 1e-11 * s2[o]) << i << " " << o;
    }
  }
}

// ---- linearisation and the covariance method ----

void expect_same_rms(const RmsResult& a, const RmsResult& b, double rel, const char* what) {
  ASSERT_TRUE(a.ok() && b.ok()) << what << ": " << a.message << " / " << b.message;
  ASSERT_EQ(a.rms.size(), b.rms.size());
  for (size_t o = 0; o < a.rms.size(); ++o) EXPECT_NEAR(a.rms[o], b.rms[o], rel * b.rms[o]) << what << " output " << o;
}

bool has_note(const RmsResult& r, const char* word) {
  for (const auto& n : r.notes)
    if (n.find(word) != std::string::npos) return true;
  return false;
}

TEST(NonsmoothLinearisation, BumpStopNeverReachedIsTheSeriesIsd) {
  const isd::Model series = compile_private(derive_shipped("series_isd"), "isd-nonsmooth");
  const auto p = with(bump(), {{"gap", 0.5}});  // > 8 σ of the deflection (SWS ≈ 19 mm)
  const auto ps = series.defaults();
  const RoadSpec road;
  const auto cov = rms_covariance(bump(), p, road), cs = rms_covariance(series, ps, road);
  expect_same_rms(cov, cs, 1e-12, "covariance");
  EXPECT_TRUE(cov.notes.empty()) << cov.notes.front();  // no kink at 0, linear within reach
  expect_same_rms(rms_equivalent_linearization(bump(), p, road), rms_equivalent_linearization(series, ps, road), 1e-10,
                  "equivalent linearisation");
  SimOptions so;
  so.duration_s = 60;
  so.seed = 7;
  const auto sim = rms_simulation(bump(), p, road, so), ss = rms_simulation(series, ps, road, so);
  expect_same_rms(sim, ss, 1e-12, "simulation");
  ASSERT_LT(sim.rms[1] * 8, 0.5);
  // The same seed, the same road: the bump stop's zero force leaves the trajectory as it was.
  const auto th = simulate(bump(), p, road, so, 100), ts = simulate(series, ps, road, so, 100);
  ASSERT_EQ(th.y[1].size(), ts.y[1].size());
  for (size_t k = 0; k < th.y[1].size(); ++k) ASSERT_NEAR(th.y[1][k], ts.y[1][k], 1e-12 * 0.5) << k;
}

TEST(NonsmoothLinearisation, KinkAtTheEquilibriumTakesTheMeanSlopeAndSaysSo) {
  // max(c1 v, c2 v) at v = 0: the linearisation is the passive car with c = (c1 + c2)/2.
  const auto p = asym().defaults();
  const double c1 = p[static_cast<size_t>(asym().param_index("c1"))],
               c2 = p[static_cast<size_t>(asym().param_index("c2"))];
  const auto lin = with(friction(), {{"c", (c1 + c2) / 2}, {"k1", p[static_cast<size_t>(asym().param_index("k1"))]}});
  const auto a = rms_covariance(asym(), p, RoadSpec{}), b = rms_covariance(friction(), lin, RoadSpec{});
  expect_same_rms(a, b, 1e-12, "mean slope");
  EXPECT_TRUE(has_note(a, "kink")) << "the approximation is named";
  EXPECT_FALSE(has_note(b, "kink"));
  // The bump stop's kinks are at ±gap: no kink note at the default, where the stop is reached.
  EXPECT_FALSE(has_note(rms_covariance(bump(), bump().defaults(), RoadSpec{}), "kink"));
}

TEST(NonsmoothLinearisation, JumpAtTheEquilibriumIsRefusedWithANamedReason) {
  const auto p = with(friction(), {{"f0", 200}});
  const auto r = rms_covariance(friction(), p, RoadSpec{});
  EXPECT_EQ(r.status, Status::Unsupported);
  EXPECT_EQ(r.reason, "discontinuous-at-equilibrium");
  EXPECT_TRUE(r.rms.empty()) << "no number is printed";
  EXPECT_FALSE(rms_covariance_gradient(friction(), p, RoadSpec{}, {}).ok());
  // Without a slope to locate it the equivalent linearisation cannot place the jump either.
  const auto e = rms_equivalent_linearization(friction(), p, RoadSpec{});
  EXPECT_EQ(e.status, Status::Unsupported);
  EXPECT_EQ(e.reason, "non-smooth-directions");
  EXPECT_TRUE(e.rms.empty());
}

// ---- equivalent linearisation: exact Gaussian expectations ----

/// A Gaussian N(0, P) of the augmented state z = [x; q]: `scale` times the stationary covariance
/// of the linearisation at p (scale > 1 pushes the deflection onto the bump stop), and S = P^½.
struct Gauss {
  Eigen::MatrixXd P, S;
};
Gauss gauss_of(const isd::Model& model, const std::vector<double>& p, double scale) {
  const isd::Prepared pr = isd::prepare(model, p);
  const int n = model.n_states(), ny = model.n_outputs(), m = n + 1;
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * 3)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * 3));
  model->linear(p.data(), pr.cache.data(), A.data(), B.data(), C.data(), D.data());
  const RoadSpec road;
  const double a = road.pole(), g = road.gain();
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd bw = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) Aa(i, j) = A[static_cast<size_t>(i * n + j)];
    Aa(i, n) = B[static_cast<size_t>(i * 3)] - a * B[static_cast<size_t>(i * 3 + 1)];
    bw(i) = g * B[static_cast<size_t>(i * 3 + 1)];
  }
  Aa(n, n) = -a;
  bw(n) = g;
  // vec(A P + P Aᵀ) = (I ⊗ A + A ⊗ I) vec P, column-major.
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(m * m, m * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        L(j * m + i, j * m + k) += Aa(i, k);  // (A P)_ij
        L(j * m + i, k * m + i) += Aa(j, k);  // (P Aᵀ)_ij
      }
  const Eigen::MatrixXd Q = bw * bw.transpose();
  const Eigen::VectorXd vp = L.fullPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), m * m));
  Gauss G;
  G.P = scale * Eigen::Map<const Eigen::MatrixXd>(vp.data(), m, m);
  G.P = ((G.P + G.P.transpose()) / 2).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G.P);
  G.S = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  return G;
}

/// E[∂[f; h]/∂z] over z ~ N(0, P) in z = [x; q] coordinates ((n + ny) × (n + 1)), as the
/// equivalent linearisation computes it (nonsmooth_expected_jacobian, with q̇ = −a q).
Eigen::MatrixXd expected(const isd::Model& model, const std::vector<double>& p, const Gauss& G) {
  const isd::Prepared pr = isd::prepare(model, p);
  const int n = model.n_states(), ny = model.n_outputs(), m = n + 1;
  const double a = RoadSpec{}.pole();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Pr = G.P, Sr = G.S;
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * 3)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * 3));
  std::string why;
  EXPECT_TRUE(isd::sim::detail::nonsmooth_expected_jacobian(model, p.data(), pr.cache.data(), a, Pr.data(), Sr.data(),
                                                            A.data(), B.data(), C.data(), D.data(), why))
      << why;
  Eigen::MatrixXd K(n + ny, m);
  for (int r = 0; r < n + ny; ++r) {
    const bool st = r < n;
    const int i = st ? r : r - n;
    for (int j = 0; j < n; ++j) K(r, j) = st ? A[static_cast<size_t>(i * n + j)] : C[static_cast<size_t>(i * n + j)];
    const double* bu = st ? &B[static_cast<size_t>(i * 3)] : &D[static_cast<size_t>(i * 3)];
    K(r, n) = bu[0] - a * bu[1];
  }
  return K;
}

/// Seeded Monte Carlo of the same expectation: the mean of the Jacobian (kinks only) or, through
/// Stein's identity E[∂y/∂z] = E[y zᵀ] P⁻¹, of the values (which sees jumps too). Box–Muller on
/// mt19937_64. Returns the mean and its standard error, entry by entry.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> monte_carlo(const isd::Model& model, const std::vector<double>& p,
                                                        const Gauss& G, bool stein, int N, std::uint64_t seed) {
  const isd::Prepared pr = isd::prepare(model, p);
  const int n = model.n_states(), ny = model.n_outputs(), m = n + 1, R = n + ny;
  const double a = RoadSpec{}.pole();
  std::mt19937_64 rng(seed);
  auto normal = [&] {
    const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1p-53,
                 u2 = static_cast<double>(rng() >> 11) * 0x1p-53;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  };
  const Eigen::MatrixXd Pinv = G.P.inverse();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(R, m), sum2 = sum;
  std::vector<double> x(static_cast<size_t>(n)), jx(static_cast<size_t>(n * n)), ju(static_cast<size_t>(n * 3)),
      ojx(static_cast<size_t>(ny * n)), oju(static_cast<size_t>(ny * 3)), f(static_cast<size_t>(n)),
      h(static_cast<size_t>(ny));
  Eigen::VectorXd xi(m);
  Eigen::MatrixXd K(R, m);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j < m; ++j) xi(j) = normal();
    const Eigen::VectorXd z = G.S * xi;
    for (int j = 0; j < n; ++j) x[static_cast<size_t>(j)] = z(j);
    const double u[3] = {z(n), -a * z(n), 0.0};
    if (stein) {
      model->rhs(pr.cache.data(), x.data(), u, f.data());
      model->outputs(pr.cache.data(), x.data(), u, h.data());
      Eigen::VectorXd y(R);
      for (int r = 0; r < R; ++r) y(r) = r < n ? f[static_cast<size_t>(r)] : h[static_cast<size_t>(r - n)];
      K = y * (Pinv * z).transpose();
    } else {
      model->jac_x(p.data(), pr.cache.data(), x.data(), u, jx.data());
      model->jac_u(p.data(), pr.cache.data(), x.data(), u, ju.data());
      model->out_jac_x(p.data(), pr.cache.data(), x.data(), u, ojx.data());
      model->out_jac_u(p.data(), pr.cache.data(), x.data(), u, oju.data());
      for (int r = 0; r < R; ++r) {
        const bool st = r < n;
        const size_t i = static_cast<size_t>(st ? r : r - n);
        for (int j = 0; j < n; ++j) K(r, j) = (st ? jx : ojx)[i * static_cast<size_t>(n) + static_cast<size_t>(j)];
        const double* bu = st ? &ju[i * 3] : &oju[i * 3];
        K(r, n) = bu[0] - a * bu[1];
      }
    }
    sum += K;
    sum2 += K.cwiseProduct(K);
  }
  const Eigen::MatrixXd mean = sum / N;
  const Eigen::MatrixXd se = ((sum2 / N - mean.cwiseProduct(mean)).cwiseMax(0.0) / N).cwiseSqrt();
  return {mean, se};
}

void expect_matches_monte_carlo(const Eigen::MatrixXd& E, const std::pair<Eigen::MatrixXd, Eigen::MatrixXd>& mc,
                                const char* what) {
  const double scale = E.cwiseAbs().maxCoeff();
  for (int r = 0; r < E.rows(); ++r)
    for (int c = 0; c < E.cols(); ++c)
      EXPECT_NEAR(E(r, c), mc.first(r, c), 5 * mc.second(r, c) + 1e-12 * scale)
          << what << " (" << r << ", " << c << ")";
}

TEST(NonsmoothEquivalentLinearisation, BumpStopIsTheClosedFormAndMonteCarlo) {
  // E[d/dx kb max(0, |x| − g) sign(x)] = kb P(|x| > g) = kb erfc(g / (σ √2)): the linear car with
  // k1 + kb erfc(g/(σ√2)) and no stop has exactly these expected Jacobians.
  const isd::Model& m = bump();
  const auto p = m.defaults();
  const Gauss G = gauss_of(m, p, 4.0);  // σ of the deflection doubled: well onto the stop
  const Eigen::MatrixXd E = expected(m, p, G);
  const isd::Prepared pr = isd::prepare(m, p);
  const int n = m.n_states(), ny = m.n_outputs();
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * 3)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * 3));
  m->linear(p.data(), pr.cache.data(), A.data(), B.data(), C.data(), D.data());
  Eigen::VectorXd c(n + 1);  // SWS = x_sprung − x_unsprung as a row over z
  for (int j = 0; j < n; ++j) c(j) = C[static_cast<size_t>(1 * n + j)];
  c(n) = D[3];
  const double sigma = std::sqrt(c.dot(G.P * c));
  const double gap = p[static_cast<size_t>(m.param_index("gap"))], kb = p[static_cast<size_t>(m.param_index("kb"))];
  ASSERT_GT(sigma, gap / 2);
  const double k1 = p[static_cast<size_t>(m.param_index("k1"))] + kb * std::erfc(gap / (sigma * std::sqrt(2.0)));
  const Eigen::MatrixXd E_lin = expected(m, with(m, {{"k1", k1}, {"kb", 0}}), G);
  EXPECT_LE((E - E_lin).cwiseAbs().maxCoeff(), 1e-9 * E.cwiseAbs().maxCoeff()) << E << "\n\n" << E_lin;
  expect_matches_monte_carlo(E, monte_carlo(m, p, G, false, 400000, 11), "bump stop");
}

TEST(NonsmoothEquivalentLinearisation, AsymmetricDamperIsTheMeanSlopeAndMonteCarlo) {
  // E[d/dv max(c1 v, c2 v)] = c1 P(v > 0) + c2 P(v < 0) = (c1 + c2)/2 for any zero-mean Gaussian.
  const auto p = asym().defaults();
  const Gauss G = gauss_of(asym(), p, 1.0);
  const Eigen::MatrixXd E = expected(asym(), p, G);
  const double c1 = p[static_cast<size_t>(asym().param_index("c1"))],
               c2 = p[static_cast<size_t>(asym().param_index("c2"))];
  const auto lin = with(friction(), {{"c", (c1 + c2) / 2}, {"k1", p[static_cast<size_t>(asym().param_index("k1"))]}});
  ASSERT_EQ(asym().raw().n_states, friction().raw().n_states);
  for (int j = 0; j < asym().n_states(); ++j)
    ASSERT_EQ(std::string(asym()->state_names[j]), std::string(friction()->state_names[j]));
  const Eigen::MatrixXd E_lin = expected(friction(), lin, G);
  EXPECT_LE((E - E_lin).cwiseAbs().maxCoeff(), 1e-9 * E.cwiseAbs().maxCoeff()) << E << "\n\n" << E_lin;
  expect_matches_monte_carlo(E, monte_carlo(asym(), p, G, false, 400000, 12), "max law");
}

TEST(NonsmoothEquivalentLinearisation, SignAndAbsLawIsStatisticalLinearisationByMonteCarlo) {
  // F = c v + f0 sign(v) + c3 |v| v: E[v F]/σ² = c + f0 √(2/π)/σ + 2 c3 σ √(2/π). The jump's share
  // f0 √(2/π)/σ is invisible to the Jacobian (zero almost everywhere): Stein's form sees it.
  const auto p = with(friction(), {{"f0", 150}, {"c3", 800}});
  const Gauss G = gauss_of(friction(), p, 1.0);
  const Eigen::MatrixXd E = expected(friction(), p, G);
  expect_matches_monte_carlo(E, monte_carlo(friction(), p, G, true, 1000000, 13), "sign and abs law");
  // Closed form: the linear car with c' = the gain above has the same expected Jacobians. σ_v from
  // the law's own linearity: c3 = 1 adds 2 σ √(2/π) times what one unit of c adds.
  const Eigen::MatrixXd E0 = expected(friction(), with(friction(), {}), G);
  const Eigen::MatrixXd E1 = expected(friction(), with(friction(), {{"c3", 1}}), G) - E0;
  const Eigen::MatrixXd Ec = expected(friction(), with(friction(), {{"c", 1024}}), G) - E0;
  const double sigma = E1.norm() / Ec.norm() / (2 * std::sqrt(2 / M_PI));
  const double gain = 1023 + 150 * std::sqrt(2 / M_PI) / sigma + 2 * 800 * sigma * std::sqrt(2 / M_PI);
  const Eigen::MatrixXd E_lin = expected(friction(), with(friction(), {{"c", gain}}), G);
  EXPECT_LE((E - E_lin).cwiseAbs().maxCoeff(), 1e-9 * E.cwiseAbs().maxCoeff()) << E << "\n\n" << E_lin;
}

// ---- time-domain simulation across the kinks ----

TEST(NonsmoothSimulation, ReachedBumpStopAgreesAcrossStepSizesAndWithAFineReference) {
  const auto p = bump().defaults();
  const RoadSpec road;
  auto run = [&](double dt, double T, std::uint64_t seed) {
    SimOptions so;
    so.dt_s = dt;
    so.duration_s = T;
    so.seed = seed;
    const auto r = rms_simulation(bump(), p, road, so);
    EXPECT_TRUE(r.ok()) << r.message;
    return r;
  };
  const auto ref = run(2.5e-4, 1200, 3), a = run(2e-3, 300, 4), b = run(1e-3, 300, 5);
  for (size_t o = 0; o < 3; ++o) {
    for (const auto* r : {&a, &b})
      EXPECT_NEAR(r->rms[o], ref.rms[o], 1.5 * std::hypot(r->ci95[o], ref.ci95[o])) << "output " << o;
  }
  // ... and the stop is reached: on the same road the free suspension (gap 0.5 m) differs.
  SimOptions so;
  so.dt_s = 2.5e-4;
  so.duration_s = 1200;
  so.seed = 3;
  const auto free = rms_simulation(bump(), with(bump(), {{"gap", 0.5}}), road, so);
  double most = 0;
  for (size_t o = 0; o < 3; ++o) most = std::max(most, std::fabs(free.rms[o] - ref.rms[o]) / ref.ci95[o]);
  EXPECT_GT(most, 3.0) << "the bump stop changes some RMS by more than 3 half-widths";
}

TEST(NonsmoothSimulation, Rk4ConvergesAtSecondOrderAcrossTheBumpStopKinks) {
  // A deterministic road (sine dwell at the body mode, 0.05 m: the deflection crosses ±gap four
  // times a period): the first-harmonic amplitude against a 64× finer run, as the step halves.
  // Between kinks RK4 has order 4; across one the force is only Lipschitz (y'' jumps), so a step
  // that straddles it has a larger local error and the global order drops (docs/analysis.md gives
  // the measured orders, printed below). The smooth law (kb = 0) on the same run shows order 4.
  const std::vector<double> f = {1.3};
  auto mag = [&](const std::vector<double>& p, int steps) {
    FreqOptions o;
    o.amplitude_m = 0.05;
    o.steps_per_period = steps;
    o.dwell_settle_periods = 60;
    o.dwell_measure_periods = 10;
    const FreqResult r = freq_response(bump(), p, f, FreqMethod::SineDwell, o);
    EXPECT_TRUE(r.ok()) << r.message;
    return r.magnitude[1][0];
  };
  for (const bool stop : {true, false}) {
    const auto p = stop ? bump().defaults() : with(bump(), {{"kb", 0}});
    // 100 steps a period is the least the dwell takes here (h·max|λ| ≤ 0.5); below about 1e-7
    // relative the dwell's own measurement floor shows, so the steps stop at 800.
    const double ref = mag(p, 100 * 128);
    std::vector<double> err;
    for (int steps : {100, 200, 400, 800}) err.push_back(std::fabs(mag(p, steps) - ref));
    for (size_t k = 0; k + 1 < err.size(); ++k) {
      const double order = std::log2(err[k] / err[k + 1]);
      std::printf("%s: steps/period %d -> %d: error %.3e -> %.3e, observed order %.2f\n",
                  stop ? "bump stop" : "no stop", 100 << k, 200 << k, err[k], err[k + 1], order);
      if (stop) {
        EXPECT_GT(order, 1.5) << "at least second order across the kinks";
      } else if (err[k + 1] > 1e-10 * ref) {
        EXPECT_GT(order, 3.5) << "fourth order for the smooth law";
      }
    }
    if (stop) {
      EXPECT_LT(err.back(), 1e-5 * ref) << "800 steps a period: better than 1e-5";
    }
  }
}

}  // namespace
}  // namespace isd::codegen::test
