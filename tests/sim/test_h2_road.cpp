// The white-velocity road of the H2 literature (f0 = 0, docs/road.md) on the literature's quarter
// car (networks/lit_qc_*.isd, docs/literature.md): known closed forms of the H2 norms, the
// J1- and J3-optimal damping found numerically, the gradient, simulation and equivalent
// linearisation against the covariance, and the refusal of an absolute displacement by name.
//
// Closed forms (derived symbolically with the change of variables of sim/src/white_velocity.hpp,
// M = ms + mu; RMS = g ‖G‖₂, g = 2π n0 √(s G0 v) = 2π √(κ v)), strut k ∥ c ∥ b:
//   ‖G_SWS‖₂² = M / (2c)                                         (any k, any b)
//   b = 0:  ‖G_BA‖₂²  = (c² kt + k² M) / (2 c ms²)                → c1* = k √(M / kt)
//           ‖G_DTL‖₂² = (c² kt M² + k² M³ − 2 k kt ms mu M + kt² ms² mu) / (2 c ms²)
//                                                                 → c3*² = (k² M³ − 2 k kt ms mu M + kt² ms² mu) / (kt
//                                                                 M²)
//   b > 0:  ‖G_BA‖₂²  = [b³kt² − 2b²k kt M + b²kt² ms + b c² kt M + b k² M² − 2b k kt ms mu
//                        + c² kt ms mu + k² ms mu M] / (2 c ms² (b M + ms mu))
//           ‖G_DTL‖₂² = ‖G_DTL‖₂²(b = 0) + [b² kt² M − 2b k kt M² + b kt² ms (ms + 2mu)] / (2 c ms²)
#include "scratch_dir.h"
#include "isd/codegen/loader.h"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

using namespace isd::sim;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double ms = 250, mu = 35, kt = 150000, M = ms + mu;
const std::string kRefusal =
    "XB is not stationary under a white road velocity (f0 = 0): it follows the road's random walk";

const fs::path& cache_dir() { return isd::test::scratch_dir(); }

const isd::Model& load(const std::string& file) {
  static std::map<std::string, isd::codegen::LoadedNetwork> loaded;
  auto it = loaded.find(file);
  if (it == loaded.end()) {
    isd::codegen::LoadOptions o;
    o.cache_dir = (cache_dir() / "cache").string();
    const std::string path = file.find('/') == std::string::npos ? std::string(ISD_NETWORKS_DIR) + "/" + file : file;
    it = loaded.emplace(file, isd::codegen::load_network(path, o)).first;
  }
  return it->second.model;
}

RoadSpec white_road() {
  RoadSpec r;
  r.f0_hz = 0;
  return r;
}

std::vector<double> params(const isd::Model& m, const std::map<std::string, double>& set) {
  std::vector<double> p = m.defaults();
  for (const auto& [name, v] : set) {
    const int i = m.param_index(name);
    if (i < 0) throw std::runtime_error("no parameter " + name);
    p[static_cast<size_t>(i)] = v;
  }
  return p;
}

double rms_of(const isd::Model& m, const RmsResult& r, const char* out) {
  EXPECT_TRUE(r.ok()) << r.message;
  if (!r.ok()) return std::nan("");
  return r.rms[static_cast<size_t>(m.output_index(out))];
}

double h2_ba_sd(double k, double c) { return (c * c * kt + k * k * M) / (2 * c * ms * ms); }
double h2_dtl_sd(double k, double c) {
  return (c * c * kt * M * M + k * k * M * M * M - 2 * k * kt * ms * mu * M + kt * kt * ms * ms * mu) /
         (2 * c * ms * ms);
}
double h2_ba_sdb(double k, double c, double b) {
  const double num = b * b * b * kt * kt - 2 * b * b * k * kt * M + b * b * kt * kt * ms + b * c * c * kt * M +
                     b * k * k * M * M - 2 * b * k * kt * ms * mu + c * c * kt * ms * mu + k * k * ms * mu * M;
  return num / (2 * c * ms * ms * (b * M + ms * mu));
}
double h2_dtl_sdb(double k, double c, double b) {
  return h2_dtl_sd(k, c) +
         (b * b * kt * kt * M - 2 * b * k * kt * M * M + b * kt * kt * ms * (ms + 2 * mu)) / (2 * c * ms * ms);
}

