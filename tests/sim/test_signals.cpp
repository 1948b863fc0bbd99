// Signal inputs (issue #30, isd/sim/signals.h): the covariance under white force and white base
// acceleration against Warburton's closed-form H2 optima of a tuned mass damper, a Kanai–Tajimi
// excited shear building against an augmented Lyapunov equation solved here by the Kronecker
// route, the refusal of non-stationary outputs, and the simulation of deterministic inputs against
// an ODE integrated here and against |G(jω)|.
#include "kronecker_oracle.h"
#include "scratch_dir.h"
#include "isd/codegen/loader.h"
#include "isd/sim/analysis.h"
#include "isd/sim/inputs.h"
#include "isd/sim/signals.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

using namespace isd::sim;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

const isd::codegen::LoadedNetwork& load_text(const std::string& name, const std::string& text) {
  static std::map<std::string, isd::codegen::LoadedNetwork> loaded;
  auto it = loaded.find(name);
  if (it == loaded.end()) {
    const fs::path path = isd::test::scratch_dir() / (name + ".isd");
    std::ofstream(path) << text;
    isd::codegen::LoadOptions o;
    o.cache_dir = (isd::test::scratch_dir() / "cache").string();
    it = loaded.emplace(name, isd::codegen::load_network(path.string(), o)).first;
  }
  return it->second;
}

int output(const isd::Model& m, const std::string& name) {
  const int o = m.output_index(name);
  EXPECT_GE(o, 0) << name;
  return o;
}

RoadSpec with(const InputSet& set) {
  RoadSpec r;
  r.signals = std::make_shared<InputSet>(set);
  return r;
}

SignalInput white(int quantity, double intensity, std::vector<double> num = {1.0}, std::vector<double> den = {1.0}) {
  SignalInput s;
  s.name = "w";
  s.quantity = quantity;
  s.slot = 0;
  s.kind = SignalKind::White;
  s.intensity = intensity;
  s.num = std::move(num);
  s.den = std::move(den);
  return s;
}

const char* kTmd = R"(network tmd
param m = 1000
param k = 4e5
param mu = 0.05
param f = 0.96
param zeta = 0.1
mass floor x m
mass absorber xa mu*m
spring structure x BASE k = k
spring tuning xa x k = mu*m*(f^2)*k/m
damper tuning_d xa x c = 2*zeta*mu*m*f*(k/m)^(1/2)
INPUT
output drift = disp(x) - disp(BASEDISP)
output stroke = disp(xa) - disp(x)
output disp_floor = disp(x)
output acc_floor = acc(x)
)";

std::string tmd_text(bool base) {
  std::string t = kTmd;
  const auto put = [&](const std::string& a, const std::string& b) { t.replace(t.find(a), a.size(), b); };
  put("BASE", base ? "base" : "ground");
  put("INPUT", base ? "input quake base acc white intensity = 0.1" : "input wind x force white intensity = 1e4");
  put("BASEDISP", base ? "base" : "ground");
  return t;
}

/// Golden-section minimum of a unimodal g on [a, b].
double golden(const std::function<double(double)>& g, double a, double b) {
  const double r = (std::sqrt(5.0) - 1) / 2;
  double c = b - r * (b - a), d = a + r * (b - a), gc = g(c), gd = g(d);
  for (int i = 0; i < 80; ++i) {
    if (gc < gd)
      b = d, d = c, gd = gc, c = b - r * (b - a), gc = g(c);
    else
      a = c, c = d, gc = gd, d = a + r * (b - a), gd = g(d);
  }
  return 0.5 * (a + b);
}

/// The (f, ζ) minimising an output's RMS by alternating golden sections (the H2 optimum is a
/// smooth interior minimum in both).
std::pair<double, double> optimum(const isd::Model& m, const RoadSpec& road, int out) {
  std::vector<double> p = m.defaults();  // m k mu f zeta
  const auto rms_at = [&](double f, double z) {
    p[3] = f, p[4] = z;
    const RmsResult r = rms_covariance(m, p, road);
    EXPECT_TRUE(r.ok()) << r.message;
    return r.rms[static_cast<size_t>(out)];
  };
  double f = 0.95, z = 0.1;
  for (int it = 0; it < 12; ++it) {
    f = golden([&](double x) { return rms_at(x, z); }, 0.8, 1.1);
    z = golden([&](double x) { return rms_at(f, x); }, 0.01, 0.4);
  }
  return {f, z};
}

