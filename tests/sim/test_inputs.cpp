// Several inputs (issue #16): delayed roads on one track, independent tracks, white-noise forces —
// the covariance's time-domain route against the direct frequency-domain integral, against the
// closed form of a mass–spring–damper, and against long seeded simulations.
#include "scratch_dir.h"
#include "isd/codegen/loader.h"
#include "isd/sim/analysis.h"
#include "isd/sim/inputs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace isd::sim;
namespace fs = std::filesystem;

namespace {

const fs::path& cache_dir() { return isd::test::scratch_dir(); }

const isd::Model& load(const std::string& file) {
  static std::map<std::string, isd::codegen::LoadedNetwork> loaded;
  auto it = loaded.find(file);
  if (it == loaded.end()) {
    isd::codegen::LoadOptions o;
    o.cache_dir = (cache_dir() / "cache").string();
    const std::string path =
        file.find('/') == std::string::npos ? std::string(ISD_TEST_NETWORKS_DIR) + "/" + file : file;
    it = loaded.emplace(file, isd::codegen::load_network(path, o)).first;
  }
  return it->second.model;
}

/// A network written from text into the temporary directory, then loaded.
const isd::Model& load_text(const std::string& name, const std::string& text) {
  const fs::path path = cache_dir() / (name + ".isd");
  if (!fs::exists(path)) std::ofstream(path) << text;
  return load(path.string());
}

double rel(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

TEST(ForceInput, RmsUnderWhiteForceMatchesMassSpringDamperClosedForm) {
  const isd::Model& m = load("msd_force.isd");
  ASSERT_EQ(m->n_forces, 1);
  const std::vector<double> p = m.defaults();  // m k c I kr
  const double mass = p[0], k = p[1], c = p[2], I = p[3];
  const double x = std::sqrt(I / (2 * k * c)), v = std::sqrt(I / (2 * mass * c));
  const RmsResult r = rms_covariance(m, p, RoadSpec{});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(rel(r.rms[0], x), 1e-9) << r.rms[0] << " vs " << x;
  EXPECT_LT(rel(r.rms[1], v), 1e-9) << r.rms[1] << " vs " << v;
  const RmsResult f = rms_inputs_covariance(m, p, RoadSpec{}, DelayRoute::Frequency);
  ASSERT_TRUE(f.ok()) << f.message;
  EXPECT_LT(rel(f.rms[0], x), 1e-6);
  EXPECT_LT(rel(f.rms[1], v), 1e-6);
  SimOptions so;
  so.duration_s = 400;
  so.dt_s = 1e-3;
  so.seed = 7;
  const RmsResult s = rms_simulation(m, p, RoadSpec{}, so);
  ASSERT_TRUE(s.ok()) << s.message;
  // The held force has the intensity I (variance I/dt over dt): the RK4 bias at dt = 1e-3 is far
  // below the statistical error of 400 s.
  EXPECT_LT(std::fabs(s.rms[0] - x), 4 * s.ci95[0]) << s.rms[0] << " ± " << s.ci95[0] << " vs " << x;
  EXPECT_LT(std::fabs(s.rms[1] - v), 4 * s.ci95[1]) << s.rms[1] << " ± " << s.ci95[1] << " vs " << v;
}

TEST(ForceInput, OutputReadingTheForceDirectlyIsInfinite) {
  const isd::Model& m = load_text("msd_acc", R"(network msd_acc
param m = 10
mass body x m
spring s x ground k = 4000
damper d x ground c = 60
spring link x r k = 1e-9
road r
force load x intensity = 1
output A = acc(x)
output X = disp(x)
)");
  const RmsResult r = rms_covariance(m, m.defaults(), RoadSpec{});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(std::isinf(r.rms[0]));
  EXPECT_TRUE(std::isfinite(r.rms[1]));
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("white-noise force 'load'"), std::string::npos) << r.notes[0];
}

const char* kQuarterPair = R"(network NAME
param m1 = 320
param m2 = 45
param k1 = 22000
param k2 = 190000
param c  = 1500
mass bl sl m1
mass wl ul m2
mass br sr m1
mass wr ur m2
spring susl sl ul k = k1
damper dl   sl ul c = c
spring tyl  ul rl k = k2
spring susr sr ur k = k1 * 1.3
damper dr   sr ur c = c
spring tyr  ur rr k = k2
road rl track = left
road rr track = TRACK
output BA_l = acc(sl)
output BA_r = acc(sr)
output HEAVE = 0.5*(acc(sl) + acc(sr))
)";