/// Golden-section minimum of f on [lo, hi] (unimodal), to a relative bracket of 1e-10.
template <class F>
double golden_min(F f, double lo, double hi) {
  const double r = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo), f1 = f(x1), f2 = f(x2);
  while (hi - lo > 1e-10 * hi) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = f(x2);
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(H2Road, RoadSpecAcceptsF0ZeroAsTheWhiteVelocityRoad) {
  RoadSpec r = white_road();
  EXPECT_NO_THROW(r.validate());
  EXPECT_TRUE(r.white_velocity());
  EXPECT_EQ(r.pole(), 0.0);
  EXPECT_TRUE(std::isinf(r.stationary_variance()));
  r.intensity_scale = 0.5;
  r.g0_m3 = 1e-4;
  EXPECT_DOUBLE_EQ(r.kappa(), 0.5 * 1e-4 * 0.01);  // κ = s G0 n0², m³/cycle
  EXPECT_NEAR(r.gain(), 2 * kPi * std::sqrt(r.kappa() * r.speed_m_per_s), 1e-15);
  r.f0_hz = -1e-3;
  EXPECT_THROW(r.validate(), std::invalid_argument);
  // The profile is a random walk from 0 (no stationary draw, no NaN).
  const std::vector<double> q = road_profile(white_road(), 1000, 1e-3, 3);
  EXPECT_EQ(q[0], 0.0);
  for (double v : q) ASSERT_TRUE(std::isfinite(v));
}

TEST(H2Road, SpringDamperClosedForms) {
  const isd::Model& m = load("lit_qc_sd.isd");
  const RoadSpec road = white_road();
  const double g = road.gain();
  for (double k : {10e3, 60e3, 120e3})
    for (double c : {500.0, 2500.0, 8000.0}) {
      const RmsResult r = rms_covariance(m, params(m, {{"k", k}, {"c", c}}), road);
      EXPECT_NEAR(rms_of(m, r, "SWS"), g * std::sqrt(M / (2 * c)), 1e-9 * g * std::sqrt(M / (2 * c))) << k << " " << c;
      EXPECT_NEAR(rms_of(m, r, "BA"), g * std::sqrt(h2_ba_sd(k, c)), 1e-9 * g * std::sqrt(h2_ba_sd(k, c)));
      EXPECT_NEAR(rms_of(m, r, "DTL"), g * std::sqrt(h2_dtl_sd(k, c)), 1e-9 * g * std::sqrt(h2_dtl_sd(k, c)));
    }
}

TEST(H2Road, ParallelInerterLeavesDeflectionNormAndMatchesItsClosedForms) {
  const isd::Model& m = load("lit_qc_sdb.isd");
  const RoadSpec road = white_road();
  const double g = road.gain();
  for (double k : {20e3, 80e3})
    for (double c : {1000.0, 5000.0})
      for (double b : {0.0, 30.0, 300.0}) {
        const RmsResult r = rms_covariance(m, params(m, {{"k", k}, {"c", c}, {"b", b}}), road);
        const double sws = g * std::sqrt(M / (2 * c)), ba = g * std::sqrt(h2_ba_sdb(k, c, b)),
                     dtl = g * std::sqrt(h2_dtl_sdb(k, c, b));
        EXPECT_NEAR(rms_of(m, r, "SWS"), sws, 1e-9 * sws) << k << " " << c << " " << b;
        EXPECT_NEAR(rms_of(m, r, "BA"), ba, 1e-9 * ba) << k << " " << c << " " << b;
        EXPECT_NEAR(rms_of(m, r, "DTL"), dtl, 1e-9 * dtl) << k << " " << c << " " << b;
      }
}