TEST(SignalCovariance, WarburtonTmdUnderWhiteForce) {
  const auto& net = load_text("tmd_force", tmd_text(false));
  const isd::Model& m = net.model;
  const RoadSpec road = with(InputSet{{white(3, 1e4)}});
  const double mu = 0.05;
  const double f_ref = std::sqrt(1 + mu / 2) / (1 + mu);
  const double z_ref = std::sqrt(mu * (1 + 3 * mu / 4) / (4 * (1 + mu) * (1 + mu / 2)));
  const auto [f, z] = optimum(m, road, output(m, "disp_floor"));
  EXPECT_NEAR(f, f_ref, 2e-4) << "f = " << f << " vs Warburton " << f_ref;
  EXPECT_NEAR(z, z_ref, 1e-3) << "zeta = " << z << " vs Warburton " << z_ref;
}

TEST(SignalCovariance, WarburtonTmdUnderWhiteBaseAcceleration) {
  const auto& net = load_text("tmd_base", tmd_text(true));
  const isd::Model& m = net.model;
  const RoadSpec road = with(InputSet{{white(2, 0.1)}});
  const double mu = 0.05;
  const double f_ref = std::sqrt(1 - mu / 2) / (1 + mu);
  const double z_ref = std::sqrt(mu * (1 - mu / 4) / (4 * (1 + mu) * (1 - mu / 2)));
  const auto [f, z] = optimum(m, road, output(m, "drift"));
  EXPECT_NEAR(f, f_ref, 2e-4) << "f = " << f << " vs Warburton " << f_ref;
  EXPECT_NEAR(z, z_ref, 1e-3) << "zeta = " << z << " vs Warburton " << z_ref;
}

TEST(SignalCovariance, RefusesRandomWalksAndWhiteOutputs) {
  const auto& net = load_text("tmd_base", tmd_text(true));
  const isd::Model& m = net.model;
  const RmsResult r = rms_covariance(m, m.defaults(), with(InputSet{{white(2, 0.1)}}));
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.refused.size(), static_cast<size_t>(m.n_outputs()));
  EXPECT_TRUE(std::isnan(r.rms[static_cast<size_t>(output(m, "disp_floor"))]));
  EXPECT_NE(r.refused[static_cast<size_t>(output(m, "disp_floor"))].find("random walk"), std::string::npos);
  EXPECT_TRUE(std::isfinite(r.rms[static_cast<size_t>(output(m, "drift"))]));
  EXPECT_TRUE(std::isfinite(r.rms[static_cast<size_t>(output(m, "stroke"))]));
  // Absolute acceleration under white base acceleration reads white noise (through the spring it
  // does not: the floor's acceleration is smooth) — it is finite.
  EXPECT_TRUE(std::isfinite(r.rms[static_cast<size_t>(output(m, "acc_floor"))]));
  // The simulation refuses the same output by the same test.
  SimOptions so;
  so.duration_s = 20;
  so.transient_s = 1;
  const RmsResult s = rms_simulation(m, m.defaults(), with(InputSet{{white(2, 0.1)}}), so);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_TRUE(std::isnan(s.rms[static_cast<size_t>(output(m, "disp_floor"))]));
  EXPECT_TRUE(std::isfinite(s.rms[static_cast<size_t>(output(m, "drift"))]));
}

TEST(SignalCovariance, RefusesAnUndampedModeTheInputReaches) {
  const auto& net = load_text("tmd_force", tmd_text(false));
  const isd::Model& m = net.model;
  std::vector<double> p = m.defaults();
  p[4] = 0;  // no damping anywhere
  const RmsResult r = rms_covariance(m, p, with(InputSet{{white(3, 1e4)}}));
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_FALSE(r.refused.empty());
  for (int o = 0; o < m.n_outputs(); ++o) {
    EXPECT_TRUE(std::isnan(r.rms[static_cast<size_t>(o)])) << m->output_names[o];
    EXPECT_NE(r.refused[static_cast<size_t>(o)].find("undamped mode"), std::string::npos)
        << r.refused[static_cast<size_t>(o)];
  }
}

