// Optima with known answers, reached by `isd optimize` at its DEFAULT settings (the GA, the
// multi-start refinement and its final Newton solve; docs/optimization.md) to 1e-6 in the
// parameters (#32). The references are independent of isd: each network is written out here by
// hand as a state-space model, its stationary variance is the Lyapunov equation solved by a dense
// Kronecker system (Eigen), and the optimum is either a closed form (Warburton's TMD, itself
// checked here against that variance) or this file's own dense scan and Newton polish.
#include "cli_fixture.h"
#include "isd/codegen/loader.h"
#include "isd/sim/analysis.h"

#include <Eigen/Dense>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace {

using isd::test::json_of;
using nlohmann::json;

// The stationary covariance P of ẋ = A x + B w (w white, unit intensity): A P + P Aᵀ + B Bᵀ = 0,
// as the dense system (I ⊗ A + A ⊗ I) vec P = −vec(B Bᵀ).
Eigen::MatrixXd lyapunov(const Eigen::MatrixXd& A, const Eigen::VectorXd& B) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd K(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      K.block(i * n, j * n, n, n) = A(i, j) * I + (i == j ? A : Eigen::MatrixXd::Zero(n, n));
  const Eigen::MatrixXd Q = B * B.transpose();
  const Eigen::VectorXd p = K.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n));
  return Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
}

// A 2-DOF structure relative to its base: primary m = 1, k = 1 (ω = 1); the device between the
// primary and either an absorber mass (TMD, mass μ) or a node tied to the base by an inerter
// (TID, inertance μ), spring μ f², damper 2 ζ μ f. States y, y2, ẏ, ẏ2.
enum class Device { Tmd, Tid };
enum class Excitation { Force, BaseAcceleration };

double drift_variance(Device dev, Excitation ex, double mu, double f, double z) {
  const double kd = mu * f * f, cd = 2 * z * mu * f;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A(0, 2) = 1, A(1, 3) = 1;
  // primary: ÿ = −y − kd (y − y2) − cd (ẏ − ẏ2) (+ input)
  A(2, 0) = -1 - kd, A(2, 1) = kd, A(2, 2) = -cd, A(2, 3) = cd;
  // device node (mass μ, or the inerter's inertance μ to the base): μ ÿ2 = kd (y − y2) + cd (ẏ − ẏ2)
  A(3, 0) = kd / mu, A(3, 1) = -kd / mu, A(3, 2) = cd / mu, A(3, 3) = -cd / mu;
  Eigen::VectorXd B = Eigen::VectorXd::Zero(4);
  if (ex == Excitation::Force) {
    B(2) = 1;
  } else {
    B(2) = -1;                          // the primary's inertial force
    if (dev == Device::Tmd) B(3) = -1;  // the absorber's; an inerter to the base has none
  }
  return lyapunov(A, B)(0, 0);
}

// Newton's method on a smooth function of positive variables, in their logarithms (so that one
// step size suits a damping ratio and a stiffness alike), by central differences, the Hessian's
// eigenvalues made positive and the step halved until F decreases: the reference minimiser of
// this file, from x (near the minimum: a dense scan's best point).
std::vector<double> newton_polish(const std::function<double(const std::vector<double>&)>& F, std::vector<double> x) {
  const size_t n = x.size();
  const auto Fy = [&](const Eigen::VectorXd& y) {
    std::vector<double> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = std::exp(y(static_cast<Eigen::Index>(i)));
    return F(v);
  };
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) y(static_cast<Eigen::Index>(i)) = std::log(x[i]);
  const double h = 1e-4;
  for (int it = 0; it < 60; ++it) {
    const Eigen::Index N = static_cast<Eigen::Index>(n);
    Eigen::VectorXd g(N);
    Eigen::MatrixXd H(N, N);
    const double f0 = Fy(y);
    for (Eigen::Index i = 0; i < N; ++i) {
      Eigen::VectorXd a = y, b = y;
      a(i) += h, b(i) -= h;
      const double fa = Fy(a), fb = Fy(b);
      g(i) = (fa - fb) / (2 * h);
      H(i, i) = (fa - 2 * f0 + fb) / (h * h);
      for (Eigen::Index j = 0; j < i; ++j) {
        Eigen::VectorXd pp = y, pm = y, mp = y, mm = y;
        pp(i) += h, pp(j) += h, pm(i) += h, pm(j) -= h;
        mp(i) -= h, mp(j) += h, mm(i) -= h, mm(j) -= h;
        H(i, j) = H(j, i) = (Fy(pp) - Fy(pm) - Fy(mp) + Fy(mm)) / (4 * h * h);
      }
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
    const Eigen::VectorXd lam = es.eigenvalues().cwiseAbs().cwiseMax(1e-12 * es.eigenvalues().cwiseAbs().maxCoeff());
    Eigen::VectorXd d = -(es.eigenvectors() * (es.eigenvectors().transpose() * g).cwiseQuotient(lam));
    double t = 1.0;
    while (t > 1e-6 && !(Fy(y + t * d) <= f0)) t *= 0.5;
    if (t <= 1e-6) break;  // no decrease left at the precision of F
    y += t * d;
    if ((t * d).cwiseAbs().maxCoeff() < 1e-12) break;
  }
  for (size_t i = 0; i < n; ++i) x[i] = std::exp(y(static_cast<Eigen::Index>(i)));
  return x;
}

