// The multi-start refinement (optim/src/multistart.cpp, docs/optimization.md): which starts it
// takes from the GA's archive, and that on the paper's constrained problem it ends no worse than
// refine() from the GA's best, with every constraint met, deterministically.
#include "common.hpp"
#include "isd/generated/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace isd::optim;
using namespace isd::optim::test;

namespace {

isd::Model gen(const char* name) {
  const isd_model* m = isd_generated_model(name);
  if (m == nullptr) throw std::runtime_error(std::string("generated/ has no ") + name);
  return isd::Model(m);
}

// The paper's linear series problem on the generated models (exact derivatives) against the
// calibrated passive baseline and road (docs/calibration.md), where the optimum is unpenalised and
// the DTL constraint active.
DesignProblem series_problem() {
  DesignProblem P;
  P.model = gen("series_isd");
  P.base_params = with(P.model, P.model.defaults(), "eps", 0.0);
  P.base_params = with(P.model, P.base_params, "k3", 0.0);
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "b", 0, 300),
                 make_variable(P.model, "c", 0, 3000)};
  P.baseline_model = gen("passive");
  P.baseline_params = P.baseline_model.defaults();
  P.road.intensity_scale = 0.507;
  P.road.f0_hz = 1.26;
  return P;
}

std::vector<DesignVariable> box() { return {DesignVariable{"a", 0, 0.0, 10.0}, DesignVariable{"b", 1, 100.0, 200.0}}; }

}  // namespace

// Sorted by J, a design within the radius (RMS distance of the normalised variables) of a better
// kept one is left out; the count caps the starts; ties keep archive order.
TEST(Multistart, BasinStartsKeepTheBestOfEachBasin) {
  const std::vector<std::vector<double>> xs{
      {5.0, 150.0},  // J 3: its own basin, the third best
      {1.0, 110.0},  // J 1: the best
      {1.2, 110.5},  // J 1.5: 0.015 from the best (normalised RMS distance): same basin
      {9.0, 190.0},  // J 2: far from both
      {9.1, 190.0},  // J 2: a tie with the one before, and within its basin
      {5.0, 160.0},  // J 4: 0.0707 from {5, 150}: another basin
  };
  const std::vector<double> J{3, 1, 1.5, 2, 2, 4};
  const auto s = basin_starts(box(), xs, J, 8, 0.05);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0], xs[1]);
  EXPECT_EQ(s[1], xs[3]);
  EXPECT_EQ(s[2], xs[0]);
  EXPECT_EQ(s[3], xs[5]);
  // With a larger radius {5, 160} joins {5, 150}'s basin; the count caps the list.
  EXPECT_EQ(basin_starts(box(), xs, J, 8, 0.1).size(), 3u);
  EXPECT_EQ(basin_starts(box(), xs, J, 2, 0.05).size(), 2u);
  // Radius 0: every distinct design is its own basin (equal ones are one).
  EXPECT_EQ(basin_starts(box(), xs, J, 100, 0.0).size(), 6u);
  EXPECT_THROW(basin_starts(box(), xs, {1.0}, 8, 0.05), std::invalid_argument);
}

// The paper's series problem (constraints rms(OUT) <= baseline(OUT)): the multi-start refinement
// from a short GA meets every constraint, is no worse than refine() from the same GA result, ran
// min(8, 2 + 3) = 5 starts, and gives the same answer twice.
TEST(Multistart, PaperSeriesProblemNoWorseThanOneRefinement) {
  const DesignProblem P = series_problem();
  GaOptions go;
  go.population = 20;
  go.generations = 6;
  go.threads = 1;
  const OptimizeResult ga = optimize_paper_ga(P, go);
  ASSERT_FALSE(ga.archive_x.empty());
  ASSERT_EQ(ga.archive_x.size(), ga.archive_J.size());
  OptimizeResult one = ga, multi = ga, again = ga;
  (void)refine(P, one);
  const RefineReport rep = refine_multistart(P, multi);
  (void)refine_multistart(P, again);
  EXPECT_TRUE(rep.accepted);
  EXPECT_TRUE(multi.feasible);
  EXPECT_EQ(rep.start_J.size(), 5u);
  EXPECT_LE(multi.J, one.J + 1e-9 * std::fabs(one.J));
  EXPECT_LE(multi.J, ga.J);
  EXPECT_EQ(multi.best_x, again.best_x);
  EXPECT_EQ(multi.J, again.J);
  EXPECT_TRUE(rep.exact);
}