/// The trust bound of the signal inputs' covariance (the one every covariance route has): an
/// undamped structure whose only damping is a lighter and lighter absorber makes the Lyapunov
/// operator ill-conditioned. Each output is either right to the trusted tolerance against the
/// Kronecker system solved in binary128 here, or refused with the reason — never a wrong number.
TEST(SignalCovariance, EveryVarianceIsTrustedToItsToleranceOrRefused) {
  const auto& net = load_text("tmd_force", tmd_text(false));
  const isd::Model& m = net.model;
  const double M = 1000, K = 4e5, mu = 0.05, f = 0.96, S = 1e4;
  for (const double zeta : {0.1, 1e-4, 1e-8, 1e-11}) {
    std::vector<double> p = m.defaults();  // m k mu f zeta
    p[4] = zeta;
    const RmsResult r = rms_covariance(m, p, with(InputSet{{white(3, S)}}));
    SCOPED_TRACE("zeta = " + std::to_string(zeta));
    // States x, v, xa, va: the structure undamped, the absorber's spring and damper to it.
    const double ma = mu * M, kt = mu * f * f * K, ct = 2 * zeta * mu * M * f * std::sqrt(K / M);
    const std::vector<double> A = {0, 1, 0, 0, -(K + kt) / M, -ct / M, kt / M,   ct / M,
                                   0, 0, 0, 1, kt / ma,       ct / ma, -kt / ma, -ct / ma};
    std::vector<double> Q(16, 0.0);
    Q[5] = S / (M * M);
    const std::vector<__float128> X = isd::test::kronecker_lyapunov<__float128>(4, A, Q);
    const double var_x = static_cast<double>(X[0]);
    const double var_stroke = static_cast<double>(X[10] - 2 * X[2] + X[0]);
    if (!r.ok()) {  // the whole answer refused: it must say why
      EXPECT_FALSE(r.message.empty());
      continue;
    }
    for (const auto& [name, exact] : {std::pair<const char*, double>{"disp_floor", var_x}, {"stroke", var_stroke}}) {
      const size_t o = static_cast<size_t>(output(m, name));
      if (!r.refused.empty() && !r.refused[o].empty()) {
        EXPECT_TRUE(std::isnan(r.rms[o])) << name;
        continue;
      }
      EXPECT_NEAR(r.rms[o] * r.rms[o], exact, 2e-8 * exact) << name;
    }
    if (zeta == 0.1) {  // well conditioned: both trusted (acc_floor reads the white force itself: refused)
      EXPECT_TRUE(r.refused.empty() || r.refused[static_cast<size_t>(output(m, "stroke"))].empty());
      EXPECT_TRUE(r.refused.empty() || r.refused[static_cast<size_t>(output(m, "disp_floor"))].empty());
    }
  }
}

/// A model with force inputs and no road, analysed without its signals: every single-road route
/// refuses it by name (they would read its one force as a road's q, q', q'' and write past its
/// input arrays), and with its signals the equivalent linearisation of the linear model is its
/// covariance.
TEST(SignalCovariance, AForceOnlyModelWithoutItsSignalsIsRefusedNotMisread) {
  const auto& net = load_text("tmd_force", tmd_text(false));
  const isd::Model& m = net.model;
  ASSERT_EQ(m->n_roads, 0);
  ASSERT_GT(m->n_forces, 0);
  const std::vector<double> p = m.defaults();
  SimOptions so;
  so.duration_s = 1;
  for (const RmsResult& r : {rms_covariance(m, p, RoadSpec{}), rms_covariance_gradient(m, p, RoadSpec{}).value,
                             rms_equivalent_linearization(m, p, RoadSpec{}), rms_simulation(m, p, RoadSpec{}, so),
                             simulate(m, p, RoadSpec{}, so).rms}) {
    EXPECT_EQ(r.status, Status::Unsupported);
    EXPECT_NE(r.message.find("no road, only force inputs"), std::string::npos) << r.message;
  }
  const RoadSpec road = with(InputSet{{white(3, 1e4)}});
  const RmsResult c = rms_covariance(m, p, road), e = rms_equivalent_linearization(m, p, road);
  ASSERT_TRUE(c.ok() && e.ok()) << c.message << e.message;
  EXPECT_EQ(e.method, RmsMethod::EquivalentLinearization);
  for (size_t o = 0; o < c.rms.size(); ++o) {
    if (std::isfinite(c.rms[o])) {
      EXPECT_EQ(e.rms[o], c.rms[o]);
    }
  }
}

