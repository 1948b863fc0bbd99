// Internal to isd_report: the state of one `isd reproduce` run and the steps that fill it.
//
// run_into (reproduce.cpp) is the sequence of steps below, in the order of the page's numbers:
// every step reads what earlier steps left in `Run` and appends its tables, figures, findings and
// summary.json entries. The order of those appends is the order of the output files, so a step
// must not be moved without checking that tables/, figures/ and summary.json stay the same.
// Each step is a free function over `Run`, so tests (tests/report/test_steps.cpp) can run the
// steps one by one and look at what each produced.
#pragma once

#include "artifacts.h"
#include "engine.h"

#include "isd/optim/optimize.h"
#include "isd/report/reproduce.h"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace isd::report::detail {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

/// Sizes of one run; `quick` shrinks every one of them.
struct RunSizes {
  unsigned ga_population, ga_generations;
  unsigned nsga_population, nsga_generations;
  unsigned cal_population, cal_generations;
  double cal_seconds, refine_seconds;
  double eval_duration_s;   ///< final simulation RMS of nonlinear designs
  double sweep_duration_s;  ///< ε sweeps (simulation, common road)
  int sweep_points;
  int freq_points;
  double window_from_s, window_to_s;  ///< time-history window shown
  double dt_s;
};
RunSizes sizes_for(bool quick);

/// Progress lines with the run's elapsed time, to options.progress and options.log.
struct Logger {
  const ReproduceOptions& o;
  Clock::time_point t0 = Clock::now();
  void operator()(const std::string& msg) const;
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }
};

/// RMS of BA, SWS, DTL (and CI) by `method`.
struct Eval {
  std::vector<double> rms, ci95;
  std::string method;
};

/// One layout's designs and results.
struct DesignResult {
  std::string label;           ///< e.g. "ours, nonlinear"
  std::vector<double> p;       ///< full parameter vector
  Eval eval;                   ///< final evaluation (covariance or simulation)
  Eval cov;                    ///< covariance of the linearisation (for every design)
  double J = 0;                ///< paper J of `eval` (simulated designs: common random numbers, see SimJ)
  double J_ci95 = NAN;         ///< simulated designs: 95 % half-width of J (jackknife over batches)
  std::vector<double> ratios;  ///< rms / passive rms, as J uses them (simulated: same road for both)
  double J_ga = NAN;           ///< ours: J after the GA alone (by the optimisation's method)
  double J_refined = NAN;      ///< ours: J after Ceres (by the optimisation's method), the better start
  double J_refine_from_ga = NAN, J_refine_from_paper = NAN;   ///< ours: J after Ceres from each start
  std::vector<std::pair<std::string, double>> refine_starts;  ///< ours: every start and its refined J
  std::uint64_t evaluations = 0;
  std::string refine_note;
  std::vector<optim::BoundReport> bounds;
};

struct Layout {
  std::string key;      ///< parallel | series
  std::string network;  ///< parallel_isd | series_isd
  LoadedModel lm;
  DesignResult paper_lin, paper_nl, ours_lin, ours_nl;
  std::vector<optim::ParetoPoint> front;               ///< every member the optimiser returned (flagged `feasible`)
  std::map<std::string, std::uint64_t> front_dropped;  ///< infeasible members of the final population, by reason
  unsigned nsga_population = 0;                        ///< the final population the front came from
  std::map<std::string, std::uint64_t> nsga_refused;   ///< scorings of the whole search the analysis refused, by status
  std::vector<bool> dominated;  ///< paper_lin, paper_nl, ours_lin, ours_nl vs the front (covariance ratios)
  unsigned nsga_evaluations = 0;
};

/// Everything one run computed so far and everything it will write.
struct Run {
  Run(const ReproduceOptions& options, fs::path out, std::string gnuplot_ver, const Logger& logger);

  const ReproduceOptions& o;
  fs::path dir;  ///< where the files go (the temporary directory of run_reproduce)
  std::string gnuplot_version;
  const Logger& log;
  RunSizes z;
  unsigned threads;  ///< resolved: never 0
  unsigned seed;     ///< o.seed as the optimisers take it

  json summary;
  std::vector<Table> tables;
  std::vector<Figure> figs;
  std::vector<std::string> findings;  ///< HTML-escaped sentences

  LoadedModel passive;
  std::vector<Layout> layouts;  ///< parallel, series
  sim::RoadSpec road;           ///< the run's road (after calibration)
  std::vector<double> p_passive;
  sim::SimOptions eval_so;       ///< final evaluations (and the base of the other simulations)
  std::vector<double> rms_pass;  ///< passive covariance RMS: the baseline of every J of a covariance design
  /// Passive simulation under eval_so: per output (BA SWS DTL) the sum of squares of each batch.
  /// A simulated design's J divides by these, not by rms_pass (common random numbers, see SimJ).
  std::vector<std::vector<double>> pass_batch_ss;

  double paper_J(const std::vector<double>& rms) const;
  const Table& table(const std::string& name) const;  ///< throws ReproduceError if absent
};