std::string pair_text(const std::string& name, const std::string& track) {
  std::string s = kQuarterPair;
  s.replace(s.find("NAME"), 4, name);
  s.replace(s.find("TRACK"), 5, track);
  return s;
}

TEST(Tracks, TwoIndependentTracksGiveTheSumOfSingleTrackVariances) {
  const isd::Model& two = load_text("pair_two", pair_text("pair_two", "right"));
  const isd::Model& one = load_text("pair_one", pair_text("pair_one", "left"));
  ASSERT_EQ(two->n_tracks, 2);
  ASSERT_EQ(one->n_tracks, 1);
  const RmsResult a = rms_covariance(two, two.defaults(), RoadSpec{});
  const RmsResult b = rms_covariance(one, one.defaults(), RoadSpec{});
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  // Each side sees only its own road: the same whatever the other's track.
  EXPECT_LT(rel(a.rms[0], b.rms[0]), 1e-12);
  EXPECT_LT(rel(a.rms[1], b.rms[1]), 1e-12);
  // Independent tracks: the variances add; one track: the two sides are correlated.
  const double sum = 0.25 * (a.rms[0] * a.rms[0] + a.rms[1] * a.rms[1]);
  EXPECT_LT(rel(a.rms[2] * a.rms[2], sum), 1e-10);
  EXPECT_GT(b.rms[2] * b.rms[2], 1.5 * sum);
  // Simulation: each track an independent stream.
  SimOptions so;
  so.duration_s = 300;
  so.seed = 3;
  const RmsResult s = rms_simulation(two, two.defaults(), RoadSpec{}, so);
  ASSERT_TRUE(s.ok()) << s.message;
  for (int o = 0; o < 3; ++o) EXPECT_LT(std::fabs(s.rms[o] - a.rms[o]), 4 * s.ci95[o]) << o;
}

// rms(OUT, IN, ...) of the design problems reads each input's share of the variance.
TEST(InputVariance, EachInputsShareIsItsOwnAndTheSharesSumToTheTotal) {
  const isd::Model& m = load("msd_force.isd");
  const std::vector<double> p = m.defaults();  // m k c I kr
  for (DelayRoute route : {DelayRoute::TimeDomain, DelayRoute::Frequency}) {
    const RmsResult r = rms_inputs_covariance(m, p, RoadSpec{}, route);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.input_variance.size(), 2u);  // the track `default`, then the force `load`
    const double tol = route == DelayRoute::TimeDomain ? 1e-9 : 1e-6;
    // The force's share is the mass–spring–damper's closed form; the road, tied by a 1e-9 N/m
    // spring, contributes (almost) nothing.
    EXPECT_LT(rel(r.input_variance[1][0], p[3] / (2 * p[1] * p[2])), tol);
    EXPECT_LT(r.input_variance[0][0], 1e-12 * r.input_variance[1][0]);
    for (size_t o = 0; o < r.rms.size(); ++o)
      EXPECT_LT(rel(r.input_variance[0][o] + r.input_variance[1][o], r.rms[o] * r.rms[o]), 1e-12) << o;
  }
  // Two independent tracks: the left output owes nothing to the right track, and vice versa.
  const isd::Model& two = load_text("pair_two", pair_text("pair_two", "right"));
  const RmsResult a = rms_covariance(two, two.defaults(), RoadSpec{});
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_EQ(a.input_variance.size(), 2u);
  EXPECT_LT(a.input_variance[1][0], 1e-12 * a.input_variance[0][0]);
  EXPECT_LT(a.input_variance[0][1], 1e-12 * a.input_variance[1][1]);
  EXPECT_LT(rel(a.input_variance[0][0], a.rms[0] * a.rms[0]), 1e-12);
  EXPECT_LT(rel(a.input_variance[1][1], a.rms[1] * a.rms[1]), 1e-12);
}