/// The single-degree TMD under white force: closed form of the primary alone as a check of the
/// intensity convention (absorber mass → 0 leaves m, k plus a vanishing absorber... so use a
/// damped primary instead): x of m ẍ + c ẋ + k x = F, S_F two-sided: var x = S_F π/(k c)·… —
/// here σ_x² = S/(2 k c) (E[F(t)F(t+τ)] = S δ(τ)).
TEST(SignalCovariance, WhiteForceOnDampedMassMatchesClosedForm) {
  const auto& net = load_text("msd", R"(network msd
param m = 10
param k = 4000
param c = 60
mass body x m
spring s x ground k = k
damper d x ground c = c
input push x force white intensity = 2
output x = disp(x)
output v = vel(x)
)");
  const isd::Model& m = net.model;
  const RmsResult r = rms_covariance(m, m.defaults(), with(InputSet{{white(3, 2.0)}}));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.rms[0], std::sqrt(2.0 / (2 * 4000 * 60)), 1e-12);
  EXPECT_NEAR(r.rms[1], std::sqrt(2.0 / (2 * 10 * 60)), 1e-12);
}

/// Kanai–Tajimi ground acceleration on a three-storey shear building, against the Lyapunov
/// equation of the hand-built augmented system in relative coordinates, solved by the Kronecker
/// product (an independent route from the Schur solver and the cancellation of the integrators).
TEST(SignalCovariance, KanaiTajimiShearBuildingMatchesAugmentedLyapunov) {
  const auto& net = load_text("building", R"(network building
param m = 2e5
param k = 2e8
param c = 1.2e6
mass f1 x1 m
mass f2 x2 m
mass f3 x3 m
spring k1 x1 base k = k
spring k2 x2 x1 k = k
spring k3 x3 x2 k = k
damper c1 x1 base c = c
damper c2 x2 x1 c = c
damper c3 x3 x2 c = c
input quake base acc white intensity = 0.02 filter = (2*0.6*15.6*s + 15.6^2)/(s^2 + 2*0.6*15.6*s + 15.6^2)
output d1 = disp(x1) - disp(base)
output d2 = disp(x2) - disp(x1)
output d3 = disp(x3) - disp(x2)
output top = disp(x3)
output a3 = acc(x3)
)");
  const isd::Model& m = net.model;
  const double wg = 15.6, zg = 0.6, S0 = 0.02, mass = 2e5, k = 2e8, c = 1.2e6;
  SignalInput kt = white(2, S0, {wg * wg, 2 * zg * wg}, {wg * wg, 2 * zg * wg, 1.0});
  const RmsResult r = rms_covariance(m, m.defaults(), with(InputSet{{kt}}));
  ASSERT_TRUE(r.ok()) << r.message;
  // Reference: z = [y1 y2 y3 ẏ1 ẏ2 ẏ3 g ġ] with y relative to the base, ẍ_g = wg² g + 2 zg wg ġ,
  // g̈ = −wg² g − 2 zg wg ġ + w.
  Eigen::Matrix3d K, Cd, M = mass * Eigen::Matrix3d::Identity();
  K << 2 * k, -k, 0, -k, 2 * k, -k, 0, -k, k;
  Cd = K * (c / k);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(8, 8);
  Eigen::VectorXd G = Eigen::VectorXd::Zero(8);
  F.block(0, 3, 3, 3) = Eigen::Matrix3d::Identity();
  F.block(3, 0, 3, 3) = -M.inverse() * K;
  F.block(3, 3, 3, 3) = -M.inverse() * Cd;
  for (int i = 0; i < 3; ++i) F(3 + i, 6) = -wg * wg, F(3 + i, 7) = -2 * zg * wg;
  F(6, 7) = 1;
  F(7, 6) = -wg * wg;
  F(7, 7) = -2 * zg * wg;
  G(7) = 1;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(8, 8);
  Eigen::MatrixXd L(64, 64);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) L.block(8 * i, 8 * j, 8, 8) = F(i, j) * I + (i == j ? F : Eigen::MatrixXd::Zero(8, 8));
  const Eigen::MatrixXd Q = S0 * G * G.transpose();
  const Eigen::VectorXd vp = L.fullPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), 64));
  const Eigen::Map<const Eigen::MatrixXd> P(vp.data(), 8, 8);
  const double d1 = std::sqrt(P(0, 0)), d2 = std::sqrt(P(1, 1) - 2 * P(0, 1) + P(0, 0)),
               d3 = std::sqrt(P(2, 2) - 2 * P(1, 2) + P(1, 1));
  EXPECT_NEAR(r.rms[0] / d1, 1.0, 1e-9) << r.rms[0] << " vs " << d1;
  EXPECT_NEAR(r.rms[1] / d2, 1.0, 1e-9) << r.rms[1] << " vs " << d2;
  EXPECT_NEAR(r.rms[2] / d3, 1.0, 1e-9) << r.rms[2] << " vs " << d3;
  // Absolute displacement: a random walk (refused). The absolute roof acceleration ÿ3 + ẍ_g is
  // the storey's spring and damper force over the mass: the white part of ẍ_g cancels, finite.
  EXPECT_TRUE(std::isnan(r.rms[3]));
  EXPECT_NE(r.refused[3].find("random walk"), std::string::npos) << r.refused[3];
  Eigen::VectorXd h = Eigen::VectorXd::Zero(8);
  h(1) = k / mass, h(2) = -k / mass, h(4) = c / mass, h(5) = -c / mass;
  const double a3 = std::sqrt(h.dot(P * h));
  EXPECT_NEAR(r.rms[4] / a3, 1.0, 1e-9) << r.rms[4] << " vs " << a3;
}

