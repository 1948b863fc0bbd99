// Weighted outputs (`output NAME = EXPR weight = W`, docs/weightings.md) through the analyses: the
// covariance of a Wk-weighted body acceleration against an augmented Lyapunov equation built here
// from the unweighted linearisation and a realisation of Wk written here, the frequency response
// against |Wk(jω)|·|G(jω)|, the simulation (RK4 and CVODE) against the covariance, and the
// stationarity of a weighted absolute displacement under white base acceleration (Wk's high-pass
// Hh makes it stationary; a weight without a zero at s = 0 does not) and the weighted white input
// itself against frequency integrals.
#include "kronecker_oracle.h"
#include "scratch_dir.h"
#include "isd/codegen/loader.h"
#include "isd/model.hpp"
#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"
#include "isd/sim/modes.h"
#include "isd/sim/signals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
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
using Cx = std::complex<double>;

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

const char* kCar = R"(network wcar
param m1 = 320
param m2 = 45
param k2 = 190000
param k1 = 21770
param c = 1023
mass body sprung m1
mass wheel unsprung m2
spring suspension sprung unsprung k = k1
damper damper sprung unsprung c = c
spring tyre unsprung road k = k2
road road
output BA = acc(sprung)
output BAw = acc(sprung) weight = Wk
output SWS = disp(sprung) - disp(unsprung)
output SWSw = disp(sprung) - disp(unsprung) weight = 30/(s + 30)
)";

/// One factor of Wk as ascending coefficients (numerator, denominator), from ISO 2631-1's formula.
struct Section {
  std::vector<double> num, den;
};
std::vector<Section> wk_sections() {
  const auto w = [](double f) { return 2 * kPi * f; };
  const double r2 = std::sqrt(2.0);
  const double w1 = w(0.4), w2 = w(100), w4 = w(12.5), w3 = w(12.5), w5 = w(2.37), w6 = w(3.35);
  return {{{0, 0, 1}, {w1 * w1, r2 * w1, 1}},
          {{w2 * w2}, {w2 * w2, r2 * w2, 1}},
          {{w4 * w4, w4 * w4 / w3}, {w4 * w4, w4 / 0.63, 1}},
          {{w5 * w5, w5 / 0.91, 1}, {w6 * w6, w6 / 0.91, 1}}};
}
Cx wk(double f_hz) {
  const Cx s(0, 2 * kPi * f_hz);
  Cx h = 1;
  for (const Section& sec : wk_sections()) {
    Cx n = 0, d = 0;
    for (size_t i = sec.num.size(); i-- > 0;) n = n * s + sec.num[i];
    for (size_t i = sec.den.size(); i-- > 0;) d = d * s + sec.den[i];
    h *= n / d;
  }
  return h;
}

/// The model's plant states: those that are no weight's (w<k>_<OUTPUT>).
int plant_states(const isd::Model& m) {
  int n = 0;
  for (const std::string& s : m.state_names())
    if (!(s.size() > 2 && s[0] == 'w' && std::isdigit(static_cast<unsigned char>(s[1])))) ++n;
  return n;
}

