// The steps of `isd reproduce` (report/src/run.h) run one at a time on a quick run's state: each
// produces its own tables, figures and findings and nothing else; and options.should_stop stops a
// run between steps with Interrupted, leaving nothing behind.
#include "run.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace isd::report;
using namespace isd::report::detail;
// Not `Run`: inside a test fixture that name is testing::Test::Run.
using RunState = isd::report::detail::Run;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("isd-steps-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ReproduceOptions quick_options() {
  ReproduceOptions o;
  o.seed = 7;
  o.quick = true;
  o.threads = 2;
  return o;
}

std::string slurp(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

std::set<std::string> table_names(const RunState& r, size_t from = 0) {
  std::set<std::string> s;
  for (size_t i = from; i < r.tables.size(); ++i) s.insert(r.tables[i].name);
  return s;
}

std::set<std::string> figure_names(const RunState& r, size_t from = 0) {
  std::set<std::string> s;
  for (size_t i = from; i < r.figs.size(); ++i) s.insert(r.figs[i].name);
  return s;
}

/// One quick run's state after the expensive steps (models, calibration, baseline, designs);
/// every test copies it and runs the steps it checks on the copy.
class Steps : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    options_ = std::make_unique<ReproduceOptions>(quick_options());
    logger_ = std::make_unique<Logger>(Logger{*options_});
    base_ = std::make_unique<RunState>(*options_, fs::path(), "gnuplot (not used)", *logger_);
    step_load_models(*base_);
    step_calibration(*base_);
    step_baseline(*base_);
    step_designs(*base_);
  }
  static void TearDownTestSuite() {
    base_.reset();
    logger_.reset();
    options_.reset();
    fs::remove_all(fs::temp_directory_path() / ("isd-steps-test-" + std::to_string(::getpid())));
  }
  /// A copy of the base state writing into its own directory.
  static RunState fresh(const std::string& name) {
    RunState r = *base_;
    r.dir = scratch(name);
    return r;
  }
  static std::unique_ptr<ReproduceOptions> options_;
  static std::unique_ptr<Logger> logger_;
  static std::unique_ptr<RunState> base_;
};
std::unique_ptr<ReproduceOptions> Steps::options_;
std::unique_ptr<Logger> Steps::logger_;
std::unique_ptr<RunState> Steps::base_;

TEST_F(Steps, EarlyStepsLeaveModelsRoadBaselineAndDesigns) {
  const RunState& r = *base_;
  ASSERT_EQ(r.layouts.size(), 2u);
  EXPECT_EQ(r.layouts[0].key, "parallel");
  EXPECT_EQ(r.layouts[1].key, "series");
  EXPECT_EQ(table_names(r), (std::set<std::string>{"calibration", "calibration_residuals", "passive"}));
  EXPECT_TRUE(r.figs.empty());
  ASSERT_EQ(r.rms_pass.size(), 3u);
  for (double v : r.rms_pass) EXPECT_GT(v, 0.0);
  EXPECT_NO_THROW(r.road.validate());
  for (const auto& L : r.layouts) {
    EXPECT_FALSE(L.ours_lin.p.empty());
    EXPECT_FALSE(L.ours_nl.p.empty());
    EXPECT_TRUE(std::isfinite(L.ours_lin.J_refined));
    EXPECT_FALSE(L.front.empty());
    EXPECT_EQ(L.dominated.size(), 4u);
  }
  EXPECT_TRUE(r.summary.contains("calibration"));
  EXPECT_TRUE(r.summary.contains("passive"));
}

TEST_F(Steps, TablesStepProducesTables345AndTheirCsvs) {
  RunState r = fresh("tables");
  const size_t before = r.tables.size();
  step_tables(r);
  EXPECT_EQ(table_names(r, before),
            (std::set<std::string>{"table3_designs", "table3_refinement", "table4_parallel", "table5_series"}));
  // J before and after refinement for each of our four designs.
  const Table& rt = r.table("table3_refinement");
  ASSERT_EQ(rt.rows.size(), 4u);
  for (const auto& row : rt.rows) {
    EXPECT_FALSE(row[3].empty());
    EXPECT_FALSE(row[4].empty());
    EXPECT_LE(std::stod(row[4]), std::stod(row[3]) * (1 + 1e-6))
        << row[0] << " " << row[1];  // refinement never worsens J
  }
  // The J row of Tables 4/5 states the simulated J's half-width.
  const auto& jrow = r.table("table4_parallel").rows.back();
  ASSERT_EQ(jrow[0], "J");
  EXPECT_FALSE(jrow[11].empty());
  EXPECT_TRUE(r.figs.empty());
  // Table 3: k1, b, c for the linear and k1, b, c, eps, k3 for the nonlinear design of each layout.
  EXPECT_EQ(r.table("table3_designs").rows.size(), 16u);
  EXPECT_EQ(r.table("table4_parallel").rows.size(), 4u);  // BA, SWS, DTL, J
  for (size_t i = before; i < r.tables.size(); ++i) {
    const fs::path csv = r.dir / (r.tables[i].name + ".csv");
    write_csv(r.tables[i], csv);
    std::ifstream is(csv);
    std::string header;
    std::getline(is, header);
    EXPECT_EQ(header.rfind(r.tables[i].columns[0], 0), 0u) << csv;
  }
}