// The white inputs of the two cases in separate networks: rms(OUT, IN) naming a signal input is not
// yet resolved to the input statements' names.
constexpr const char* kTmdForce = R"(network tmd_force_known
param m = 1
param k = 1
param mu = 0.05
param f = 0.9 [0.2, 1.5]
param zeta = 0.1 [0.005, 0.8]
mass floor x m
mass absorber xa mu*m
spring structure x ground k = k
spring tuning xa x k = mu*m*f^2*k/m
damper tuning_d xa x c = 2*zeta*mu*m*f*sqrt(k/m)
input wind x force white intensity = 1
output drift = disp(x)
)";

constexpr const char* kTmdBase = R"(network tmd_base_known
param m = 1
param k = 1
param mu = 0.05
param f = 0.9 [0.2, 1.5]
param zeta = 0.1 [0.005, 0.8]
mass floor x m
mass absorber xa mu*m
spring structure x base k = k
spring tuning xa x k = mu*m*f^2*k/m
damper tuning_d xa x c = 2*zeta*mu*m*f*sqrt(k/m)
input quake base acc white intensity = 1
output drift = disp(x) - disp(base)
)";

constexpr const char* kTid = R"(network tid_known
param m = 1
param k = 1
param beta = 0.1
param f = 0.9 [0.2, 1.5]
param zeta = 0.1 [0.005, 0.8]
mass floor x m
spring structure x base k = k
inerter tid_b n base b = beta*m
spring tid_k x n k = beta*m*f^2*k/m
damper tid_c x n c = 2*zeta*beta*m*f*sqrt(k/m)
input quake base acc white intensity = 1
output drift = disp(x) - disp(base)
)";

class KnownOptima : public isd::test::CliScratch {
 protected:
  KnownOptima() : CliScratch("known-optima") {}
  // One model cache in the build tree for every test of this program (each runs in its own
  // process): a network is compiled once, not once a test.
  isd::test::CliResult run(const std::string& args) const {
    return isd::test::run_isd(dir_, ISD_KNOWN_OPTIMA_CACHE, args);
  }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }
  json optimum(const std::string& args) const {
    const isd::test::CliResult r = run("optimize " + args + " --json");
    EXPECT_EQ(r.status, 0) << r.err;
    const json j = json_of(r);
    EXPECT_TRUE(j.value("converged", false)) << r.err;
    return j;
  }
};