// ---- deterministic inputs --------------------------------------------------------------------

const char* kSdof = R"(network sdof
param m = 250
param k = 16000
param c = 1000
mass body x m
spring s x road k = k
damper d x road c = c
input bump road disp bump height = 0.05 duration = 0.2 at = 0.3
output x = disp(x)
output a = acc(x)
)";

/// m ẍ = −k(x − q) − c(ẋ − q̇), integrated here by RK4 at a step of dt/50 with the signal's own
/// (q, q̇) given by `q`; a fine step that holds one of `kinks` is split there.
std::vector<double> reference(const std::function<void(double, double&, double&)>& q, double T, double dt,
                              std::vector<double> kinks) {
  const double m = 250, k = 16000, c = 1000;
  const int sub = 50;
  const double h = dt / sub;
  double x = 0, v = 0;
  std::vector<double> out;
  const auto f = [&](double t, double xx, double vv, double& dx, double& dv) {
    double qq, qd;
    q(t, qq, qd);
    dx = vv;
    dv = (-k * (xx - qq) - c * (vv - qd)) / m;
  };
  // The signal is read 1e-9 of the step inside its ends, so that a kink on a step's end is seen
  // from the step's own side.
  const auto step = [&](double t, double hh) {
    double k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
    f(t + 1e-9 * hh, x, v, k1x, k1v);
    f(t + hh / 2, x + hh / 2 * k1x, v + hh / 2 * k1v, k2x, k2v);
    f(t + hh / 2, x + hh / 2 * k2x, v + hh / 2 * k2v, k3x, k3v);
    f(t + hh - 1e-9 * hh, x + hh * k3x, v + hh * k3v, k4x, k4v);
    x += hh / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += hh / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  };
  std::sort(kinks.begin(), kinks.end());
  size_t next = 0;
  const auto steps = static_cast<long>(std::llround(T / dt));
  for (long s = 0; s < steps; ++s) {
    out.push_back(x);
    for (int j = 0; j < sub; ++j) {
      const double t = (static_cast<double>(s) * sub + j) * h, te = t + h;
      double t0 = t;
      while (next < kinks.size() && kinks[next] < te) {
        if (kinks[next] > t0) step(t0, kinks[next] - t0), t0 = kinks[next];
        ++next;
      }
      step(t0, te - t0);
    }
  }
  return out;
}

TEST(SignalSimulation, BumpMatchesAnIndependentOde) {
  const auto& net = load_text("sdof", kSdof);
  const isd::Model& m = net.model;
  SignalInput b;
  b.name = "bump";
  b.kind = SignalKind::Bump;
  b.amplitude = 0.05, b.duration = 0.2, b.at = 0.3;
  SimOptions so;
  so.duration_s = 3;
  so.dt_s = 1e-3;
  const SignalHistory h = simulate_signals(m, m.defaults(), RoadSpec{}, InputSet{{b}}, so);
  ASSERT_TRUE(h.rms.ok()) << h.rms.message;
  const auto ref = reference(
      [](double t, double& q, double& qd) {
        q = qd = 0;
        if (t >= 0.3 && t <= 0.5)
          q = 0.05 * std::sin(kPi * (t - 0.3) / 0.2), qd = 0.05 * kPi / 0.2 * std::cos(kPi * (t - 0.3) / 0.2);
      },
      3, 1e-3, {0.3, 0.5});
  ASSERT_EQ(h.y[0].size(), ref.size());
  double peak = 0, err = 0;
  for (size_t i = 0; i < ref.size(); ++i)
    peak = std::max(peak, std::fabs(ref[i])), err = std::max(err, std::fabs(h.y[0][i] - ref[i]));
  // RK4 at dt = 1e-3 on pieces without kinks: far below 1e-7 of the peak.
  EXPECT_LT(err, 1e-7 * peak) << "max error " << err << " of a peak " << peak;
  EXPECT_NEAR(h.peak[0], peak, 1e-7 * peak);
}

