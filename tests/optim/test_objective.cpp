// The paper's J, the penalty rule, infeasible designs, domination and bound reports.
#include "common.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace isd;
using namespace isd::optim;

TEST(PaperObjective, HandNumbers) {
  // Ratios 0.5 each: J1 = 0.6·0.5 + 0.4·0.5 = 0.5, J2 = 0.5, J = 0.6·0.5 + 0.4·0.5 = 0.5.
  const Objective a = paper_objective({1.0, 0.5, 2.0}, {2.0, 1.0, 4.0});
  EXPECT_DOUBLE_EQ(a.J1, 0.5);
  EXPECT_DOUBLE_EQ(a.J2, 0.5);
  EXPECT_DOUBLE_EQ(a.J, 0.5);
  EXPECT_FALSE(a.worse_than_passive);
  // Ratios (0.9, 0.8, 0.95): J1 = 0.54 + 0.32 = 0.86, J = 0.6·0.86 + 0.4·0.95 = 0.896 (w1 twice).
  const Objective b = paper_objective({0.9, 0.8, 0.95}, {1, 1, 1});
  EXPECT_NEAR(b.J1, 0.86, 1e-15);
  EXPECT_NEAR(b.J, 0.896, 1e-15);
}

TEST(PaperObjective, PenaltyWhenAnyRmsIsWorse) {
  const Objective worse = paper_objective_from_ratios(0.9, 0.8, 1.1);
  EXPECT_TRUE(worse.worse_than_passive);
  EXPECT_DOUBLE_EQ(worse.penalty, 100.0);
  EXPECT_NEAR(worse.J, 0.6 * 0.86 + 0.4 * 1.1 + 100.0, 1e-12);
  // Equal to the passive value is not worse.
  EXPECT_FALSE(paper_objective_from_ratios(1.0, 1.0, 1.0).worse_than_passive);
  // Each output alone triggers it.
  EXPECT_TRUE(paper_objective_from_ratios(1.0001, 0.5, 0.5).worse_than_passive);
  EXPECT_TRUE(paper_objective_from_ratios(0.5, 1.0001, 0.5).worse_than_passive);
  EXPECT_THROW(paper_objective({1, 1, 1}, {1, 0, 1}), std::invalid_argument);
}

TEST(Scorer, PassiveAgainstItselfScoresExactlyOne) {
  DesignProblem P = test::paper_problem("parallel_isd");
  P.model = test::reference("passive");
  P.base_params = P.model.defaults();
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "c", 0, 3000)};
  const Scorer s(P);
  const double k1 = P.base_params[static_cast<size_t>(P.model.param_index("k1"))];
  const double c = P.base_params[static_cast<size_t>(P.model.param_index("c"))];
  const Score sc = s.score({k1, c});
  ASSERT_TRUE(sc.feasible()) << sc.message;
  EXPECT_NEAR(sc.J, 1.0, 1e-12);  // 0.6·(0.6 + 0.4) + 0.4
  EXPECT_EQ(sc.parts.penalty, 0.0);
}

TEST(Scorer, InfeasibleDesignsAreFiniteAndRanked) {
  const Scorer par(test::paper_problem("parallel_isd"));
  const Scorer ser(test::paper_problem("series_isd"));
  // Parallel with no damper and no spring: undamped / no body support.
  for (const auto& x : std::vector<std::vector<double>>{{0, 0, 0}, {0, 300, 0}, {30000, 0, 0}, {0, 0, 3000}}) {
    const Score s = par.score(x);
    EXPECT_TRUE(std::isfinite(s.J));
    if (!s.feasible()) {
      EXPECT_GE(s.J, kInfeasibleScore) << s.message;
    }
  }
  // Series with b = 0: the inerter–damper branch is singular / degenerate.
  const Score sb = ser.score({20000, 0, 1500});
  EXPECT_TRUE(std::isfinite(sb.J));
  // Non-finite inputs and wrong sizes never reach the model.
  const Score nan = par.score({NAN, 1, 1});
  EXPECT_FALSE(nan.feasible());
  EXPECT_GE(nan.J, kInfeasibleScore);
  EXPECT_FALSE(par.score({1, 2}).feasible());
  // A stable, ordinary design is feasible with a J near 1.
  const Score ok = par.score({13005, 2.75, 1240});
  ASSERT_TRUE(ok.feasible()) << ok.message;
  EXPECT_GT(ok.J, 0.5);
  EXPECT_LT(ok.J, 200.0);
}