// Warburton's H2 optimum for the primary's displacement under white force on it, and for its
// drift under white base acceleration (Warburton 1982, Earthquake Eng. Struct. Dyn. 10): first
// checked against the variance of this file (the closed form is its stationary point: its own
// Newton polish moves it by < 1e-8), then reached by `isd optimize` at its defaults.
void expect_warburton(const KnownOptima& t, Excitation ex, const std::function<json(const std::string&)>& optimum) {
  for (const double mu : {0.01, 0.05, 0.2, 1.0}) {
    const double f = ex == Excitation::Force ? std::sqrt(1 + mu / 2) / (1 + mu) : std::sqrt(1 - mu / 2) / (1 + mu);
    const double z = ex == Excitation::Force ? std::sqrt(mu * (1 + 0.75 * mu) / (4 * (1 + mu) * (1 + mu / 2)))
                                             : std::sqrt(mu * (1 - 0.25 * mu) / (4 * (1 + mu) * (1 - mu / 2)));
    const std::vector<double> ref = newton_polish(
        [&](const std::vector<double>& x) { return drift_variance(Device::Tmd, ex, mu, x[0], x[1]); }, {f, z});
    EXPECT_NEAR(ref[0], f, 1e-8 * f) << "mu " << mu;
    EXPECT_NEAR(ref[1], z, 1e-8 * z) << "mu " << mu;
    char args[200];
    std::snprintf(args, sizeof args, "tmd.isd --set mu=%.17g --objective 'rms(drift)'", mu);
    const json j = optimum(args);
    ASSERT_TRUE(j.contains("best")) << j.dump();
    EXPECT_NEAR(j["best"]["f"].get<double>(), f, 1e-6 * f) << "mu " << mu;
    EXPECT_NEAR(j["best"]["zeta"].get<double>(), z, 1e-6 * z) << "mu " << mu;
    // Signal inputs (`input … white`) have no exact covariance sensitivities yet: central differences.
    EXPECT_EQ(j["gradient"], "numeric");
    (void)t;
  }
}

TEST_F(KnownOptima, WarburtonTmdUnderWhiteForce) {
  write("tmd.isd", kTmdForce);
  expect_warburton(*this, Excitation::Force, [&](const std::string& a) { return optimum(a); });
}

TEST_F(KnownOptima, WarburtonTmdUnderWhiteBaseAcceleration) {
  write("tmd.isd", kTmdBase);
  expect_warburton(*this, Excitation::BaseAcceleration, [&](const std::string& a) { return optimum(a); });
}

// The tuned inerter damper (an inerter to the base in series with spring ∥ damper) under white base
// acceleration: no closed form here; the reference is this file's dense scan of the variance over
// the bounds, then its Newton polish.
TEST_F(KnownOptima, TunedInerterDamperUnderWhiteBaseAcceleration) {
  write("tid.isd", kTid);
  for (const double beta : {0.1, 0.5}) {
    const auto V = [&](const std::vector<double>& x) {
      return drift_variance(Device::Tid, Excitation::BaseAcceleration, beta, x[0], x[1]);
    };
    std::vector<double> best{0.9, 0.1};
    double vbest = INFINITY;
    for (int i = 0; i <= 130; ++i)
      for (int j = 0; j <= 80; ++j) {
        const std::vector<double> x{0.2 + 1.3 * i / 130.0, 0.005 + 0.795 * j / 80.0};
        const double v = V(x);
        if (v > 0 && v < vbest) vbest = v, best = x;
      }
    const std::vector<double> ref = newton_polish(V, best);
    ASSERT_LE(V(ref), vbest);
    char args[200];
    std::snprintf(args, sizeof args, "tid.isd --set beta=%.17g --objective 'rms(drift)'", beta);
    const json j = optimum(args);
    ASSERT_TRUE(j.contains("best")) << j.dump();
    EXPECT_NEAR(j["best"]["f"].get<double>(), ref[0], 1e-6 * ref[0]) << "beta " << beta;
    EXPECT_NEAR(j["best"]["zeta"].get<double>(), ref[1], 1e-6 * ref[1]) << "beta " << beta;
  }
}