TEST_F(Steps, TimeHistoryStepProducesFigs2To8AndTheCubicTerm) {
  RunState r = fresh("time");
  const size_t findings = r.findings.size();
  step_time_histories(r);
  EXPECT_EQ(figure_names(r),
            (std::set<std::string>{"fig02_road", "fig03_BA_parallel", "fig04_SWS_parallel", "fig05_DTL_parallel",
                                   "fig06_BA_series", "fig07_SWS_series", "fig08_DTL_series"}));
  EXPECT_EQ(r.table("cubic_term").rows.size(), 4u);
  EXPECT_EQ(r.findings.size(), findings + 1);
  EXPECT_TRUE(r.summary["cubic_term"].contains("series"));
}

TEST_F(Steps, FrequencyStepProducesFigs9To11AndPeaks) {
  RunState r = fresh("freq");
  step_frequency(r);
  EXPECT_EQ(figure_names(r), (std::set<std::string>{"fig09_BA_freq", "fig10_SWS_freq", "fig11_DTL_freq"}));
  for (const auto& f : r.figs) EXPECT_EQ(f.panels.size(), 2u) << f.name;
  EXPECT_FALSE(r.table("resonance_peaks").rows.empty());
}

TEST_F(Steps, EpsStepProducesFigs12To17AndTheSweepTable) {
  RunState r = fresh("eps");
  step_eps_sweeps(r);
  EXPECT_EQ(r.figs.size(), 6u);
  for (const auto& f : r.figs) EXPECT_NE(f.name.find("_eps_"), std::string::npos) << f.name;
  // 2 layouts × 2 designs × sweep_points values of ε.
  EXPECT_EQ(r.table("eps_sweep").rows.size(), static_cast<size_t>(4 * r.z.sweep_points));
  EXPECT_TRUE(r.summary.contains("eps_sweep_max_change_ppm_eql"));
}

TEST_F(Steps, ParetoStepListsEveryFeasibleFrontMemberAndCountsTheDropped) {
  RunState r = fresh("pareto");
  // Mark one feasible member infeasible (the quick run's tiny NSGA-II may have none): the table and
  // the figure must leave it out and say so.
  for (auto& L : r.layouts)
    for (auto& p : L.front)
      if (p.feasible && L.key == "series") {
        p.feasible = false;
        p.reason = "worse than the baseline in SWS (ratio 1.2)";
        break;
      }
  r.layouts[0].nsga_refused = {{"unstable", 3}};  // the search's refusals are counted too
  size_t feasible = 0;
  for (const auto& L : r.layouts)
    for (const auto& p : L.front) {
      feasible += p.feasible ? 1 : 0;
      EXPECT_EQ(p.feasible, p.reason.empty());
    }
  step_pareto(r);
  EXPECT_EQ(figure_names(r), (std::set<std::string>{"fig18_pareto_parallel", "fig19_pareto_series"}));
  const Table& pt = r.table("pareto");
  EXPECT_EQ(pt.rows.size(), feasible);
  for (const auto& row : pt.rows) EXPECT_LT(std::stod(row.back()), 100.0) << row[0];  // no penalised J
  EXPECT_NE(pt.note.find("Dropped (parallel)"), std::string::npos) << pt.note;
  EXPECT_NE(pt.note.find("Dropped (series)"), std::string::npos) << pt.note;
  EXPECT_NE(pt.note.find("the analysis refused 3 unstable"), std::string::npos) << pt.note;
  EXPECT_NE(r.figs[1].caption.find("non-dominated but infeasible"), std::string::npos) << r.figs[1].caption;
  // What the optimiser gave the report: a member is feasible exactly when it carries no penalty.
  for (const auto& L : base_->layouts)
    for (const auto& p : L.front) EXPECT_EQ(p.feasible, p.J < 100.0) << L.key << ": " << p.reason;
}