// ---- helpers shared by the steps (run.cpp) ----------------------------------------------------
std::array<int, 3> output_indices(const Model& m);
std::vector<double> with_params(const Model& m, const std::vector<std::pair<std::string, double>>& set);
double param(const Model& m, const std::vector<double>& p, const std::string& name);
Eval evaluate(const Model& m, const std::vector<double>& p, const sim::RoadSpec& road, sim::RmsMethod method,
              const sim::SimOptions& so, const std::string& what);
/// Per output (BA SWS DTL) the sum of squares over each of `batches` consecutive batches of a
/// simulation's samples (the last batch takes the remainder). Throws ReproduceError on failure.
std::vector<std::vector<double>> batch_sums_of_squares(const Model& m, const std::vector<double>& p,
                                                       const sim::RoadSpec& road, const sim::SimOptions& so,
                                                       const std::string& what, Eval* eval = nullptr);
/// J of a simulated design against the passive simulation on the same road realisation (the same
/// seed, dt and duration): r_k = √(Σ_b SS_design[k][b] / Σ_b SS_passive[k][b]). The road draw's own
/// fluctuation cancels in the ratio, so J is consistent; its 95 % half-width is the delete-one-batch
/// jackknife, t(0.975, B − 1)·√((B−1)/B·Σ(J₋ᵦ − J̄)²), of J without the penalty (a step, whose
/// crossing by one replicate says nothing about the noise).
/// The penalty applies only when a ratio exceeds 1 by more than its own half-width (ratio_ci95);
/// a ratio above 1 within it sets on_constraint (the design sits on the constraint, within noise).
struct SimJ {
  double J = NAN, ci95 = NAN;
  std::vector<double> ratios, ratio_ci95;
  bool on_constraint = false;
};
SimJ simulated_J(const std::vector<std::vector<double>>& design_ss, const std::vector<std::vector<double>>& passive_ss);
/// Evaluate a design by simulation with its J as SimJ (fills d.eval, d.J, d.J_ci95, d.ratios).
void evaluate_simulated(const Run& r, const Model& m, DesignResult& d, const std::string& what);
/// Evaluate by covariance: d.eval = d.cov, J and ratios against rms_pass.
void evaluate_exact(const Run& r, DesignResult& d);
inline double decrease(double v, double passive) { return 100.0 * (1.0 - v / passive); }
inline double rel_diff_pct(double ours, double theirs) { return 100.0 * (ours / theirs - 1.0); }
std::string iso_time();
json design_json(const Model& m, const DesignResult& d);
/// The linear-spring design problem of a layout (k1, b, c; eps = k3 = 0), or all variables if `nonlinear`.
optim::DesignProblem design_problem(const Run& r, const Model& m, bool nonlinear, sim::RmsMethod method);

// Colours used consistently in every figure: passive grey, linear ISD blue, nonlinear ISD red,
// harmonic balance orange, the paper's designs green.
inline const char* const kPassiveStyle = "lines lw 1.6 lc rgb '#555555'";
inline const char* const kLinearStyle = "lines lw 1.6 lc rgb '#1f77b4'";
inline const char* const kNonlinStyle = "lines lw 1.6 dt 2 lc rgb '#d62728'";
inline const char* const kHbStyle = "points pt 6 ps 0.7 lc rgb '#ff7f0e'";
inline const char* const kPaperStyle = "lines lw 1.6 dt 4 lc rgb '#2ca02c'";

// ---- the steps, in run order ------------------------------------------------------------------
void step_load_models(Run& r);     ///< step_calibration.cpp: passive, parallel_isd, series_isd
void step_calibration(Run& r);     ///< step_calibration.cpp: road, calibration tables, ISO 8608 findings
void step_baseline(Run& r);        ///< step_baseline.cpp: passive RMS (covariance + simulation)
void step_designs(Run& r);         ///< step_designs.cpp: paper's designs, GA + Ceres, NSGA-II fronts
void step_tables(Run& r);          ///< step_tables.cpp: Tables 3, 4, 5
void step_time_histories(Run& r);  ///< step_time.cpp: Figs. 3–8, the cubic term, Fig. 2 (road)
void step_frequency(Run& r);       ///< step_frequency.cpp: Figs. 9–11 and resonance peaks
void step_eps_sweeps(Run& r);      ///< step_eps.cpp: Figs. 12–17 and the ε sweep table
void step_pareto(Run& r);          ///< step_pareto.cpp: Pareto table and figures
/// step_pareto.cpp: "Dropped (LAYOUT): N infeasible of the final population of P (counts by reason)."
std::string dropped_note(const Layout& L);
void step_findings(Run& r);            ///< step_findings.cpp: per-layout findings, designs into summary
void step_write_artifacts(Run& r);     ///< step_html.cpp: tables/*.csv, figures (gnuplot)
void step_html(Run& r);                ///< step_html.cpp: report.html (needs the drawn PNGs)
ReproduceResult step_summary(Run& r);  ///< step_html.cpp: summary.json and the result

/// The head of report.html (DOCTYPE to <body>: CSS and the headless-browser self-check script).
extern const char* const kHtmlHead;

}  // namespace isd::report::detail
