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
  EXPECT_EQ(table_names(r, before), (std::set<std::string>{"table3_designs", "table4_parallel", "table5_series"}));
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
  EXPECT_EQ(figure_names(r), (std::set<std::string>{"fig02_road", "fig03_BA_parallel", "fig04_SWS_parallel",
                                                    "fig05_DTL_parallel", "fig06_BA_series", "fig07_SWS_series",
                                                    "fig08_DTL_series"}));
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

TEST_F(Steps, ParetoStepListsEveryFrontMember) {
  RunState r = fresh("pareto");
  step_pareto(r);
  EXPECT_EQ(figure_names(r), (std::set<std::string>{"fig18_pareto_parallel", "fig19_pareto_series"}));
  EXPECT_EQ(r.table("pareto").rows.size(), r.layouts[0].front.size() + r.layouts[1].front.size());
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