// Regression (#13 item 4): the report divided a single simulation of a design by the passive
// design's covariance RMS, so the road draw's own fluctuation (0.8–1.6 % low at seed 1) went
// straight into J. With the passive design simulated on the same road, the simulated J of a linear
// design must agree with its exact covariance J within the stated half-width, and that half-width
// must be small enough to mean something.
TEST_F(Steps, SimulatedJOfALinearDesignAgreesWithItsExactJWithinItsCi) {
  // The quick run's 20 s are too short for batch means; the normal run's final evaluations are 600 s.
  RunState r = *base_;
  r.eval_so.duration_s = 200.0;
  r.pass_batch_ss = batch_sums_of_squares(r.passive.model, r.p_passive, r.road, r.eval_so, "passive");
  double err_crn = 0, err_old = 0;
  for (const auto& L : r.layouts) {
    for (const DesignResult* src : {&L.paper_lin, &L.ours_lin}) {
      DesignResult sim_d = *src, exact = *src;
      evaluate_simulated(r, L.lm.model, sim_d, src->label);
      evaluate_exact(r, exact);
      ASSERT_TRUE(std::isfinite(sim_d.J_ci95));
      EXPECT_GT(sim_d.J_ci95, 0.0);
      EXPECT_LT(sim_d.J_ci95, 0.025 * exact.J) << L.key << " " << src->label;
      EXPECT_NEAR(sim_d.J, exact.J, sim_d.J_ci95) << L.key << " " << src->label;
      // The estimator the report used before: this simulation over the passive covariance RMS.
      Eval e;
      (void)batch_sums_of_squares(L.lm.model, src->p, r.road, r.eval_so, "design", &e);
      err_crn += std::fabs(sim_d.J - exact.J);
      err_old += std::fabs(r.paper_J(e.rms) - exact.J);
    }
  }
  // The road draw's own fluctuation cancels in the ratio (seed 7, 200 s: 0.013 against 0.042 summed
  // over the four designs).
  EXPECT_LT(err_crn, 0.5 * err_old) << err_crn << " vs " << err_old;
}

TEST(SimulatedJ, JackknifeOfEqualBatchesIsZeroAndRatiosAreRootsOfSums) {
  // Design = 4 × passive in every batch: every ratio is 2, J = 0.36·2 + 0.24·2 + 0.4·2 + 100, no spread.
  const std::vector<std::vector<double>> pass(3, std::vector<double>(5, 1.5));
  std::vector<std::vector<double>> des(3, std::vector<double>(5, 6.0));
  SimJ j = simulated_J(des, pass);
  EXPECT_NEAR(j.ratios[0], 2.0, 1e-15);
  EXPECT_NEAR(j.J, 102.0, 1e-12);
  EXPECT_NEAR(j.ci95, 0.0, 1e-12);  // the penalty applies to J, not to its half-width
  // Spread in one output's batches gives a positive half-width; the ratio uses the sums.
  des[0] = {0.5, 0.6, 0.7, 0.4, 0.55};
  j = simulated_J(des, pass);
  EXPECT_NEAR(j.ratios[0], std::sqrt(2.75 / 7.5), 1e-15);
  EXPECT_GT(j.ci95, 0.0);
  // A replicate that crosses the penalty's step (dropping the last batch makes the DTL ratio > 1)
  // must not turn the half-width into ~100: the step is not noise.
  std::vector<std::vector<double>> near(3, std::vector<double>(5, 1.0));
  near[2] = {1.6, 1.6, 1.6, 1.6, 0.9};
  j = simulated_J(near, pass);
  EXPECT_LT(j.J, 100.0);
  EXPECT_GT(j.ci95, 0.0);
  EXPECT_LT(j.ci95, 1.0);
  EXPECT_THROW(simulated_J(des, {pass[0]}), ReproduceError);
}

TEST(SimulatedJ, ARatioAboveOneWithinItsCiIsNotPenalised) {
  // A design on the DTL constraint: its simulated DTL ratio is 1.002 with batch spread ≫ 0.002
  // (regression: the series optimum, DTL = passive exactly, came out as J ≈ 100.94 in Table 5).
  const std::vector<std::vector<double>> pass(3, std::vector<double>(6, 1.0));
  std::vector<std::vector<double>> des(3, std::vector<double>(6, 0.8));
  des[2] = {0.90, 1.10, 0.95, 1.06, 0.98, 1.02402};
  SimJ j = simulated_J(des, pass);
  ASSERT_GT(j.ratios[2], 1.0);
  EXPECT_GT(j.ratio_ci95[2], j.ratios[2] - 1.0);
  EXPECT_TRUE(j.on_constraint);
  EXPECT_LT(j.J, 100.0);
  // Clearly worse (every batch 10 % above): penalised.
  des[2].assign(6, 1.21);
  j = simulated_J(des, pass);
  EXPECT_FALSE(j.on_constraint);
  EXPECT_GT(j.J, 100.0);
}