// The literature's strut k ∥ (k1 — c) ∥ b on the quarter car (networks/lit_qc_s_kd_b.isd) under the
// white road velocity, J1 = rms(BA), at two static stiffnesses. States relative to the road
// displacement q: a = zs − q, b = zu − q, m = zm − q (the massless node between k1 and c), żs, żu;
// q̇ = w. The reference: a dense scan over the bounds (log-spaced in c and k1), then Newton.
double strut_ba_variance(double k, double c, double b, double k1) {
  const double ms = 250, mu = 35, kt = 150000;
  // M [z̈s; z̈u] = F with M = [[ms + b, −b], [−b, mu + b]]
  Eigen::Matrix2d M;
  M << ms + b, -b, -b, mu + b;
  const Eigen::Matrix2d Mi = M.inverse();
  // F (rows: sprung, unsprung) as a linear map of [a, b, m]: the spring k (zs − zu), k1 (zs − zm),
  // the tyre kt (zu − q).
  Eigen::Matrix<double, 2, 3> Fp;
  Fp << -k - k1, k, k1, k + k1, -k - kt, -k1;
  const Eigen::Matrix<double, 2, 3> acc = Mi * Fp;
  // states [a, b, m, żs, żu]
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(5, 5);
  A(0, 3) = 1, A(1, 4) = 1;
  // ṁ = żu + (k1/c)(a − m)
  A(2, 4) = 1, A(2, 0) = k1 / c, A(2, 2) = -k1 / c;
  A.block(3, 0, 2, 3) = acc;
  Eigen::VectorXd B = Eigen::VectorXd::Zero(5);
  B(0) = B(1) = B(2) = -1;
  const Eigen::MatrixXd P = lyapunov(A, B);
  const Eigen::RowVectorXd C = A.row(3);  // BA = z̈s
  return (C * P * C.transpose())(0, 0);
}

TEST_F(KnownOptima, LiteratureStrutAtTwoStiffnesses) {
  const std::string net = std::string(ISD_NETWORKS_DIR) + "/lit_qc_s_kd_b.isd";
  for (const double k : {30000.0, 60000.0}) {
    // x = (c, b, k1) as the file orders its bounds: c [100, 20000], b [0, 1000], k1 [100, 500000]
    const auto V = [&](const std::vector<double>& x) { return strut_ba_variance(k, x[0], x[1], x[2]); };
    std::vector<double> best;
    double vbest = INFINITY;
    for (int i = 0; i <= 24; ++i)
      for (int j = 0; j <= 24; ++j)
        for (int l = 0; l <= 24; ++l) {
          const std::vector<double> x{100 * std::pow(200.0, i / 24.0), 1000.0 * j / 24.0,
                                      100 * std::pow(5000.0, l / 24.0)};
          const double v = V(x);
          if (v > 0 && v < vbest) vbest = v, best = x;
        }
    ASSERT_FALSE(best.empty());
    ASSERT_GT(best[1], 0.0) << "the reference optimum has an inerter (an interior optimum)";
    const std::vector<double> ref = newton_polish(V, best);
    ASSERT_LE(V(ref), vbest);
    char args[300];
    std::snprintf(args, sizeof args, "'%s' --set k=%.17g --f0 0 --objective 'rms(BA)'", net.c_str(), k);
    const json j = optimum(args);
    ASSERT_TRUE(j.contains("best")) << j.dump();
    EXPECT_NEAR(j["best"]["c"].get<double>(), ref[0], 1e-6 * ref[0]) << "k " << k;
    EXPECT_NEAR(j["best"]["b"].get<double>(), ref[1], 1e-6 * ref[1]) << "k " << k;
    EXPECT_NEAR(j["best"]["k1"].get<double>(), ref[2], 1e-6 * ref[2]) << "k " << k;
    // The damper alone (k1 at its upper bound, no inerter) is a layout the strut contains: the
    // optimum must beat it (defaults once stopped at 2.5265 against its 2.5187, #32).
    EXPECT_LT(V(ref), V({ref[0], 0.0, 500000.0}));
  }
}