TEST(SignalSimulation, TableProfileInDistanceMatchesAnIndependentOde) {
  const auto& net = load_text("sdof", kSdof);
  const isd::Model& m = net.model;
  // A measured-like profile: 41 samples every 0.5 m of a kerb ramp and a dip, at 7.3 m/s.
  std::vector<double> xs, hs;
  for (int i = 0; i <= 40; ++i) {
    const double x = 0.5 * i;
    xs.push_back(x);
    hs.push_back(x < 3 ? 0 : x < 4 ? 0.04 * (x - 3) : x < 9 ? 0.04 : x < 9.5 ? -0.02 : 0.01 * std::sin(x));
  }
  SignalInput t;
  t.name = "profile";
  t.kind = SignalKind::Table;
  for (double x : xs) t.table_t.push_back(x / 7.3);  // kinks off the grid of dt: the steps split there
  t.table_v = hs;
  SimOptions so;
  so.duration_s = 2;
  so.dt_s = 1e-3;
  const SignalHistory h = simulate_signals(m, m.defaults(), RoadSpec{}, InputSet{{t}}, so);
  ASSERT_TRUE(h.rms.ok()) << h.rms.message;
  const auto ref = reference(
      [&](double tt, double& q, double& qd) {
        const double x = tt * 7.3;
        size_t j = 1;
        while (j + 1 < xs.size() && xs[j] < x) ++j;
        const double s = (hs[j] - hs[j - 1]) / (xs[j] - xs[j - 1]);
        q = hs[j - 1] + s * (x - xs[j - 1]);
        qd = s * 7.3;
      },
      2, 1e-3, t.table_t);
  double peak = 0, err = 0;
  for (size_t i = 0; i < ref.size(); ++i)
    peak = std::max(peak, std::fabs(ref[i])), err = std::max(err, std::fabs(h.y[0][i] - ref[i]));
  // Every sample is a kink; both integrations break there, so they agree to RK4's accuracy.
  EXPECT_LT(err, 1e-7 * peak) << "max error " << err << " of a peak " << peak;
  // A run longer than the table is refused.
  so.duration_s = 5;
  EXPECT_THROW(simulate_signals(m, m.defaults(), RoadSpec{}, InputSet{{t}}, so), std::invalid_argument);
}

TEST(SignalSimulation, HarmonicSteadyStateMatchesTheFrequencyResponse) {
  const auto& net = load_text("sdof", kSdof);
  const isd::Model& m = net.model;
  const double f = 2.1, A = 0.01;
  SignalInput hm;
  hm.name = "shaker";
  hm.kind = SignalKind::Harmonic;
  hm.amplitude = A, hm.frequency = f;
  const InputSet set{{hm}};
  const InputResponses g = input_responses(m, m.defaults(), with(set), {f});
  const double mag = std::abs(g.h[0][0][0]);
  const double w = 2 * kPi * f, mm = 250, k = 16000, c = 1000;
  EXPECT_NEAR(mag, std::sqrt((k * k + c * c * w * w) / ((k - mm * w * w) * (k - mm * w * w) + c * c * w * w)), 1e-12);
  SimOptions so;
  so.duration_s = 20;
  so.dt_s = 1e-3;
  const SignalHistory h = simulate_signals(m, m.defaults(), RoadSpec{}, set, so);
  ASSERT_TRUE(h.rms.ok()) << h.rms.message;
  double amp = 0;  // over the last 5 s (the transient e^{−ζωt} is gone)
  for (size_t i = h.t.size() - 5000; i < h.t.size(); ++i) amp = std::max(amp, std::fabs(h.y[0][i]));
  EXPECT_NEAR(amp / A, mag, 1e-4 * mag);
}

TEST(SignalSimulation, StepInDisplacementThroughADamperIsRefused) {
  const auto& net = load_text("sdof", kSdof);
  const isd::Model& m = net.model;
  SignalInput s;
  s.name = "kerb";
  s.kind = SignalKind::Step;
  s.amplitude = 0.1;
  SimOptions so;
  so.duration_s = 1;
  const SignalHistory h = simulate_signals(m, m.defaults(), RoadSpec{}, InputSet{{s}}, so);
  EXPECT_EQ(h.rms.status, Status::Unsupported);
  EXPECT_NE(h.rms.message.find("impulse"), std::string::npos) << h.rms.message;
}

}  // namespace