TEST_F(Steps, FindingsStepNeedsThePeaksAndFillsTheLayouts) {
  RunState r = fresh("findings");
  EXPECT_THROW(step_findings(r), ReproduceError);  // no resonance_peaks table yet
  step_frequency(r);
  const size_t findings = r.findings.size();
  step_findings(r);
  EXPECT_GE(r.findings.size(), findings + 7);  // 3 or 4 per layout, then the peaks
  EXPECT_EQ(r.summary["layouts"]["parallel"]["designs"].size(), 4u);
}

TEST_F(Steps, LaterStepsWriteFilesPageAndSummary) {
  RunState r = fresh("write");
  r.gnuplot_version = check_gnuplot(r.o.gnuplot);
  for (auto step : {step_tables, step_time_histories, step_frequency, step_eps_sweeps, step_pareto, step_findings,
                    step_write_artifacts, step_html})
    step(r);
  for (const auto& t : r.tables) EXPECT_TRUE(fs::is_regular_file(r.dir / "tables" / (t.name + ".csv"))) << t.name;
  for (const auto& f : r.figs) EXPECT_GT(fs::file_size(r.dir / "figures" / (f.name + ".png")), 0u) << f.name;
  EXPECT_TRUE(fs::is_regular_file(r.dir / "report.html"));
  const ReproduceResult res = step_summary(r);
  EXPECT_EQ(res.n_figures, 18);  // Figs. 2–19
  EXPECT_EQ(res.n_tables, static_cast<int>(r.tables.size()));
  EXPECT_TRUE(fs::is_regular_file(r.dir / "summary.json"));

  // The steps one by one are the whole run: run_reproduce with the same options writes the same tables.
  ReproduceOptions o = r.o;
  o.out_dir = (scratch("whole") / "out").string();
  run_reproduce(o);
  for (const auto& t : r.tables)
    EXPECT_EQ(slurp(r.dir / "tables" / (t.name + ".csv")), slurp(fs::path(o.out_dir) / "tables" / (t.name + ".csv")))
        << t.name;
}

TEST(Reproduce, ShouldStopAfterTheFirstStepThrowsInterruptedAndWritesNothing) {
  const fs::path parent = scratch("interrupted");
  ReproduceOptions o = quick_options();
  o.out_dir = (parent / "out").string();
  std::ostringstream log;
  o.log = &log;
  int asked = 0;
  o.should_stop = [&] { return ++asked >= 1; };
  EXPECT_THROW(run_reproduce(o), Interrupted);
  EXPECT_EQ(asked, 1);  // asked once, after the first step, and never again
  EXPECT_EQ(log.str().find("calibrating"), std::string::npos) << log.str();
  EXPECT_FALSE(fs::exists(o.out_dir));
  EXPECT_TRUE(fs::is_empty(parent));  // no temporary directory left
  try {
    run_reproduce(o);
    ADD_FAILURE() << "the second run was not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_STREQ(e.what(), "interrupted");
  }
  fs::remove_all(parent);
}

TEST(Reproduce, CalibrationStepSkippedUsesTheContractRoadAndTheShippedPassiveDesign) {
  ReproduceOptions o = quick_options();
  o.skip_calibration = true;
  const Logger logger{o};
  RunState r(o, fs::path(), "", logger);
  step_load_models(r);
  step_calibration(r);
  EXPECT_EQ(r.table("calibration").rows.at(0).at(0), "skipped");
  EXPECT_EQ(r.road.intensity_scale, 1.0);
  EXPECT_EQ(r.road.f0_hz, 0.01);
  EXPECT_EQ(r.p_passive, r.passive.model.defaults());
  EXPECT_EQ(table_names(r), (std::set<std::string>{"calibration"}));
}

}  // namespace

// A user's output name is written into a figure as it is: gnuplot's enhanced text would print
// `body_acc` as "body" with a subscript "acc" (and `^`, `{}`, `@`, `&`, `~` are markup too).
TEST(FigureText, UserNamesAreEscapedForGnuplotsEnhancedText) {
  EXPECT_EQ(isd::report::detail::gp_literal("body_acc"), "body\\_acc");
  EXPECT_EQ(isd::report::detail::gp_literal("a^b{c}@d&e~f"), "a\\^b\\{c\\}\\@d\\&e\\~f");
  EXPECT_EQ(isd::report::detail::gp_literal("BA"), "BA");
}