// One test for the covariance and the frequency response: one compile of the network.
TEST(WeightedOutputs, CovarianceAndFrequencyResponseAgainstReferencesBuiltHere) {
  const isd::Model& m = load_text("wcar", kCar).model;
  ASSERT_EQ(m.n_states(), 4 + 8 + 1);
  const std::vector<double> p = m.defaults();
  const int n = m.n_states(), ny = m.n_outputs(), np = plant_states(m);
  ASSERT_EQ(np, 4);
  const auto prep = isd::prepare(m, p);
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * 3)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * 3));
  m->linear(prep.p.data(), prep.cache.data(), A.data(), B.data(), C.data(), D.data());
  const int ba = m.output_index("BA");
  const RoadSpec road;
  // z = [x_plant; q; ξ(Wk, a plain companion form per factor, in cascade)].
  const std::vector<Section> secs = wk_sections();
  int nz = np + 1;
  for (const Section& s : secs) nz += static_cast<int>(s.den.size()) - 1;
  std::vector<double> M(static_cast<size_t>(nz * nz), 0.0), Q(static_cast<size_t>(nz * nz), 0.0);
  const auto at = [&](int i, int j) -> double& { return M[static_cast<size_t>(i * nz + j)]; };
  for (int i = 0; i < np; ++i) {
    for (int j = 0; j < np; ++j) at(i, j) = A[static_cast<size_t>(i * n + j)];
    at(i, np) = B[static_cast<size_t>(i * 3)] - road.pole() * B[static_cast<size_t>(i * 3 + 1)];
  }
  at(np, np) = -road.pole();
  std::vector<double> u(static_cast<size_t>(nz), 0.0);  // the factor's input as a row over z
  for (int j = 0; j < np; ++j) u[static_cast<size_t>(j)] = C[static_cast<size_t>(ba * n + j)];
  u[static_cast<size_t>(np)] = D[static_cast<size_t>(ba * 3)];
  ASSERT_EQ(D[static_cast<size_t>(ba * 3 + 1)], 0.0);
  int at0 = np + 1;
  for (const Section& s : secs) {
    const int k = static_cast<int>(s.den.size()) - 1;
    for (int i = 0; i + 1 < k; ++i) at(at0 + i, at0 + i + 1) = 1;
    for (int j = 0; j < k; ++j) at(at0 + k - 1, at0 + j) = -s.den[static_cast<size_t>(j)];
    for (int j = 0; j < nz; ++j) at(at0 + k - 1, j) += u[static_cast<size_t>(j)];
    const double bn = s.num.size() > static_cast<size_t>(k) ? s.num[static_cast<size_t>(k)] : 0.0;
    std::vector<double> y(static_cast<size_t>(nz), 0.0);
    for (int j = 0; j < nz; ++j) y[static_cast<size_t>(j)] = bn * u[static_cast<size_t>(j)];
    for (int j = 0; j < k; ++j) {
      const double bj = static_cast<size_t>(j) < s.num.size() ? s.num[static_cast<size_t>(j)] : 0.0;
      y[static_cast<size_t>(at0 + j)] += bj - bn * s.den[static_cast<size_t>(j)];
    }
    u = y;
    at0 += k;
  }
  Q[static_cast<size_t>(np * nz + np)] = road.gain() * road.gain();
  const std::vector<long double> P = isd::test::kronecker_lyapunov<long double>(nz, M, Q);
  long double var = 0;
  for (int i = 0; i < nz; ++i)
    for (int j = 0; j < nz; ++j)
      var += static_cast<long double>(u[static_cast<size_t>(i)]) * P[static_cast<size_t>(i * nz + j)] *
             static_cast<long double>(u[static_cast<size_t>(j)]);
  const RmsResult r = rms_covariance(m, p, road);
  ASSERT_TRUE(r.ok()) << r.message;
  const double ref = std::sqrt(static_cast<double>(var));
  EXPECT_NEAR(r.rms[static_cast<size_t>(m.output_index("BAw"))], ref, 1e-8 * ref);
  // The weighting moves the figure by about a fifth on this car (issue #31).
  const double ratio = ref / r.rms[static_cast<size_t>(ba)];
  EXPECT_GT(ratio, 0.7);
  EXPECT_LT(ratio, 0.85);
  // The network's modes are the car's two (body 1.25 Hz, wheel hop 10.9 Hz), not the filter's poles.
  const ModesResult md = modes(m, p);
  ASSERT_EQ(md.modes.size(), 2u) << md.message;
  EXPECT_NEAR(md.modes[0].frequency_hz, 1.2506, 1e-3);
  EXPECT_NEAR(md.modes[1].frequency_hz, 10.855, 1e-2);
  // The frequency response is W(jω) times the unweighted one.
  const std::vector<double> fr = {0.2, 1.0, 1.3, 5.0, 9.5, 40.0, 150.0};
  const auto h = linear_response(m, m.defaults(), fr);
  const size_t bai = static_cast<size_t>(ba), baw = static_cast<size_t>(m.output_index("BAw"));
  const size_t sws = static_cast<size_t>(m.output_index("SWS")), swsw = static_cast<size_t>(m.output_index("SWSw"));
  for (size_t i = 0; i < fr.size(); ++i) {
    const Cx want = wk(fr[i]) * h[bai][i];
    EXPECT_LT(std::abs(h[baw][i] - want), 1e-9 * std::abs(want)) << fr[i];
    const Cx lp = 30.0 / (Cx(0, 2 * kPi * fr[i]) + 30.0);
    EXPECT_LT(std::abs(h[swsw][i] - lp * h[sws][i]), 1e-9 * std::abs(lp * h[sws][i])) << fr[i];
  }
}