// The half car (networks/half_car.isd: a pitch-plane body on two struts, the rear road the front one
// delayed by l/speed). First the exact several-input derivatives (the adjoint Lyapunov route) of
// its objective's outputs against central differences at the optimum and off it, for every strut
// parameter; then the optimum of rms(BA) + rms(PA) over the two dampers: the reference is this
// file's dense scan of isd's covariance through the library and its Newton polish.
TEST_F(KnownOptima, HalfCarDampers) {
  isd::codegen::LoadOptions lo;
  lo.cache_dir = ISD_KNOWN_OPTIMA_CACHE;
  lo.want_derived = false;  // the model alone: no symbolic transfer functions
  const isd::codegen::LoadedNetwork net =
      isd::codegen::load_network(std::string(ISD_NETWORKS_DIR) + "/half_car.isd", lo);
  const isd::Model& m = net.model;
  std::vector<double> p0(m->param_default, m->param_default + m->n_params);
  const auto index = [&](const std::string& name) {
    for (int i = 0; i < m->n_params; ++i)
      if (m->param_names[i] == name) return i;
    ADD_FAILURE() << "no parameter " << name;
    return 0;
  };
  const auto output = [&](const std::string& name) {
    for (int i = 0; i < m->n_outputs; ++i)
      if (m->output_names[i] == name) return static_cast<size_t>(i);
    ADD_FAILURE() << "no output " << name;
    return size_t{0};
  };
  const isd::sim::RoadSpec road;  // the CLI's default road
  const int fc = index("front.c"), rc = index("rear.c");
  const size_t ba = output("BA"), pa = output("PA");
  const auto J = [&](const std::vector<double>& x) {
    std::vector<double> p = p0;
    p[static_cast<size_t>(fc)] = x[0], p[static_cast<size_t>(rc)] = x[1];
    const isd::sim::RmsResult r = isd::sim::rms_covariance(m, p, road);
    return r.ok() ? r.rms[ba] + r.rms[pa] : INFINITY;
  };
  std::vector<double> best;
  double jbest = INFINITY;
  for (int i = 1; i <= 30; ++i)
    for (int j = 1; j <= 30; ++j) {
      const std::vector<double> x{100.0 * i, 100.0 * j};
      const double v = J(x);
      if (v < jbest) jbest = v, best = x;
    }
  ASSERT_FALSE(best.empty());
  const std::vector<double> ref = newton_polish(J, best);
  ASSERT_LE(J(ref), jbest);

  // The derivatives, at the optimum and at an inerter-carrying design off it.
  for (const bool off : {false, true}) {
    std::vector<double> p = p0;
    p[static_cast<size_t>(fc)] = ref[0], p[static_cast<size_t>(rc)] = ref[1];
    if (off) p[static_cast<size_t>(index("front.b"))] = 120, p[static_cast<size_t>(index("rear.b"))] = 80;
    std::vector<int> wrt;
    for (const char* n : {"front.k", "front.c", "front.b", "rear.k", "rear.c", "rear.b"}) wrt.push_back(index(n));
    const isd::sim::RmsGradient g = isd::sim::rms_covariance_gradient(m, p, road, wrt);
    ASSERT_TRUE(g.ok()) << g.value.message;
    for (size_t w = 0; w < wrt.size(); ++w) {
      const size_t k = static_cast<size_t>(wrt[w]);
      const double h = 1e-4 * std::max(std::fabs(p[k]), 1.0);
      const auto central = [&](double step) {
        std::vector<double> a = p, b = p;
        a[k] += step, b[k] -= step;
        const auto ra = isd::sim::rms_covariance(m, a, road), rb = isd::sim::rms_covariance(m, b, road);
        return std::vector<double>{(ra.rms[ba] - rb.rms[ba]) / (2 * step), (ra.rms[pa] - rb.rms[pa]) / (2 * step)};
      };
      if (p[k] - h < 0) continue;  // a one-sided point (b = 0): the derivative there is checked off it
      const std::vector<double> d1 = central(h), d2 = central(h / 2);
      const size_t outs[2] = {ba, pa};
      for (int o = 0; o < 2; ++o) {
        const double fd = (4 * d2[static_cast<size_t>(o)] - d1[static_cast<size_t>(o)]) / 3;
        const double got = g.d_rms[outs[o] * wrt.size() + w];
        EXPECT_NEAR(got, fd, 1e-6 * std::fabs(fd) + 1e-9 * g.value.rms[outs[o]] / std::max(std::fabs(p[k]), 1.0))
            << m->output_names[outs[o]] << " by " << m->param_names[k] << (off ? " (with inerters)" : "");
      }
    }
  }

  const json j = optimum(std::string("'") + ISD_NETWORKS_DIR +
                         "/half_car.isd' --variables front.c,rear.c --objective 'rms(BA) + rms(PA)'");
  ASSERT_TRUE(j.contains("best")) << j.dump();
  EXPECT_NEAR(j["best"]["front.c"].get<double>(), ref[0], 1e-6 * ref[0]);
  EXPECT_NEAR(j["best"]["rear.c"].get<double>(), ref[1], 1e-6 * ref[1]);
  EXPECT_EQ(j["gradient"], "exact");
}

}  // namespace