TEST(H2Road, J1AndJ3OptimalDampingOfSpringDamperFoundNumerically) {
  const isd::Model& m = load("lit_qc_sd.isd");
  const RoadSpec road = white_road();
  for (double k : {30e3, 90e3}) {
    auto J = [&](const char* out) {
      return [&, out](double c) { return rms_of(m, rms_covariance(m, params(m, {{"k", k}, {"c", c}}), road), out); };
    };
    const double c1 = k * std::sqrt(M / kt);
    EXPECT_NEAR(golden_min(J("BA"), 100, 20000), c1, 1e-6 * c1) << k;
    const double c3 = std::sqrt((k * k * M * M * M - 2 * k * kt * ms * mu * M + kt * kt * ms * ms * mu) / (kt * M * M));
    EXPECT_NEAR(golden_min(J("DTL"), 100, 20000), c3, 1e-6 * c3) << k;
    // The exact gradient vanishes there: a root of d rms(BA)/dc by bisection is c1* too.
    const int ic = m.param_index("c"), iba = m.output_index("BA");
    auto dJ = [&](double c) {
      const RmsGradient gr = rms_covariance_gradient(m, params(m, {{"k", k}, {"c", c}}), road, {ic});
      EXPECT_TRUE(gr.ok()) << gr.value.message;
      return gr.d_rms[static_cast<size_t>(iba)];
    };
    double lo = 100, hi = 20000;
    ASSERT_LT(dJ(lo), 0);
    ASSERT_GT(dJ(hi), 0);
    for (int i = 0; i < 60; ++i) (dJ(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
    EXPECT_NEAR(0.5 * (lo + hi), c1, 1e-9 * c1);
  }
}

TEST(H2Road, GradientMatchesClosedFormAndCentralDifferences) {
  const RoadSpec road = white_road();
  const double g = road.gain();
  {
    const isd::Model& m = load("lit_qc_sd.isd");
    const double k = 50e3, c = 3000;
    const int ik = m.param_index("k"), ic = m.param_index("c"), iba = m.output_index("BA");
    const RmsGradient gr = rms_covariance_gradient(m, params(m, {{"k", k}, {"c", c}}), road, {ik, ic});
    ASSERT_TRUE(gr.ok()) << gr.value.message;
    const double F = h2_ba_sd(k, c), dFdk = k * M / (c * ms * ms), dFdc = (kt - k * k * M / (c * c)) / (2 * ms * ms);
    EXPECT_NEAR(gr.d_rms[static_cast<size_t>(iba * 2 + 0)], g * dFdk / (2 * std::sqrt(F)),
                1e-8 * g * dFdk / std::sqrt(F));
    EXPECT_NEAR(gr.d_rms[static_cast<size_t>(iba * 2 + 1)], g * dFdc / (2 * std::sqrt(F)),
                1e-8 * std::fabs(g * dFdc / std::sqrt(F)));
  }
  // A strut with a massless internal node and every parameter differentiated: central differences.
  for (const char* file : {"lit_qc_s_kd_b.isd", "lit_qc_s_b_dk.isd", "lit_qc_s_db.isd"}) {
    const isd::Model& m = load(file);
    const std::vector<double> p = m.defaults();
    const RmsGradient gr = rms_covariance_gradient(m, p, road, {});
    ASSERT_TRUE(gr.ok()) << file << ": " << gr.value.message;
    const int np = m.n_params();
    for (int k = 0; k < np; ++k) {
      std::vector<double> pp = p, pm = p;
      const double h = 1e-5 * std::fabs(p[static_cast<size_t>(k)]);
      pp[static_cast<size_t>(k)] += h;
      pm[static_cast<size_t>(k)] -= h;
      const RmsResult rp = rms_covariance(m, pp, road), rm = rms_covariance(m, pm, road);
      ASSERT_TRUE(rp.ok() && rm.ok());
      for (int o = 0; o < m.n_outputs(); ++o) {
        const double fd = (rp.rms[static_cast<size_t>(o)] - rm.rms[static_cast<size_t>(o)]) / (2 * h);
        const double ex = gr.d_rms[static_cast<size_t>(o * np + k)];
        EXPECT_NEAR(
            ex, fd,
            1e-5 * (std::fabs(fd) + gr.value.rms[static_cast<size_t>(o)] / std::fabs(p[static_cast<size_t>(k)])))
            << file << " d" << m->output_names[o] << "/d" << m->param_names[k];
      }
    }
  }
}

TEST(H2Road, FilteredRoadTendsToTheWhiteVelocityRoadAsF0Vanishes) {
  // An independent check of the change of variables: the ordinary augmented covariance with a
  // tiny pole approaches it (stationary outputs only; the error is O(f0) relative).
  for (const char* file : {"lit_qc_sd.isd", "lit_qc_s_b_dk.isd"}) {
    const isd::Model& m = load(file);
    RoadSpec filtered;
    filtered.f0_hz = 1e-4;
    const RmsResult w = rms_covariance(m, m.defaults(), white_road()), f = rms_covariance(m, m.defaults(), filtered);
    ASSERT_TRUE(w.ok() && f.ok()) << w.message << f.message;
    for (int o = 0; o < m.n_outputs(); ++o)
      EXPECT_NEAR(f.rms[static_cast<size_t>(o)], w.rms[static_cast<size_t>(o)], 1e-3 * w.rms[static_cast<size_t>(o)])
          << file << " " << m->output_names[o];
  }
}

// A badly scaled design (a strut admittance with a fast pole) goes through the same checked solve
// as the filtered road: its white-velocity RMS agrees with the filtered road's at a tiny f0 (which
// is checked, and reruns in higher precision here) instead of the unchecked double solve's BA 2.02,
// 2.85 or 0.27 (depending on the realisation) where the value is 3.4962. And the gradient uses the
// trusted solution: it matches central differences.
TEST(H2Road, BadlyScaledDesignIsSolvedWithTheChecksOfTheFilteredRoad) {
  const isd::Model& m = load(std::string(ISD_TEST_NETWORKS_DIR) + "/qc_fast_pole_strut.isd");
  RoadSpec filtered;
  filtered.f0_hz = 1e-4;
  const RmsResult w = rms_covariance(m, m.defaults(), white_road()), f = rms_covariance(m, m.defaults(), filtered);
  ASSERT_TRUE(w.ok() && f.ok()) << w.message << f.message;
  for (int o = 0; o < m.n_outputs(); ++o)
    EXPECT_NEAR(w.rms[static_cast<size_t>(o)], f.rms[static_cast<size_t>(o)], 1e-5 * f.rms[static_cast<size_t>(o)])
        << m->output_names[o];
  EXPECT_NEAR(w.rms[0], 3.49623, 1e-5);
  const int d3 = m.param_index("d3");
  const RmsGradient g = rms_covariance_gradient(m, m.defaults(), white_road(), {d3});
  ASSERT_TRUE(g.ok()) << g.value.message;
  std::vector<double> up = m.defaults(), down = m.defaults();
  const double h = 1e-6 * up[static_cast<size_t>(d3)];
  up[static_cast<size_t>(d3)] += h;
  down[static_cast<size_t>(d3)] -= h;
  const double fd =
      (rms_covariance(m, up, white_road()).rms[0] - rms_covariance(m, down, white_road()).rms[0]) / (2 * h);
  EXPECT_NEAR(g.d_rms[0], fd, 1e-4 * std::fabs(fd));
}

TEST(H2Road, SimulationIntegratesTheWhiteVelocityAndAgreesWithinItsConfidenceInterval) {
  const isd::Model& m = load("lit_qc_sd.isd");
  const RoadSpec road = white_road();
  const std::vector<double> p = params(m, {{"k", 40e3}, {"c", 2500}});
  const RmsResult exact = rms_covariance(m, p, road);
  ASSERT_TRUE(exact.ok());
  SimOptions so;
  so.duration_s = 400;
  so.seed = 11;
  const RmsResult sim = rms_simulation(m, p, road, so);
  ASSERT_TRUE(sim.ok()) << sim.message;
  for (int o = 0; o < m.n_outputs(); ++o) {
    const auto i = static_cast<size_t>(o);
    EXPECT_GT(sim.ci95[i], 0);
    EXPECT_LT(sim.ci95[i], 0.1 * exact.rms[i]);  // a real interval, not a vacuous one
    // Two half-widths: a 95 % interval on three outputs would otherwise miss one in seven seeds.
    EXPECT_NEAR(sim.rms[i], exact.rms[i], 2 * sim.ci95[i]) << m->output_names[o];
  }
  // The batched simulator (common random numbers) gives the scalar result for the same seed.
  const std::vector<RmsResult> batch = rms_simulation_batch(m, {p, p}, road, so);
  ASSERT_TRUE(batch[0].ok() && batch[1].ok()) << batch[0].message;
  for (int o = 0; o < m.n_outputs(); ++o)
    EXPECT_NEAR(batch[1].rms[static_cast<size_t>(o)], sim.rms[static_cast<size_t>(o)],
                1e-9 * sim.rms[static_cast<size_t>(o)]);
}

TEST(H2Road, EquivalentLinearizationOfALinearModelIsTheCovariance) {
  const isd::Model& m = load("lit_qc_s_kd_b.isd");
  const RmsResult cov = rms_covariance(m, m.defaults(), white_road());
  const RmsResult eql = rms_equivalent_linearization(m, m.defaults(), white_road());
  ASSERT_TRUE(cov.ok() && eql.ok()) << cov.message << eql.message;
  for (int o = 0; o < m.n_outputs(); ++o)
    EXPECT_NEAR(eql.rms[static_cast<size_t>(o)], cov.rms[static_cast<size_t>(o)],
                1e-9 * cov.rms[static_cast<size_t>(o)]);
}

TEST(H2Road, EquivalentLinearizationOfACubicStrutUnderTheWhiteVelocity) {
  // A cubic spring between body and wheel depends only on a deflection, whose law is stationary, so
  // Gaussian closure applies: the converged equivalent strut is k_eq = k + 3 k3 σ², σ the RMS
  // deflection. For spring ∥ damper σ² = g² M/(2c) whatever k_eq, and BA must be the closed form at k_eq.
  const fs::path f = cache_dir() / "lit_cubic.isd";
  std::ofstream(f) << "network lit_cubic\nparam k3 = 0\nmass body sprung 250\nmass wheel unsprung 35\n"
                      "spring spring sprung unsprung F = 30000*x + k3*x^3\ndamper damper sprung unsprung c = 2000\n"
                      "spring tyre unsprung road k = 150000\nroad road\noutput SWS = disp(sprung) - disp(unsprung)\n"
                      "output BA = acc(sprung)\n";
  const isd::Model& m = load(f.string());
  const double g = white_road().gain(), k3 = 3e10;
  const RmsResult lin = rms_equivalent_linearization(m, {0.0}, white_road());
  const RmsResult cub = rms_equivalent_linearization(m, {k3}, white_road());
  ASSERT_TRUE(lin.ok() && cub.ok()) << lin.message << cub.message;
  const double sws = g * std::sqrt(M / (2 * 2000.0));
  EXPECT_NEAR(lin.rms[0], sws, 1e-9 * sws);
  EXPECT_NEAR(cub.rms[0], sws, 1e-9 * sws);
  const double k_eq = 30000 + 3 * k3 * sws * sws;
  EXPECT_GT(k_eq, 1.5 * 30000);  // the closure matters at this k3
  EXPECT_NEAR(cub.rms[1], g * std::sqrt(h2_ba_sd(k_eq, 2000)), 1e-8 * cub.rms[1]);
  EXPECT_GT(cub.rms[1], lin.rms[1]);
  EXPECT_GT(cub.iterations, 1);
}

TEST(H2Road, AbsoluteDisplacementIsRefusedWithANamedReason) {
  const fs::path f = cache_dir() / "lit_abs.isd";
  {
    std::ifstream in(std::string(ISD_NETWORKS_DIR) + "/lit_qc_sd.isd");
    std::ofstream out(f);
    out << in.rdbuf() << "output XB = disp(sprung)\n";
  }
  const isd::Model& m = load(f.string());
  const std::vector<double> p = m.defaults();
  const RoadSpec road = white_road();
  SimOptions so;
  so.duration_s = 2;
  auto refused = [&](const RmsResult& r, const char* what) {
    EXPECT_EQ(r.status, Status::Unsupported) << what;
    EXPECT_NE(r.message.find(kRefusal), std::string::npos) << what << ": " << r.message;
    EXPECT_TRUE(r.rms.empty()) << what << ": no number is printed";
  };
  refused(rms_covariance(m, p, road), "covariance");
  refused(rms_covariance_gradient(m, p, road, {}).value, "gradient");
  refused(rms_simulation(m, p, road, so), "simulation");
  refused(rms_simulation_batch(m, {p}, road, so)[0], "simulation batch");
  refused(simulate(m, p, road, so, 1).rms, "simulate");
  refused(rms_equivalent_linearization(m, p, road), "equivalent linearisation");
  // Under the filtered road the same output is stationary and has an RMS.
  RoadSpec filtered;
  EXPECT_TRUE(rms_covariance(m, p, filtered).ok());
}

TEST(H2Road, RmsScalesWithTheSquareRootOfKappaWhateverMakesIt) {
  const isd::Model& m = load("lit_qc_sdb.isd");
  RoadSpec a = white_road(), b = white_road();
  a.g0_m3 = 4e-4;
  a.intensity_scale = 0.25;  // κ = 1e-6
  b.g0_m3 = 1e-4;            // κ = 1e-6
  b.road_class = 'A';
  const RmsResult ra = rms_covariance(m, m.defaults(), a), rb = rms_covariance(m, m.defaults(), b);
  ASSERT_TRUE(ra.ok() && rb.ok());
  RoadSpec c = white_road();
  c.g0_m3 = 4e-4;  // κ = 4e-6: twice every RMS
  const RmsResult rc = rms_covariance(m, m.defaults(), c);
  for (int o = 0; o < m.n_outputs(); ++o) {
    const auto i = static_cast<size_t>(o);
    EXPECT_NEAR(ra.rms[i], rb.rms[i], 1e-12 * rb.rms[i]);
    EXPECT_NEAR(rc.rms[i], 2 * rb.rms[i], 1e-12 * rb.rms[i]);
  }
}