TEST(WeightedOutputs, SimulationAgreesWithTheCovariance) {
  const isd::Model& m = load_text("wcar", kCar).model;
  const RoadSpec road;
  const RmsResult cov = rms_covariance(m, m.defaults(), road);
  ASSERT_TRUE(cov.ok()) << cov.message;
  const size_t baw = static_cast<size_t>(m.output_index("BAw"));
  for (Integrator integ : {Integrator::Rk4, Integrator::Cvode}) {
    SimOptions o;
    o.duration_s = integ == Integrator::Rk4 ? 100 : 30;
    o.seed = 11;
    o.integrator = integ;
    const RmsResult sim = rms_simulation(m, m.defaults(), road, o);
    ASSERT_TRUE(sim.ok()) << sim.message;
    EXPECT_LE(std::fabs(sim.rms[baw] - cov.rms[baw]), sim.ci95[baw])
        << to_string(integ) << ": " << sim.rms[baw] << " ± " << sim.ci95[baw] << " vs " << cov.rms[baw];
  }
}

const char* kBase = R"(network wbase
param m = 100
param k = 40000
param c = 400
mass body x m
spring s x base k = k
damper d x base c = c
input quake base acc white intensity = 0.1
output X = disp(x)
output Xw = disp(x) weight = Wk
output Xl = disp(x) weight = 1/(s + 1)
output Abw = acc(base) weight = Wk
)";

/// (S0/π) ∫₀^∞ |H(jω)|² dω by 8-point Gauss–Legendre on 200 panels a decade of ω over [1e-6, 1e6].
double variance(const std::function<Cx(Cx)>& H, double S0) {
  static const double xg[] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double wg[] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double u0 = std::log(1e-6), u1 = std::log(1e6);
  const int panels = 200 * 12;
  const double du = (u1 - u0) / panels;
  double sum = 0;
  for (int k = 0; k < panels; ++k)
    for (int g = 0; g < 8; ++g) {
      const double om = std::exp(u0 + du * (k + 0.5 + 0.5 * xg[g]));
      sum += wg[g] * 0.5 * du * om * std::norm(H(Cx(0, om)));
    }
  return S0 / kPi * sum;
}

TEST(WeightedOutputs, WeightedAbsoluteDisplacementIsStationaryThroughWkOnly) {
  const isd::Model& m = load_text("wbase", kBase).model;
  SignalInput in;
  in.name = "quake";
  in.quantity = 2;
  in.kind = SignalKind::White;
  in.intensity = 0.1;
  RoadSpec road;
  road.signals = std::make_shared<InputSet>(InputSet{{in}});
  const RmsResult r = rms_covariance(m, m.defaults(), road);
  const auto o = [&](const char* name) { return static_cast<size_t>(m.output_index(name)); };
  ASSERT_EQ(r.refused.size(), static_cast<size_t>(m.n_outputs())) << r.message;
  EXPECT_NE(r.refused[o("X")], "");   // a random walk
  EXPECT_NE(r.refused[o("Xl")], "");  // 1/(s + 1) keeps it one
  EXPECT_EQ(r.refused[o("Xw")], "");  // Hh = s²/(…) cancels the base's double integrator
  // X/a_base = (c s + k)/(s² (m s² + c s + k)).
  const auto g = [](Cx s) { return (400.0 * s + 40000.0) / (s * s * (100.0 * s * s + 400.0 * s + 40000.0)); };
  const auto w = [](Cx s) { return wk(s.imag() / (2 * kPi)); };
  const double xw = std::sqrt(variance([&](Cx s) { return w(s) * g(s); }, 0.1));
  EXPECT_NEAR(r.rms[o("Xw")], xw, 1e-6 * xw);
  // acc(base) is the white input itself (a D term): through the strictly proper Wk it is finite.
  EXPECT_EQ(r.refused[o("Abw")], "");
  const double abw = std::sqrt(variance(w, 0.1));
  EXPECT_NEAR(r.rms[o("Abw")], abw, 1e-6 * abw);
}

}  // namespace