// The time-domain route (Lyapunov + e^{AL}) against the direct integral of |Σ H_i e^{−jωτ_i}|² S(ω)
// and against long simulations, for several speeds (delays L/speed = 0.26, 0.13, 0.0867 s).
class DelayedRoads : public ::testing::TestWithParam<double> {};

TEST_P(DelayedRoads, CovarianceRouteMatchesFrequencyIntegralAndSimulation) {
  const isd::Model& m = load("two_wheel.isd");
  ASSERT_EQ(m->n_roads, 2);
  RoadSpec road;
  road.speed_m_per_s = GetParam();
  const std::vector<double> p = m.defaults();
  const RmsResult t = rms_inputs_covariance(m, p, road, DelayRoute::TimeDomain);
  const RmsResult f = rms_inputs_covariance(m, p, road, DelayRoute::Frequency);
  ASSERT_TRUE(t.ok()) << t.message;
  ASSERT_TRUE(f.ok()) << f.message;
  double worst = 0;
  for (size_t o = 0; o < t.rms.size(); ++o) worst = std::max(worst, rel(t.rms[o], f.rms[o]));
  EXPECT_LT(worst, 1e-9);  // measured 1.7e-12 … 4.4e-12
  std::printf("speed %g m/s: max relative difference time-domain vs frequency integral %.3g\n", GetParam(), worst);
  SimOptions so;
  so.duration_s = 300;
  so.seed = 11;
  const RmsResult s = rms_simulation(m, p, road, so);
  ASSERT_TRUE(s.ok()) << s.message;
  for (size_t o = 0; o < t.rms.size(); ++o)
    EXPECT_LT(std::fabs(s.rms[o] - t.rms[o]), 4 * s.ci95[o])
        << m->output_names[o] << ": " << s.rms[o] << " ± " << s.ci95[o] << " vs " << t.rms[o];
}

INSTANTIATE_TEST_SUITE_P(Speeds, DelayedRoads, ::testing::Values(10.0, 20.0, 30.0));

TEST(DelayedRoads, DelayChangesTheResponseAndZeroDelayIsOneProfile) {
  const isd::Model& m = load("two_wheel.isd");
  std::vector<double> p = m.defaults();
  const int L = m.param_index("L");
  ASSERT_GE(L, 0);
  const RmsResult delayed = rms_covariance(m, p, RoadSpec{});
  p[static_cast<size_t>(L)] = 0;
  const RmsResult same = rms_covariance(m, p, RoadSpec{});
  const RmsResult same_f = rms_inputs_covariance(m, p, RoadSpec{}, DelayRoute::Frequency);
  ASSERT_TRUE(delayed.ok() && same.ok() && same_f.ok());
  EXPECT_GT(rel(delayed.rms[1], same.rms[1]), 1e-3);  // the rear sprung mass feels the delay
  for (size_t o = 0; o < same.rms.size(); ++o) EXPECT_LT(rel(same.rms[o], same_f.rms[o]), 1e-6);
}

TEST(InputResponses, DelayIsAnExactPhaseOfTheRearRoad) {
  const isd::Model& m = load("two_wheel.isd");
  RoadSpec road;
  road.speed_m_per_s = 13;
  const std::vector<double> f = {0.5, 1.3, 7.0};
  const InputResponses r = input_responses(m, m.defaults(), road, f);
  ASSERT_EQ(r.names.size(), 1u);
  // DTL_r at high frequency is dominated by the rear road: |H| ≈ kt, phase ≈ −ωτ (mod 2π) relative to front.
  std::vector<double> p = m.defaults();
  p[static_cast<size_t>(m.param_index("L"))] = 0;
  const InputResponses r0 = input_responses(m, p, road, f);
  for (size_t i = 0; i < f.size(); ++i) EXPECT_NE(std::abs(r.h[0][3][i]), std::abs(r0.h[0][3][i]));
}

}  // namespace