TEST(Scorer, EngineeringConstraintsAreConstraintsOfTheLanguage) {
  DesignProblem P = test::paper_problem("parallel_isd");
  const Scorer free(P);
  P.constraints.max_static_deflection_m = 0.15;  // m1·g/k1 ≤ 0.15 m → k1 ≥ 20 928 N/m
  const Scorer constrained(P);
  const Score a = free.score({13005, 2.75, 1240}), b = constrained.score({13005, 2.75, 1240});
  ASSERT_TRUE(a.feasible() && b.feasible());
  ASSERT_EQ(a.constraint_value.size(), 3u);  // the paper's three
  // Deflection 320·9.81/13005 = 0.2414 m > 0.15: the paper's flat penalty, and the constraint's sides.
  EXPECT_EQ(b.constraint_penalty, 100.0);
  EXPECT_FALSE(b.constraints_satisfied);
  EXPECT_EQ(b.J, b.objectives.at(0) + 100.0);
  ASSERT_EQ(b.constraint_value.size(), 4u);  // the paper's three, then the shorthand
  EXPECT_NEAR(b.constraint_value[3], 320 * 9.81 / 13005, 1e-12);
  EXPECT_EQ(b.constraint_bound[3], 0.15);
  EXPECT_FALSE(b.satisfied[3]);
  EXPECT_TRUE(constrained.score({25000, 2.75, 1240}).satisfied.at(3));

  DesignProblem Q = test::paper_problem("parallel_isd");
  Q.constraints.min_body_frequency_hz = 1.2;  // √(13005/320)/2π = 1.0146 Hz
  const Score q = Scorer(Q).score({13005, 2.75, 1240});
  EXPECT_EQ(q.constraint_penalty, 100.0);
  EXPECT_FALSE(q.satisfied.at(3));
  EXPECT_NEAR(q.constraint_value.back(), std::sqrt(13005.0 / 320) / (2 * M_PI), 1e-12);
}

TEST(Scorer, RejectsMalformedProblems) {
  DesignProblem P = test::paper_problem("parallel_isd");
  P.variables.clear();
  EXPECT_THROW(Scorer{P}, std::invalid_argument);
  P = test::paper_problem("parallel_isd");
  P.baseline_model = Model();
  EXPECT_THROW(Scorer{P}, std::invalid_argument);
  P = test::paper_problem("parallel_isd");
  P.outputs = {"BA", "SWS", "nope"};
  EXPECT_THROW(Scorer{P}, std::invalid_argument);
  EXPECT_THROW(make_variable(P.model, "zz", 0, 1), std::invalid_argument);
  EXPECT_THROW(make_variable(P.model, "k1", 2, 1), std::invalid_argument);
}

TEST(Scorer, VariablesFromModelBoundsFollowParamLines) {
  const auto vars = variables_from_model_bounds(test::reference("parallel_isd"));
  std::vector<std::string> names;
  for (const auto& v : vars) names.push_back(v.name);
  EXPECT_EQ(names, (std::vector<std::string>{"k1", "b", "c", "eps", "k3"}));
}

TEST(Scorer, ParallelScoringIsIndependentOfThreadCount) {
  const Scorer s(test::paper_problem("series_isd"));
  std::vector<std::vector<double>> xs;
  for (int i = 0; i < 37; ++i) xs.push_back({1000.0 + 800.0 * i, 7.5 * i, 3000.0 - 80.0 * i});
  const auto a = s.score_all(xs, 1), b = s.score_all(xs, 3), c = s.score_all(xs, 8);
  for (size_t i = 0; i < xs.size(); ++i) {
    EXPECT_EQ(a[i].J, b[i].J);
    EXPECT_EQ(a[i].J, c[i].J);
    EXPECT_EQ(a[i].J, s.score(xs[i]).J);
  }
}

TEST(Domination, Basics) {
  EXPECT_TRUE(dominates({1, 1, 1}, {1, 2, 1}));
  EXPECT_FALSE(dominates({1, 1, 1}, {1, 1, 1}));
  EXPECT_FALSE(dominates({1, 3, 1}, {2, 2, 2}));
  ParetoPoint p;
  p.ratios = {0.9, 0.9, 0.9};
  const auto d = dominated_by_front({p}, {{0.95, 0.9, 0.99}, {0.8, 1.0, 1.0}, {0.9, 0.9, 0.9}});
  EXPECT_EQ(d, (std::vector<bool>{true, false, false}));
}

TEST(BoundReport, SaysWhereTheOptimumLies) {
  const std::vector<DesignVariable> vars{{"k1", 3, 0, 30000}, {"b", 4, 0, 300}, {"c", 5, 0, 3000}};
  const auto r = bound_report(vars, {90, 300, 1500});
  EXPECT_NEAR(r[0].position, 0.003, 1e-12);
  EXPECT_NE(r[0].note.find("0.30 % of its range above the lower bound"), std::string::npos) << r[0].note;
  EXPECT_NE(r[1].note.find("upper bound"), std::string::npos);
  EXPECT_NE(r[2].note.find("interior"), std::string::npos);
}

TEST(Stop, FlagIsSetAndCleared) {
  clear_stop();
  EXPECT_FALSE(stop_requested());
  request_stop();
  EXPECT_TRUE(stop_requested());
  clear_stop();
  EXPECT_FALSE(stop_requested());
}
