// `isd reproduce`: the seed paper, step by step (docs/report.md explains every number).
//
// The order below is the order of the page: calibration → passive baseline → the paper's designs
// evaluated with our models → our optimisations (GA + Ceres) → time histories → frequency responses
// → ε sweeps → Pareto fronts → findings. Every sentence of the findings is formatted from numbers
// computed in this run.
#include "isd/report/reproduce.h"

#include "artifacts.h"
#include "engine.h"
#include "paper.h"

#include "isd/optim/calibrate.h"
#include "isd/optim/optimize.h"
#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"
#include "isd/sim/road.h"
#include "isd/support/files.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>
#include <thread>

namespace isd::report {

namespace {

using namespace detail;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;

/// Sizes of one run; `quick` shrinks every one of them.
struct RunSizes {
  unsigned ga_population, ga_generations;
  unsigned nsga_population, nsga_generations;
  unsigned cal_population, cal_generations;
  double cal_seconds, refine_seconds;
  double eval_duration_s;    ///< final simulation RMS of nonlinear designs
  double sweep_duration_s;   ///< ε sweeps (simulation, common road)
  int sweep_points;
  int freq_points;
  double window_from_s, window_to_s;  ///< time-history window shown
  double dt_s;
};

RunSizes sizes_for(bool quick) {
  if (quick) return {12, 2, 12, 2, 8, 2, 2.0, 0.5, 20.0, 10.0, 3, 40, 5.0, 10.0, 1e-3};
  // Normal run: the paper's GA exactly; NSGA-II and the calibration large enough to converge; the
  // simulation lengths make the 95 % half-widths ≈ 1 % (final) and keep the run under 2 minutes.
  return {paper::kGaPopulation, paper::kGaGenerations, 100, 100, 40, 60, 20.0, 5.0, 600.0, 200.0, 21, 400, 5.0, 10.0,
          1e-3};
}

struct Logger {
  const ReproduceOptions& o;
  Clock::time_point t0 = Clock::now();
  void operator()(const std::string& msg) const {
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    std::ostringstream os;
    os << "[reproduce " << std::fixed << std::setprecision(1) << std::setw(5) << t << " s] " << msg;
    if (o.progress) o.progress(os.str());
    if (o.log != nullptr) *o.log << os.str() << "\n" << std::flush;
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }
};

/// The three scored outputs' indices in a model.
std::array<int, 3> output_indices(const Model& m) {
  std::array<int, 3> idx{};
  for (int k = 0; k < 3; ++k) {
    idx[k] = m.output_index(paper::kOutputs[k]);
    if (idx[k] < 0) throw ReproduceError("model '" + m.name() + "' has no output " + paper::kOutputs[k]);
  }
  return idx;
}

std::vector<double> pick3(const std::vector<double>& v, const std::array<int, 3>& idx) {
  if (v.empty()) return {};
  return {v[idx[0]], v[idx[1]], v[idx[2]]};
}

/// A parameter vector of `m` from its defaults with named overrides.
std::vector<double> with_params(const Model& m, const std::vector<std::pair<std::string, double>>& set) {
  std::vector<double> p = m.defaults();
  for (const auto& [name, v] : set) {
    const int i = m.param_index(name);
    if (i < 0) throw ReproduceError("model '" + m.name() + "' has no parameter " + name);
    p[static_cast<size_t>(i)] = v;
  }
  return p;
}

double param(const Model& m, const std::vector<double>& p, const std::string& name) {
  const int i = m.param_index(name);
  if (i < 0) throw ReproduceError("model '" + m.name() + "' has no parameter " + name);
  return p[static_cast<size_t>(i)];
}

/// RMS of BA, SWS, DTL (and CI) by `method`; a failure of a design we must evaluate is an error.
struct Eval {
  std::vector<double> rms, ci95;
  std::string method;
};
Eval evaluate(const Model& m, const std::vector<double>& p, const sim::RoadSpec& road, sim::RmsMethod method,
              const sim::SimOptions& so, const std::string& what) {
  const sim::RmsResult r = sim::rms(m, p, road, method, so);
  if (!r.ok())
    throw ReproduceError("evaluating " + what + " by " + sim::to_string(method) + ": " + sim::to_string(r.status) +
                         ": " + r.message);
  const auto idx = output_indices(m);
  return {pick3(r.rms, idx), pick3(r.ci95, idx), sim::to_string(method)};
}

double decrease(double v, double passive) { return 100.0 * (1.0 - v / passive); }
double rel_diff_pct(double ours, double theirs) { return 100.0 * (ours / theirs - 1.0); }

/// One layout's designs and results.
struct DesignResult {
  std::string label;                 ///< e.g. "ours, nonlinear"
  std::vector<double> p;             ///< full parameter vector
  Eval eval;                         ///< final evaluation (covariance or simulation)
  Eval cov;                          ///< covariance of the linearisation (for every design)
  double J = 0;                      ///< paper J of `eval`
  double J_ga = NAN;                 ///< ours: J after the GA alone (by the optimisation's method)
  double J_refined = NAN;            ///< ours: J after Ceres (by the optimisation's method), the better start
  double J_refine_from_ga = NAN, J_refine_from_paper = NAN;  ///< ours: J after Ceres from each start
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
  std::vector<optim::ParetoPoint> front;
  std::vector<bool> dominated;  ///< paper_lin, paper_nl, ours_lin, ours_nl vs the front (covariance ratios)
  unsigned nsga_evaluations = 0;
};

/// The cubic term against the linear one along a simulated deflection history x(t):
/// RMS(eps·k3·x³)/RMS(k1·x), and the Gaussian prediction √15·eps·k3·σ²/k1 (E x⁶ = 15σ⁶).
struct CubicSize {
  double measured = 0, gaussian = 0, sws_rms = 0, max_abs_x = 0;
};
CubicSize cubic_size(const sim::TimeHistory& th, int sws_index, double k1, double eps, double k3) {
  const auto& x = th.y[static_cast<size_t>(sws_index)];
  double s2 = 0, s6 = 0, mx = 0;
  for (double v : x) {
    s2 += v * v;
    s6 += v * v * v * v * v * v;
    mx = std::max(mx, std::fabs(v));
  }
  const double n = static_cast<double>(std::max<size_t>(1, x.size()));
  CubicSize c;
  c.sws_rms = std::sqrt(s2 / n);
  c.max_abs_x = mx;
  c.measured = (k1 > 0 && s2 > 0) ? eps * k3 * std::sqrt(s6 / n) / (k1 * std::sqrt(s2 / n)) : NAN;
  c.gaussian = k1 > 0 ? std::sqrt(15.0) * eps * k3 * c.sws_rms * c.sws_rms / k1 : NAN;
  return c;
}

std::string iso_time() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// Colours used consistently in every figure: passive grey, linear ISD blue, nonlinear ISD red,
// harmonic balance orange, the paper's designs green.
const char* kPassiveStyle = "lines lw 1.6 lc rgb '#555555'";
const char* kLinearStyle = "lines lw 1.6 lc rgb '#1f77b4'";
const char* kNonlinStyle = "lines lw 1.6 dt 2 lc rgb '#d62728'";
const char* kHbStyle = "points pt 6 ps 0.7 lc rgb '#ff7f0e'";
const char* kPaperStyle = "lines lw 1.6 dt 4 lc rgb '#2ca02c'";

json design_json(const Model& m, const DesignResult& d) {
  json j;
  j["label"] = d.label;
  for (int i = 0; i < m.n_params(); ++i) j["params"][m->param_names[i]] = d.p[static_cast<size_t>(i)];
  j["method"] = d.eval.method;
  for (int k = 0; k < 3; ++k) {
    j["rms"][paper::kOutputs[k]] = d.eval.rms[k];
    if (!d.eval.ci95.empty()) j["ci95"][paper::kOutputs[k]] = d.eval.ci95[k];
    j["rms_covariance"][paper::kOutputs[k]] = d.cov.rms[k];
  }
  j["J"] = d.J;
  if (std::isfinite(d.J_ga)) j["J_ga"] = d.J_ga;
  if (std::isfinite(d.J_refined)) j["J_refined"] = d.J_refined;
  if (std::isfinite(d.J_refine_from_ga)) j["J_refined_from_ga_best"] = d.J_refine_from_ga;
  if (std::isfinite(d.J_refine_from_paper)) j["J_refined_from_paper_design"] = d.J_refine_from_paper;
  for (const auto& [from, J] : d.refine_starts) j["refine_starts"].push_back({{"from", from}, {"J", J}});
  if (d.evaluations) j["evaluations"] = d.evaluations;
  if (!d.refine_note.empty()) j["refine"] = d.refine_note;
  return j;
}

/// The run itself, writing into `dir` (the temporary directory).
ReproduceResult run_into(const ReproduceOptions& o, const fs::path& dir, const std::string& gnuplot_version,
                         const Logger& log) {
  const RunSizes z = sizes_for(o.quick);
  const unsigned threads =
      o.threads > 0 ? static_cast<unsigned>(o.threads) : std::max(1u, std::thread::hardware_concurrency());
  const unsigned seed = static_cast<unsigned>(o.seed);
  json summary;
  summary["settings"] = {{"seed", o.seed},
                         {"quick", o.quick},
                         {"threads", threads},
                         {"out_dir", o.out_dir},
                         {"skip_calibration", o.skip_calibration}};
  summary["started_utc"] = iso_time();
  std::vector<Table> tables;
  std::vector<Figure> figs;
  std::vector<std::string> findings;  // HTML-escaped sentences

  // ---- models -------------------------------------------------------------------------------
  log("loading the shipped networks passive, parallel_isd, series_isd");
  const LoadedModel passive = load_model("passive");
  std::vector<Layout> layouts(2);
  layouts[0].key = "parallel";
  layouts[0].network = "parallel_isd";
  layouts[1].key = "series";
  layouts[1].network = "series_isd";
  for (auto& L : layouts) L.lm = load_model(L.network);
  summary["models"] = {{"passive", passive.source},
                       {"parallel_isd", layouts[0].lm.source},
                       {"series_isd", layouts[1].lm.source}};

  // ---- road and calibration -----------------------------------------------------------------
  sim::RoadSpec road;
  if (o.road_class) road.road_class = *o.road_class;
  if (o.speed_m_per_s) road.speed_m_per_s = *o.speed_m_per_s;
  if (o.g0_m3) road.g0_m3 = *o.g0_m3;
  road.validate();

  std::vector<double> p_passive = passive.model.defaults();
  Table cal_table{"calibration", "Calibration: what the paper leaves unstated, identified from its own RMS tables",
                  {"quantity", "value", "relative_standard_error", "note"}, {}, ""};
  json cal_json;
  if (!o.skip_calibration) {
    log("calibrating passive k1, c, intensity scale s and f0 against the paper's 15 published RMS values");
    const auto cases = optim::paper_calibration_cases(passive.model, layouts[0].lm.model, layouts[1].lm.model);
    optim::CalibrationOptions co;
    co.population = z.cal_population;
    co.generations = z.cal_generations;
    co.seed = seed;
    co.threads = threads;
    co.max_solver_time_s = z.cal_seconds;
    const optim::CalibrationResult cr = optim::calibrate(cases, road, co);
    const double k1 = cr.estimates.at("passive_k1"), c = cr.estimates.at("passive_c");
    p_passive = with_params(passive.model, {{"k1", k1}, {"c", c}});
    road.intensity_scale = o.intensity_scale.value_or(cr.estimates.at("intensity_scale"));
    road.f0_hz = o.f0_hz.value_or(cr.estimates.at("f0"));
    for (const auto& [name, v] : cr.estimates) {
      const auto it = cr.relative_standard_errors.find(name);
      cal_table.rows.push_back({name, fmt(v, 6), it == cr.relative_standard_errors.end() ? "" : fmt(it->second, 3),
                                name == "intensity_scale" && o.intensity_scale   ? "overridden by the user"
                                : name == "f0" && o.f0_hz                        ? "overridden by the user"
                                                                                 : "estimate"});
    }
    cal_table.rows.push_back({"max_relative_residual", fmt(cr.max_relative_residual, 4), "", "max |model/paper − 1|"});
    cal_table.rows.push_back({"rms_relative_residual", fmt(cr.rms_relative_residual, 4), "", ""});
    cal_table.note = "Residuals model/paper − 1 over the paper's passive RMS and its four Table 3 designs (Tables 4, 5), "
                     "minimised globally (pagmo2) then by Ceres; " +
                     std::to_string(cr.evaluations) + " model evaluations. " + cr.termination;
    Table resid{"calibration_residuals", "Calibration residuals at the estimate",
                {"quantity", "paper", "model", "relative_residual_pct", "printed_precision_pct"}, {}, ""};
    for (const auto& r : cr.residuals)
      resid.rows.push_back({r.quantity, fmt(r.paper, 5), fmt(r.model, 5), pct(100 * r.relative),
                            fmt(100 * r.precision_relative, 2)});
    tables.push_back(cal_table);
    tables.push_back(resid);
    cal_json["estimates"] = cr.estimates;
    cal_json["relative_standard_errors"] = cr.relative_standard_errors;
    cal_json["max_relative_residual"] = cr.max_relative_residual;
    cal_json["notes"] = cr.notes;
    cal_json["evaluations"] = cr.evaluations;
    cal_json["settings"] = {{"population", co.population}, {"generations", co.generations}, {"seed", co.seed},
                            {"max_solver_time_s", co.max_solver_time_s}};
    std::ostringstream f;
    f << "Calibration: the paper's 15 published RMS values are matched with passive k1 = " << fmt(k1, 5)
      << " N/m, c = " << fmt(c, 5) << " N·s/m, intensity scale s = " << fmt(cr.estimates.at("intensity_scale"), 4)
      << " and f0 = " << fmt(cr.estimates.at("f0"), 3) << " Hz; the largest relative residual is "
      << pct(100 * cr.max_relative_residual) << " %.";
    findings.push_back(html_escape(f.str()));
    for (const auto& n : cr.notes) findings.push_back(html_escape("Calibration note: " + n));
  } else {
    road.intensity_scale = o.intensity_scale.value_or(1.0);
    road.f0_hz = o.f0_hz.value_or(0.01);
    cal_table.rows.push_back({"skipped", "", "", "contract defaults s = 1, f0 = 0.01 Hz; passive k1, c as shipped"});
    tables.push_back(cal_table);
  }
  road.validate();
  summary["calibration"] = cal_json;
  summary["road"] = {{"class", std::string(1, road.road_class)},
                     {"speed_m_per_s", road.speed_m_per_s},
                     {"g0_m3", road.g0()},
                     {"n0_per_m", road.n0_per_m},
                     {"f0_hz", road.f0_hz},
                     {"intensity_scale", road.intensity_scale},
                     {"model", "q' = -2 pi f0 q + 2 pi n0 sqrt(s G0 v) w, E[w(t)w(t+tau)] = delta(tau)"}};

  // The ISO 8608 factor-2 question, computed. ISO 8608 defines the spatial one-sided PSD
  // Gd(n) = G0 (n/n0)^−2; the filter's spatial PSD is G(f = n v)·v. Their ratio, far above the
  // cut-off (n ≫ f0/v), is the convention factor; at n0 itself the cut-off also matters.
  {
    sim::RoadSpec unit = road;
    unit.intensity_scale = 1.0;
    const double v = road.speed_m_per_s;
    const double f_hi = 1000.0 * std::max(road.f0_hz, road.n0_per_m * v);
    const double n_hi = f_hi / v;
    const double iso_hi = road.g0() * std::pow(n_hi / road.n0_per_m, -2.0);
    const double factor = unit.displacement_psd_one_sided(f_hi) * v / iso_hi;
    const double ratio_run_n0 = road.displacement_psd_one_sided(road.n0_per_m * v) * v / road.g0();
    summary["iso8608"] = {{"contract_over_iso_psd_far_above_cutoff_s1", factor},
                          {"iso_equivalent_intensity_scale", 1.0 / factor},
                          {"run_psd_over_g0_at_n0", ratio_run_n0}};
    std::ostringstream s;
    s << "Road intensity (ISO 8608 factor 2): far above the cut-off the contract's δ-correlated w with s = 1 gives a "
         "spatial PSD "
      << fmt(factor, 4) << " × ISO 8608's Gd(n) = G0 (n/n0)^−2, so s = " << fmt(1.0 / factor, 4)
      << " is ISO 8608's road. The calibrated s = " << fmt(road.intensity_scale, 4) << " is "
      << (std::fabs(road.intensity_scale - 1.0 / factor) < std::fabs(road.intensity_scale - 1.0)
              ? "closer to ISO 8608's convention than to the contract's literal formula (s = 1)"
              : "closer to the contract's literal formula (s = 1) than to ISO 8608's convention")
      << "; with the run's f0 = " << fmt(road.f0_hz, 3) << " Hz the PSD at n0 is " << fmt(ratio_run_n0, 4)
      << " × G0 (Fig. 2, right).";
    findings.push_back(html_escape(s.str()));
    if (!o.skip_calibration && !o.f0_hz) {
      std::ostringstream f;
      f << "Cut-off frequency: Table 1 prints f0 = 0.01 Hz, but the paper's RMS tables are matched with f0 = "
        << fmt(road.f0_hz, 3) << " Hz (" << fmt(road.f0_hz / 0.01, 3)
        << " × the printed value); the road that produced the paper's numbers was not the one Table 1 describes, "
           "or the tables were computed with other parameters than printed.";
      findings.push_back(html_escape(f.str()));
    }
  }

  // ---- passive baseline -------------------------------------------------------------------
  log("passive baseline (covariance, and simulation for its confidence interval)");
  sim::SimOptions eval_so;
  eval_so.duration_s = z.eval_duration_s;
  eval_so.dt_s = z.dt_s;
  eval_so.seed = o.seed;
  const Eval pass_cov = evaluate(passive.model, p_passive, road, sim::RmsMethod::Covariance, eval_so, "passive");
  const Eval pass_sim = evaluate(passive.model, p_passive, road, sim::RmsMethod::Simulation, eval_so, "passive");
  const std::vector<double> rms_pass = pass_cov.rms;
  {
    Table t{"passive", "Passive baseline: RMS under the run's road",
            {"output", "unit", "paper", "ours_covariance", "diff_pct", "ours_simulation", "ci95"}, {}, ""};
    for (int k = 0; k < 3; ++k)
      t.rows.push_back({paper::kOutputs[k], paper::kUnits[k], fmt(paper::kPassiveRms[k]), fmt(rms_pass[k]),
                        pct(rel_diff_pct(rms_pass[k], paper::kPassiveRms[k])), fmt(pass_sim.rms[k]),
                        fmt(pass_sim.ci95[k], 2)});
    t.note = "Passive k1 = " + fmt(param(passive.model, p_passive, "k1")) + " N/m, c = " +
             fmt(param(passive.model, p_passive, "c")) + " N·s/m. Covariance: exact stationary RMS (Lyapunov). "
             "Simulation: RK4, dt = " + fmt(eval_so.dt_s, 2) + " s, " + fmt(eval_so.duration_s, 3) +
             " s after a 5 s transient, seed " + std::to_string(o.seed) + ", 95 % half-width by batch means.";
    tables.push_back(t);
  }
  summary["passive"] = {{"params", {{"k1", param(passive.model, p_passive, "k1")}, {"c", param(passive.model, p_passive, "c")}}},
                        {"rms_covariance", rms_pass}, {"rms_simulation", pass_sim.rms}, {"ci95", pass_sim.ci95}};

  auto paper_J = [&](const std::vector<double>& rms) { return optim::paper_objective(rms, rms_pass).J; };

  // ---- per layout: the paper's designs and ours --------------------------------------------
  unsigned seed_k = 0;
  for (auto& L : layouts) {
    const Model& m = L.lm.model;
    for (const auto& d : paper::kDesigns) {
      if (d.layout != L.key) continue;
      const bool nl = d.spring == "nonlinear";
      DesignResult& r = nl ? L.paper_nl : L.paper_lin;
      r.label = "paper, " + d.spring;
      r.p = with_params(m, {{"k1", d.k1}, {"b", d.b}, {"c", d.c}, {"eps", d.eps}, {"k3", d.k3}});
      r.cov = evaluate(m, r.p, road, sim::RmsMethod::Covariance, eval_so, r.label + " " + L.key);
      r.eval = nl ? evaluate(m, r.p, road, sim::RmsMethod::Simulation, eval_so, r.label + " " + L.key) : r.cov;
      r.J = paper_J(r.eval.rms);
    }

    // Nonlinear first, so that its optimum can seed the linear refinement.
    for (int nl = 1; nl >= 0; --nl) {
      DesignResult& r = nl ? L.ours_nl : L.ours_lin;
      r.label = nl ? "ours, nonlinear" : "ours, linear";
      optim::DesignProblem prob;
      prob.model = m;
      prob.base_params = with_params(m, {{"eps", 0.0}, {"k3", 0.0}});
      for (const auto& v : optim::variables_from_model_bounds(m))
        if (nl || (v.name != "eps" && v.name != "k3")) prob.variables.push_back(v);
      prob.road = road;
      // Linear designs: covariance is exact. Nonlinear designs: equivalent linearisation — the cubic
      // term is ~1e-7 of the linear one (measured below), so it agrees with simulation to far below
      // the simulation's own noise, at a thousandth of the cost.
      prob.method = nl ? sim::RmsMethod::EquivalentLinearization : sim::RmsMethod::Covariance;
      prob.baseline_rms = rms_pass;
      optim::GaOptions go;
      go.population = z.ga_population;
      go.generations = z.ga_generations;
      go.crossover_probability = paper::kGaCrossover;
      go.mutation_probability = paper::kGaMutation;
      go.seed = seed + 100 + seed_k++;
      go.threads = threads;
      log("paper GA (pop " + std::to_string(go.population) + ", " + std::to_string(go.generations) + " gens, seed " +
          std::to_string(go.seed) + ") for the " + (nl ? "nonlinear " : "linear ") + L.key + " ISD, method " +
          sim::to_string(prob.method));
      optim::OptimizeResult res = optim::optimize_paper_ga(prob, go);
      r.J_ga = res.J;
      r.evaluations = res.evaluations;
      optim::RefineOptions ro;
      ro.max_solver_time_s = z.refine_seconds;
      // Several Ceres starts: the GA's best, the paper's own design of this layout and spring, and
      // (linear designs) our nonlinear optimum's k1, b, c. J has corners at the bounds and the
      // penalty's cliff, so one local start can stall on the wrong side of the cliff; the lowest J is
      // kept (each start's result is in summary.json).
      const optim::Scorer scorer(prob);
      auto start_at = [&](const std::vector<double>& p_full) {
        optim::OptimizeResult st = res;
        st.best_x.clear();
        for (const auto& v : prob.variables) st.best_x.push_back(p_full[static_cast<size_t>(v.index)]);
        const optim::Score sc = scorer.score(st.best_x);
        st.best_params = scorer.params(st.best_x);
        st.J = sc.J;
        st.rms = sc.rms;
        st.bounds = optim::bound_report(prob.variables, st.best_x);
        return st;
      };
      std::vector<std::pair<std::string, optim::OptimizeResult>> starts{{"the GA's best", res}};
      starts.emplace_back("the paper's design", start_at((nl ? L.paper_nl : L.paper_lin).p));
      if (!nl) starts.emplace_back("our nonlinear optimum's k1, b, c", start_at(L.ours_nl.p));
      size_t best = 0;
      std::vector<std::string> terms;
      for (size_t i = 0; i < starts.size(); ++i) {
        const optim::RefineReport rep = optim::refine(prob, starts[i].second, ro);
        terms.push_back(rep.termination);
        r.refine_starts.emplace_back(starts[i].first, starts[i].second.J);
        if (starts[i].second.J < starts[best].second.J) best = i;
      }
      r.J_refine_from_ga = starts[0].second.J;
      r.J_refine_from_paper = starts[1].second.J;
      res = starts[best].second;
      r.J_refined = res.J;
      r.refine_note = "kept the start from " + starts[best].first + "; " + terms[best];
      r.bounds = res.bounds;
      r.p = res.best_params;
      r.cov = evaluate(m, r.p, road, sim::RmsMethod::Covariance, eval_so, r.label + " " + L.key);
      r.eval = nl ? evaluate(m, r.p, road, sim::RmsMethod::Simulation, eval_so, r.label + " " + L.key) : r.cov;
      r.J = paper_J(r.eval.rms);
      log("  J after GA " + fmt(r.J_ga, 6) + ", after Ceres " + fmt(r.J_refined, 6) + " (" + r.refine_note + ")");
    }

    log("NSGA-II Pareto front of the linear " + L.key + " ISD (k1, b, c; covariance)");
    {
      optim::DesignProblem prob;
      prob.model = m;
      prob.base_params = with_params(m, {{"eps", 0.0}, {"k3", 0.0}});
      for (const auto& v : optim::variables_from_model_bounds(m))
        if (v.name != "eps" && v.name != "k3") prob.variables.push_back(v);
      prob.road = road;
      prob.method = sim::RmsMethod::Covariance;
      prob.baseline_rms = rms_pass;
      optim::Nsga2Options no;
      no.population = z.nsga_population;
      no.generations = z.nsga_generations;
      no.seed = seed + 200 + seed_k++;
      no.threads = threads;
      const optim::OptimizeResult res = optim::optimize_nsga2(prob, no);
      L.front = res.pareto;
      L.nsga_evaluations = static_cast<unsigned>(res.evaluations);
      std::vector<std::vector<double>> pts;
      // The front holds ratios to the passive RMS: compare like with like.
      for (const DesignResult* d : {&L.paper_lin, &L.paper_nl, &L.ours_lin, &L.ours_nl}) {
        std::vector<double> r = d->cov.rms;
        for (size_t k = 0; k < r.size() && k < rms_pass.size(); ++k) r[k] /= rms_pass[k];
        pts.push_back(r);
      }
      L.dominated = optim::dominated_by_front(L.front, pts);
    }
  }

  // ---- Tables 3, 4, 5 ------------------------------------------------------------------------
  {
    Table t3{"table3_designs", "Table 3: optimised parameters — the paper's and ours",
             {"layout", "spring", "parameter", "unit", "paper", "ours", "ours_position_in_range"}, {}, ""};
    const std::map<std::string, std::string> units{{"k1", "N/m"}, {"b", "kg"}, {"c", "N·s/m"}, {"eps", "-"}, {"k3", "N/m³"}};
    for (const auto& L : layouts) {
      const Model& m = L.lm.model;
      for (int nl = 0; nl < 2; ++nl) {
        const DesignResult& pr = nl ? L.paper_nl : L.paper_lin;
        const DesignResult& us = nl ? L.ours_nl : L.ours_lin;
        for (const char* name : {"k1", "b", "c", "eps", "k3"}) {
          if (!nl && (std::string(name) == "eps" || std::string(name) == "k3")) continue;
          std::string pos;
          for (const auto& b : us.bounds)
            if (b.name == name) pos = pct(100 * b.position) + " %";
          t3.rows.push_back({L.key, nl ? "nonlinear" : "linear", name, units.at(name), fmt(param(m, pr.p, name)),
                             fmt(param(m, us.p, name)), pos});
        }
      }
    }
    t3.note = "Ours: the paper's GA (population " + std::to_string(z.ga_population) + ", " +
              std::to_string(z.ga_generations) + " generations, crossover 0.8, mutation 0.2; pagmo2 sga, seeded) "
              "then Ceres refinement. Linear designs fix eps = k3 = 0. Position: (value − lo)/(hi − lo) of Table 2's bounds.";
    tables.push_back(t3);

    for (const auto& L : layouts) {
      Table t{L.key == "parallel" ? "table4_parallel" : "table5_series",
              std::string(L.key == "parallel" ? "Table 4" : "Table 5") + ": RMS of the " + L.key +
                  " ISD suspension — the paper's numbers, ours, and the paper's designs under our models",
              {"output", "unit", "passive_paper", "passive_ours", "linear_paper", "linear_ours", "linear_diff_pct",
               "linear_decrease_paper_pct", "linear_decrease_ours_pct", "nonlinear_paper", "nonlinear_ours",
               "nonlinear_ours_ci95", "nonlinear_diff_pct", "nonlinear_decrease_paper_pct",
               "nonlinear_decrease_ours_pct", "paper_linear_design_ours", "paper_nonlinear_design_ours",
               "paper_nonlinear_design_ci95"},
              {}, ""};
      const auto& pl = L.key == "parallel" ? paper::kDesigns[0] : paper::kDesigns[2];
      const auto& pn = L.key == "parallel" ? paper::kDesigns[1] : paper::kDesigns[3];
      for (int k = 0; k < 3; ++k) {
        t.rows.push_back({paper::kOutputs[k], paper::kUnits[k], fmt(paper::kPassiveRms[k]), fmt(rms_pass[k]),
                          fmt(pl.rms[k]), fmt(L.ours_lin.eval.rms[k]), pct(rel_diff_pct(L.ours_lin.eval.rms[k], pl.rms[k])),
                          pct(pl.decrease_pct[k]), pct(decrease(L.ours_lin.eval.rms[k], rms_pass[k])), fmt(pn.rms[k]),
                          fmt(L.ours_nl.eval.rms[k]), fmt(L.ours_nl.eval.ci95[k], 2),
                          pct(rel_diff_pct(L.ours_nl.eval.rms[k], pn.rms[k])), pct(pn.decrease_pct[k]),
                          pct(decrease(L.ours_nl.eval.rms[k], rms_pass[k])), fmt(L.paper_lin.eval.rms[k]),
                          fmt(L.paper_nl.eval.rms[k]), fmt(L.paper_nl.eval.ci95[k], 2)});
      }
      t.rows.push_back({"J", "-", "1", "1", fmt(optim::paper_objective(std::vector<double>(pl.rms.begin(), pl.rms.end()),
                                                                        std::vector<double>(paper::kPassiveRms.begin(), paper::kPassiveRms.end())).J),
                        fmt(L.ours_lin.J), "", "", "",
                        fmt(optim::paper_objective(std::vector<double>(pn.rms.begin(), pn.rms.end()),
                                                   std::vector<double>(paper::kPassiveRms.begin(), paper::kPassiveRms.end())).J),
                        fmt(L.ours_nl.J), "", "", "", "", fmt(L.paper_lin.J), fmt(L.paper_nl.J), ""});
      t.note = "diff_pct = ours/paper − 1. Decreases are relative to each source's own passive RMS. Linear designs: exact "
               "covariance; nonlinear designs: simulation (RK4, dt " + fmt(eval_so.dt_s, 2) + " s, " +
               fmt(eval_so.duration_s, 3) + " s, seed " + std::to_string(o.seed) +
               ") with 95 % half-widths. J: the paper's objective against the passive RMS of the same source (for simulated "
               "designs it carries the simulation's noise; the optimisation's own J is in the findings).";
      tables.push_back(t);
    }
  }

  // ---- time histories (Figs. 3–8) and the cubic term ------------------------------------------
  log("time histories (common road realisation) and the size of the cubic term");
  sim::SimOptions th_so;
  th_so.duration_s = std::max(z.window_to_s, 10.0);
  th_so.dt_s = z.dt_s;
  th_so.seed = o.seed;
  const int decim = 5;
  const auto pidx = output_indices(passive.model);
  const sim::TimeHistory th_pass = sim::simulate(passive.model, p_passive, road, th_so, decim);
  if (!th_pass.rms.ok()) throw ReproduceError("passive time history: " + th_pass.rms.message);
  Table cubic{"cubic_term", "Size of the cubic spring term against the linear one",
              {"layout", "design", "k1", "eps", "k3", "sws_rms_m", "max_abs_sws_m", "rms_cubic_over_rms_linear",
               "gaussian_prediction"},
              {}, ""};
  sim::SimOptions cubic_so = eval_so;  // long history: the ratio is a sixth-moment statistic
  {
    int fig_no = 3;
    for (auto& L : layouts) {
      const Model& m = L.lm.model;
      const auto idx = output_indices(m);
      const sim::TimeHistory th_lin = sim::simulate(m, L.ours_lin.p, road, th_so, decim);
      const sim::TimeHistory th_nl = sim::simulate(m, L.ours_nl.p, road, th_so, decim);
      if (!th_lin.rms.ok() || !th_nl.rms.ok()) throw ReproduceError("time history of the " + L.key + " designs failed");
      for (int k = 0; k < 3; ++k, ++fig_no) {
        const double scale = k == 1 ? 1000.0 : 1.0;  // SWS in mm
        Figure f;
        f.name = (fig_no < 10 ? "fig0" : "fig") + std::to_string(fig_no) + "_" + paper::kOutputs[k] + "_" + L.key;
        f.caption = std::string("Fig. ") + std::to_string(fig_no) + ": " + paper::kLongNames[k] + " of the " + L.key +
                    " ISD — passive, our linear and our nonlinear design on the same road realisation (seed " +
                    std::to_string(o.seed) + ").";
        Panel p;
        p.title = std::string(paper::kOutputs[k]) + ", " + L.key + " ISD";
        p.xlabel = "time t (s)";
        p.ylabel = k == 0 ? "body acceleration (m/s^2)" : k == 1 ? "suspension working space (mm)" : "dynamic tyre load (N)";
        p.extra.push_back("set xrange [" + fmt(z.window_from_s) + ":" + fmt(z.window_to_s) + "]");
        f.blocks.resize(1);
        const size_t n = std::min({th_pass.t.size(), th_lin.t.size(), th_nl.t.size()});
        for (size_t i = 0; i < n; ++i) {
          if (th_pass.t[i] < z.window_from_s - 1e-9 || th_pass.t[i] > z.window_to_s + 1e-9) continue;
          f.blocks[0].push_back({th_pass.t[i], scale * th_pass.y[pidx[k]][i], scale * th_lin.y[idx[k]][i],
                                 scale * th_nl.y[idx[k]][i]});
        }
        p.series = {{0, "1:2", "passive", kPassiveStyle},
                    {0, "1:3", "linear ISD (ours)", kLinearStyle},
                    {0, "1:4", "nonlinear ISD (ours)", kNonlinStyle}};
        f.panels.push_back(p);
        figs.push_back(f);
      }
      const int sws = m.output_index("SWS");
      for (const DesignResult* d : {&L.paper_nl, &L.ours_nl}) {
        const sim::TimeHistory th = sim::simulate(m, d->p, road, cubic_so, 1);
        if (!th.rms.ok()) throw ReproduceError("cubic-term history failed: " + th.rms.message);
        const double k1 = param(m, d->p, "k1"), eps = param(m, d->p, "eps"), k3 = param(m, d->p, "k3");
        const CubicSize c = cubic_size(th, sws, k1, eps, k3);
        cubic.rows.push_back({L.key, d->label, fmt(k1), fmt(eps, 4), fmt(k3, 4), fmt(c.sws_rms, 4), fmt(c.max_abs_x, 4),
                              fmt(c.measured, 3), fmt(c.gaussian, 3)});
        summary["cubic_term"][L.key][d->label] = {{"ratio", c.measured}, {"gaussian", c.gaussian}, {"sws_rms", c.sws_rms}};
      }
    }
    cubic.note = "RMS(eps·k3·x³)/RMS(k1·x) along a simulated deflection history x(t) (" + fmt(cubic_so.duration_s, 3) +
                 " s, dt " + fmt(cubic_so.dt_s, 2) + " s); Gaussian prediction √15·eps·k3·σ²/k1 since E[x⁶] = 15σ⁶.";
    tables.push_back(cubic);
    std::ostringstream s;
    s << "Size of the cubic term: RMS(eps·k3·x³)/RMS(k1·x) is " << cubic.rows[0][7]
      << " for the paper's nonlinear parallel design (eps = " << cubic.rows[0][3] << ", k3 = " << cubic.rows[0][4]
      << " N/m³, SWS RMS " << cubic.rows[0][5] << " m) and " << cubic.rows[2][7]
      << " for its nonlinear series design: with k3 ≤ 300 N/m³ and centimetre deflections the paper's \"nonlinear\" "
         "designs are linear designs with different k1, b and c. For our nonlinear optima it is "
      << cubic.rows[1][7] << " (parallel, k1 = " << cubic.rows[1][2] << " N/m) and " << cubic.rows[3][7]
      << " (series, k1 = " << cubic.rows[3][2] << " N/m)";
    const bool ours_large = std::stod(cubic.rows[1][7]) > 1e-3 || std::stod(cubic.rows[3][7]) > 1e-3;
    s << (ours_large ? "; where it is not small, the linear stiffness k1 has been driven to its lower bound, so the "
                       "tiny cubic spring is all that is left of the suspension spring."
                     : ".");
    findings.push_back(html_escape(s.str()));
  }

  // ---- road figure (Fig. 2) ------------------------------------------------------------------
  {
    const double T = 20.0, dt = z.dt_s;
    const std::vector<double> q = sim::road_profile(road, static_cast<size_t>(T / dt) + 1, dt, o.seed);
    Figure f;
    f.name = "fig02_road";
    f.caption = "Fig. 2: road input — a realisation of the filtered white-noise road (seed " + std::to_string(o.seed) +
                ") and its one-sided PSD against ISO 8608's Gd(n) = G0 (n/n0)^−2 (converted to time frequency, divided by v).";
    f.width = 1200;
    f.blocks.resize(2);
    for (size_t i = 0; i < q.size(); i += 5) f.blocks[0].push_back({static_cast<double>(i) * dt, 1000.0 * q[i]});
    sim::RoadSpec unit = road;
    unit.intensity_scale = 1.0;
    for (double fr : sim::log_space(0.01, 100.0, 200)) {
      const double n = fr / road.speed_m_per_s;
      f.blocks[1].push_back({fr, road.displacement_psd_one_sided(fr), unit.displacement_psd_one_sided(fr),
                             road.g0() * std::pow(n / road.n0_per_m, -2.0) / road.speed_m_per_s});
    }
    Panel a;
    a.title = "road displacement, class " + std::string(1, road.road_class) + ", " + fmt(road.speed_m_per_s, 3) + " m/s";
    a.xlabel = "time t (s)";
    a.ylabel = "road displacement q (mm)";
    a.series = {{0, "1:2", "q(t)", "lines lw 1.2 lc rgb '#1f77b4'"}};
    Panel b;
    b.title = "one-sided PSD of q";
    b.xlabel = "frequency f (Hz)";
    b.ylabel = "G_q(f) (m^2/Hz)";
    b.logx = b.logy = true;
    b.series = {{1, "1:2", "this run (s = " + fmt(road.intensity_scale, 3) + ")", "lines lw 2 lc rgb '#1f77b4'"},
                {1, "1:3", "contract formula, s = 1", "lines lw 1.5 dt 2 lc rgb '#d62728'"},
                {1, "1:4", "ISO 8608 G_0(n/n_0)^{-2}/v", "lines lw 1.5 dt 4 lc rgb '#2ca02c'"}};
    f.panels = {a, b};
    figs.push_back(f);
  }

  // ---- frequency responses (Figs. 9–11) --------------------------------------------------------
  log("frequency responses (linear and harmonic balance) and resonance peaks");
  Table peaks{"resonance_peaks", "Resonance peaks of the frequency responses",
              {"layout", "design", "method", "output", "peak_hz", "magnitude", "paper_peak_hz"}, {}, ""};
  {
    const std::vector<double> fr = sim::log_space(0.1, 30.0, z.freq_points);
    const std::vector<double> fr_hb = sim::log_space(0.1, 30.0, std::max(10, z.freq_points / 8));
    sim::FreqOptions fo;
    fo.amplitude_m = 0.01;
    struct Curves {
      sim::FreqResult pass, lin, nl, nl_hb, paper_nl;
    };
    std::vector<Curves> cs;
    for (const auto& L : layouts) {
      const Model& m = L.lm.model;
      Curves c;
      c.pass = sim::freq_response(passive.model, p_passive, fr, sim::FreqMethod::Linear, fo);
      c.lin = sim::freq_response(m, L.ours_lin.p, fr, sim::FreqMethod::Linear, fo);
      c.nl = sim::freq_response(m, L.ours_nl.p, fr, sim::FreqMethod::Linear, fo);
      c.nl_hb = sim::freq_response(m, L.ours_nl.p, fr_hb, sim::FreqMethod::HarmonicBalance, fo);
      c.paper_nl = sim::freq_response(m, L.paper_nl.p, fr, sim::FreqMethod::Linear, fo);
      for (const sim::FreqResult* r : {&c.pass, &c.lin, &c.nl, &c.nl_hb, &c.paper_nl})
        if (!r->ok()) throw ReproduceError("frequency response of the " + L.key + " designs: " + r->message);
      cs.push_back(c);
    }
    for (int k = 0; k < 3; ++k) {
      Figure f;
      f.name = std::string(9 + k < 10 ? "fig0" : "fig") + std::to_string(9 + k) + "_" + paper::kOutputs[k] + "_freq";
      f.height = 640;
      f.caption = std::string("Fig. ") + std::to_string(9 + k) + ": frequency response of " + paper::kLongNames[k] +
                  " per unit road amplitude, (a) parallel, (b) series ISD; linear method for every design, harmonic "
                  "balance (road amplitude " + fmt(fo.amplitude_m, 2) + " m) for our nonlinear design; ▲ resonance peaks.";
      f.width = 1200;
      for (size_t li = 0; li < layouts.size(); ++li) {
        const auto& L = layouts[li];
        const auto idx = output_indices(L.lm.model);
        const Curves& c = cs[li];
        const int b0 = static_cast<int>(f.blocks.size());
        std::vector<std::vector<double>> main, hb, pk;
        for (size_t i = 0; i < fr.size(); ++i)
          main.push_back({fr[i], c.pass.magnitude[pidx[k]][i], c.lin.magnitude[idx[k]][i], c.nl.magnitude[idx[k]][i],
                          c.paper_nl.magnitude[idx[k]][i]});
        for (size_t i = 0; i < fr_hb.size(); ++i) hb.push_back({fr_hb[i], c.nl_hb.magnitude[idx[k]][i]});
        const auto& pp = L.key == "parallel" ? paper::kPeaks[0] : paper::kPeaks[1];
        auto add_peaks = [&](const std::string& design, const char* method, const sim::FreqResult& r, int oi,
                             bool mark) {
          const auto found = sim::find_peaks(r.frequency_hz, r.magnitude[static_cast<size_t>(oi)]);
          for (const auto& p : found) {
            std::string paper_f;
            if (design == "paper, nonlinear")
              paper_f = fmt(std::fabs(p.frequency_hz - pp.f_hz[k][0]) < std::fabs(p.frequency_hz - pp.f_hz[k][1])
                                ? pp.f_hz[k][0] : pp.f_hz[k][1], 4);
            peaks.rows.push_back({L.key, design, method, paper::kOutputs[k], fmt(p.frequency_hz, 4), fmt(p.magnitude, 4), paper_f});
            if (mark) pk.push_back({p.frequency_hz, p.magnitude});
          }
        };
        add_peaks("passive", "linear", c.pass, pidx[k], true);
        add_peaks("ours, linear", "linear", c.lin, idx[k], true);
        add_peaks("ours, nonlinear", "linear", c.nl, idx[k], true);
        add_peaks("ours, nonlinear", "harmonic-balance", c.nl_hb, idx[k], false);
        add_peaks("paper, nonlinear", "linear", c.paper_nl, idx[k], false);
        f.blocks.push_back(main);
        f.blocks.push_back(hb);
        f.blocks.push_back(pk);
        Panel p;
        p.title = std::string("(") + (li == 0 ? "a" : "b") + ") " + L.key + " ISD";
        p.xlabel = "frequency f (Hz)";
        p.ylabel = k == 0 ? "|BA/q| (1/s^2)" : k == 1 ? "|SWS/q| (-)" : "|DTL/q| (N/m)";
        p.logx = true;
        p.logy = true;
        p.extra.push_back("set xrange [0.1:30]");
        p.extra.push_back("set key below maxrows 3 box");
        p.extra.push_back("set bmargin 10");
        p.series = {{b0, "1:2", "passive", kPassiveStyle},
                    {b0, "1:3", "linear ISD (ours)", kLinearStyle},
                    {b0, "1:4", "nonlinear ISD (ours)", kNonlinStyle},
                    {b0, "1:5", "nonlinear ISD (paper)", kPaperStyle},
                    {b0 + 1, "1:2", "nonlinear ISD (ours), harmonic balance", kHbStyle},
                    {b0 + 2, "1:2", "peaks", "points pt 9 ps 1.3 lc rgb 'black'"}};
        f.panels.push_back(p);
      }
      figs.push_back(f);
    }
    peaks.note = "Local maxima of the sampled magnitude (" + std::to_string(z.freq_points) +
                 " log-spaced points 0.1–30 Hz) refined by a parabola; paper_peak_hz is the nearer of the two "
                 "frequencies the paper lists for its nonlinear design (Section 4.3).";
    tables.push_back(peaks);
  }

  // ---- ε sweeps (Figs. 12–17) -------------------------------------------------------------
  log("epsilon sweeps 0…1 (simulation on a common road, and equivalent linearisation)");
  {
    std::vector<double> eps;
    for (int i = 0; i < z.sweep_points; ++i) eps.push_back(static_cast<double>(i) / (z.sweep_points - 1));
    sim::SimOptions sw_so = eval_so;
    sw_so.duration_s = z.sweep_duration_s;
    Table sweep{"eps_sweep", "ε sweeps with the other parameters fixed",
                {"layout", "design", "eps", "BA_sim", "BA_ci95", "SWS_sim", "SWS_ci95", "DTL_sim", "DTL_ci95", "BA_eql",
                 "SWS_eql", "DTL_eql"},
                {}, ""};
    const int fig_of[3][2] = {{12, 13}, {14, 15}, {16, 17}};
    std::vector<std::vector<std::vector<std::vector<double>>>> data(6);  // [layout*3+k] blocks
    for (size_t li = 0; li < layouts.size(); ++li) {
      const auto& L = layouts[li];
      const Model& m = L.lm.model;
      const auto idx = output_indices(m);
      const int ie = m.param_index("eps");
      std::vector<std::vector<std::vector<double>>> blocks_per_k[3];
      for (const DesignResult* d : {&L.paper_nl, &L.ours_nl}) {
        std::vector<std::vector<double>> ps;
        for (double e : eps) {
          auto p = d->p;
          p[static_cast<size_t>(ie)] = e;
          ps.push_back(p);
        }
        const auto sims = sim::rms_simulation_batch(m, ps, road, sw_so);
        std::vector<std::array<double, 3>> eql(eps.size());
        std::vector<std::array<double, 3>> sv(eps.size()), sc(eps.size());
        for (size_t i = 0; i < eps.size(); ++i) {
          if (!sims[i].ok()) throw ReproduceError("ε sweep simulation: " + sims[i].message);
          const Eval e = evaluate(m, ps[i], road, sim::RmsMethod::EquivalentLinearization, sw_so, "ε sweep");
          for (int k = 0; k < 3; ++k) {
            eql[i][k] = e.rms[k];
            sv[i][k] = sims[i].rms[idx[k]];
            sc[i][k] = sims[i].ci95.empty() ? 0.0 : sims[i].ci95[idx[k]];
          }
          sweep.rows.push_back({L.key, d->label, fmt(eps[i], 3), fmt(sv[i][0]), fmt(sc[i][0], 2), fmt(sv[i][1]),
                                fmt(sc[i][1], 2), fmt(sv[i][2]), fmt(sc[i][2], 2), fmt(e.rms[0], 8), fmt(e.rms[1], 8),
                                fmt(e.rms[2], 8)});
        }
        for (int k = 0; k < 3; ++k) {
          std::vector<std::vector<double>> blk;
          for (size_t i = 0; i < eps.size(); ++i)
            blk.push_back({eps[i], sv[i][k], sc[i][k], eql[i][k], 1e6 * (eql[i][k] / eql[0][k] - 1.0),
                           1e6 * (sv[i][k] / sv[0][k] - 1.0)});
          blocks_per_k[k].push_back(blk);
        }
      }
      if (L.key == "parallel" && eps.size() > 1) {
        // The paper (Section 5) reads Figs. 12, 14, 16 as BA rising and SWS, DTL falling with ε.
        const char* claimed[3] = {"rises", "falls", "falls"};
        std::ostringstream sg;
        sg << "ε trends of the paper's parallel nonlinear design (equivalent linearisation, ε 0 → 1): ";
        for (int k = 0; k < 3; ++k) {
          const double ppm = blocks_per_k[k][0].back()[4];
          sg << (k ? "; " : "") << paper::kOutputs[k] << " " << (ppm > 0 ? "rises" : "falls") << " by " << fmt(std::fabs(ppm), 3)
             << " ppm (paper: " << claimed[k] << ")";
        }
        sg << ". Whatever their signs, changes below a part per million cannot be what the paper's figures show.";
        findings.push_back(html_escape(sg.str()));
      }
      for (int k = 0; k < 3; ++k) {
        Figure f;
        const int no = fig_of[k][li];
        f.name = "fig" + std::to_string(no) + "_" + paper::kOutputs[k] + "_eps_" + L.key;
        f.caption = std::string("Fig. ") + std::to_string(no) + ": RMS of " + paper::kLongNames[k] + " against ε (0…1) for the " +
                    L.key + " ISD, other parameters fixed at the paper's and at our nonlinear design; right: change from ε = 0 in "
                    "parts per million.";
        f.width = 1200;
        f.height = 640;
        f.blocks = blocks_per_k[k];
        const double scale = k == 1 ? 1000.0 : 1.0;
        const std::string sc = scale == 1.0 ? "" : "*1000";
        Panel a;
        a.title = std::string(paper::kOutputs[k]) + " RMS vs ε, " + L.key + " ISD";
        a.xlabel = "degree of nonlinearity ε (-)";
        a.ylabel = k == 0 ? "RMS BA (m/s^2)" : k == 1 ? "RMS SWS (mm)" : "RMS DTL (N)";
        a.extra.push_back("set xrange [-0.02:1.02]");
        const std::string lo = "1:(($2-$3)" + sc + "):(($2+$3)" + sc + ")";
        a.extra.push_back("set key below maxrows 3 box");
        a.extra.push_back("set bmargin 10");
        a.series = {{0, lo, "paper design, simulation 95 % band", "filledcurves fc rgb '#2ca02c' fs transparent solid 0.15 noborder"},
                    {0, "1:($2" + sc + ")", "paper design, simulation", "points pt 7 ps 0.6 lc rgb '#2ca02c'"},
                    {0, "1:($4" + sc + ")", "paper design, equivalent linearisation", "lines lw 1.5 lc rgb '#2ca02c'"},
                    {1, lo, "our design, simulation 95 % band", "filledcurves fc rgb '#d62728' fs transparent solid 0.15 noborder"},
                    {1, "1:($2" + sc + ")", "our design, simulation", "points pt 5 ps 0.6 lc rgb '#d62728'"},
                    {1, "1:($4" + sc + ")", "our design, equivalent linearisation", "lines lw 1.5 dt 2 lc rgb '#d62728'"}};
        Panel b;
        b.title = "relative change from ε = 0";
        b.xlabel = "degree of nonlinearity ε (-)";
        b.ylabel = "RMS(ε)/RMS(0) − 1 (ppm)";
        b.extra.push_back("set xrange [-0.02:1.02]");
        b.extra.push_back("set key below maxrows 2 box");
        b.extra.push_back("set bmargin 10");
        b.series = {{0, "1:5", "paper design, equivalent linearisation", "linespoints pt 7 ps 0.6 lc rgb '#2ca02c'"},
                    {0, "1:6", "paper design, simulation (common road)", "linespoints pt 6 ps 0.6 dt 3 lc rgb '#2ca02c'"},
                    {1, "1:5", "our design, equivalent linearisation", "linespoints pt 5 ps 0.6 lc rgb '#d62728'"},
                    {1, "1:6", "our design, simulation (common road)", "linespoints pt 4 ps 0.6 dt 3 lc rgb '#d62728'"}};
        f.panels = {a, b};
        figs.push_back(f);
      }
    }
    sweep.note = "Simulation: rms_simulation_batch over all ε on one road realisation (seed " + std::to_string(o.seed) + ", " +
                 fmt(sw_so.duration_s, 3) + " s), so differences between ε values are not road noise. EqL: Gaussian "
                 "equivalent linearisation.";
    tables.push_back(sweep);
    // The largest effect of ε on any output, for the findings.
    double max_ppm = 0;
    for (const auto& f : figs)
      if (f.name.find("_eps_") != std::string::npos)
        for (const auto& blk : f.blocks)
          for (const auto& row : blk) max_ppm = std::max(max_ppm, std::fabs(row[4]));
    summary["eps_sweep_max_change_ppm_eql"] = max_ppm;
    std::ostringstream s;
    s << "ε sweeps: moving ε over 0…1 with the other parameters fixed changes no output's RMS by more than "
      << fmt(max_ppm, 3) << " ppm (equivalent linearisation, paper's and our nonlinear designs), far below the "
      << "simulation's 95 % half-width; the trends the paper's Figs. 12–17 show are not an effect of ε.";
    findings.push_back(html_escape(s.str()));
  }

  // ---- Pareto fronts -------------------------------------------------------------------------
  {
    Table pt{"pareto", "NSGA-II Pareto fronts (linear spring, covariance)", {"layout", "k1", "b", "c", "BA", "SWS", "DTL", "J"}, {}, ""};
    int no = 18;
    for (const auto& L : layouts) {
      Figure f;
      f.name = "fig" + std::to_string(no) + "_pareto_" + L.key;
      f.caption = "Fig. " + std::to_string(no++) + ": NSGA-II Pareto front of the linear " + L.key +
                  " ISD (k1, b, c; exact covariance RMS), colour the third objective, with the passive design, the "
                  "paper's designs and ours.";
      f.width = 1200;
      f.height = 560;
      std::vector<std::vector<double>> front;
      size_t shown = 0;
      for (const auto& p : L.front) {
        // The front's extremes (no spring, no damper) are orders of magnitude worse than passive in
        // some output; the figure shows the designs within 25 % of passive in every output.
        if (p.rms[0] <= 1.25 * rms_pass[0] && p.rms[1] <= 1.25 * rms_pass[1] && p.rms[2] <= 1.25 * rms_pass[2]) {
          front.push_back({p.rms[0], p.rms[1] * 1000, p.rms[2]});
          ++shown;
        }
        const auto get = [&](const char* n) { const auto it = p.params.find(n); return it == p.params.end() ? NAN : it->second; };
        pt.rows.push_back({L.key, fmt(get("k1")), fmt(get("b")), fmt(get("c")), fmt(p.rms[0]), fmt(p.rms[1]), fmt(p.rms[2]), fmt(p.J)});
      }
      f.caption += " Shown: the " + std::to_string(shown) + " of " + std::to_string(L.front.size()) +
                   " front members within 25 % of passive in every output (all are in pareto.csv).";
      f.blocks.push_back(front);
      const DesignResult* ds[] = {&L.paper_lin, &L.paper_nl, &L.ours_lin, &L.ours_nl};
      f.blocks.push_back({{rms_pass[0], rms_pass[1] * 1000, rms_pass[2]}});
      for (const DesignResult* d : ds) f.blocks.push_back({{d->cov.rms[0], d->cov.rms[1] * 1000, d->cov.rms[2]}});
      const char* mk[] = {"points pt 4 ps 2 lw 2 lc rgb '#2ca02c'", "points pt 12 ps 2 lw 2 lc rgb '#2ca02c'",
                          "points pt 6 ps 2 lw 2 lc rgb '#1f77b4'", "points pt 8 ps 2 lw 2 lc rgb '#d62728'"};
      for (int pane = 0; pane < 2; ++pane) {
        Panel p;
        const std::string xy = pane == 0 ? "1:3" : "1:2";
        p.title = pane == 0 ? "BA vs DTL (colour: SWS)" : "BA vs SWS (colour: DTL)";
        p.xlabel = "RMS body acceleration (m/s^2)";
        p.ylabel = pane == 0 ? "RMS dynamic tyre load (N)" : "RMS suspension working space (mm)";
        p.extra.push_back("set palette defined (0 '#440154', 1 '#31688e', 2 '#35b779', 3 '#fde725')");
        p.extra.push_back(pane == 0 ? "set cblabel 'RMS SWS (mm)'" : "set cblabel 'RMS DTL (N)'");
        p.extra.push_back("set key bottom left box opaque");
        p.series.push_back({0, xy + (pane == 0 ? ":2" : ":3"), "Pareto front", "points pt 7 ps 0.7 palette"});
        p.series.push_back({1, xy, "passive", "points pt 3 ps 2 lw 2 lc rgb 'black'"});
        for (int i = 0; i < 4; ++i) p.series.push_back({2 + i, xy, ds[i]->label + " design", mk[i]});
        f.panels.push_back(p);
      }
      figs.push_back(f);
    }
    pt.note = "pagmo2 NSGA-II, population " + std::to_string(z.nsga_population) + ", " + std::to_string(z.nsga_generations) +
              " generations, seeded; objectives the three RMS ratios to the passive design.";
    tables.push_back(pt);
  }

  // ---- findings: linear vs nonlinear, paper vs ours ------------------------------------------
  for (const auto& L : layouts) {
    std::ostringstream s;
    const double dJ = L.ours_nl.J_refined - L.ours_lin.J_refined;
    const bool infeasible = L.ours_nl.J_refined >= 100 || L.ours_lin.J_refined >= 100;
    s << "Linear vs nonlinear (" << L.key << "): after GA and Ceres our best linear design has J = "
      << fmt(L.ours_lin.J_refined, 7) << " (covariance) and our best nonlinear design J = " << fmt(L.ours_nl.J_refined, 7)
      << " (equivalent linearisation), a difference of " << fmt(dJ, 3) << "; "
      << (infeasible ? "one optimum still carries the penalty, so this comparison is not meaningful."
          : std::fabs(dJ) < 1e-3 * L.ours_lin.J_refined
              ? "less than 0.1 % of J: the nonlinear spring brings no meaningful gain once both optimisations converge."
          : dJ < 0 ? "the nonlinear optimum is lower by more than 0.1 % — compare the size of its cubic term before crediting ε."
                   : "the linear optimum is lower by more than 0.1 %: the nonlinear optimisation did not converge as far.");
    findings.push_back(html_escape(s.str()));

    std::ostringstream g;
    g << "Convergence (" << L.key << "): the paper's GA budget (" << L.ours_lin.evaluations
      << " evaluations) reached J = " << fmt(L.ours_lin.J_ga, 6) << " (linear) and " << fmt(L.ours_nl.J_ga, 6)
      << " (nonlinear); Ceres from the GA's best reached " << fmt(L.ours_lin.J_refine_from_ga, 6) << " and "
      << fmt(L.ours_nl.J_refine_from_ga, 6) << ", Ceres from the paper's designs " << fmt(L.ours_lin.J_refine_from_paper, 6)
      << " and " << fmt(L.ours_nl.J_refine_from_paper, 6) << (L.ours_lin.refine_starts.size() > 2 ? ", the linear one from our nonlinear optimum's k1, b, c " + fmt(L.ours_lin.refine_starts[2].second, 6) : std::string())
      << "; the lowest of each is our design. The paper's own designs score J = " << fmt(L.paper_lin.J, 6) << " (linear) and "
      << fmt(L.paper_nl.J, 6) << " (nonlinear) under our models and our passive baseline.";
    if (L.ours_lin.J_ga >= optim::Weights{}.penalty || L.ours_nl.J_ga >= optim::Weights{}.penalty)
      g << " With the paper's budget the GA's best " << (L.ours_lin.J_ga >= 100 ? "linear " : "")
        << (L.ours_lin.J_ga >= 100 && L.ours_nl.J_ga >= 100 ? "and " : "") << (L.ours_nl.J_ga >= 100 ? "nonlinear " : "")
        << "design still carried the penalty (some RMS worse than passive): 1 200 evaluations did not converge.";
    findings.push_back(html_escape(g.str()));
    std::ostringstream bd;
    int n_on = 0;
    for (const DesignResult* d : {&L.ours_lin, &L.ours_nl})
      for (const auto& b : d->bounds)
        if (b.position < 1e-3 || b.position > 1 - 1e-3) {
          bd << (n_on++ ? "; " : "") << d->label << " " << b.name << " = " << fmt(b.value, 4) << " ("
             << (b.position < 0.5 ? "lower" : "upper") << " bound " << fmt(b.position < 0.5 ? b.lo : b.hi, 4) << ")";
        }
    if (n_on > 0)
      findings.push_back(html_escape("Active bounds (" + L.key + "): " + bd.str() +
                                     ". The paper's problem has no static-deflection or natural-frequency constraint, so "
                                     "the optimum is decided by Table 2's box, not by the physics of a usable suspension."));

    const auto& pl = L.key == "parallel" ? paper::kDesigns[0] : paper::kDesigns[2];
    const auto& pn = L.key == "parallel" ? paper::kDesigns[1] : paper::kDesigns[3];
    double worst = 0;
    std::string worst_what;
    for (int k = 0; k < 3; ++k) {
      for (int nl = 0; nl < 2; ++nl) {
        const double d = rel_diff_pct(nl ? L.paper_nl.eval.rms[k] : L.paper_lin.eval.rms[k], nl ? pn.rms[k] : pl.rms[k]);
        if (std::fabs(d) > std::fabs(worst)) {
          worst = d;
          worst_what = std::string(nl ? "nonlinear " : "linear ") + paper::kOutputs[k];
        }
      }
    }
    std::ostringstream d;
    d << "Paper's designs under our models (" << L.key << "): the largest difference from the paper's printed RMS is "
      << pct(worst) << " % (" << worst_what << "). On the NSGA-II front (" << L.front.size() << " points), the paper's linear design is "
      << (L.dominated[0] ? "dominated" : "not dominated") << ", its nonlinear design "
      << (L.dominated[1] ? "dominated" : "not dominated") << "; our linear design is "
      << (L.dominated[2] ? "dominated" : "not dominated") << ", our nonlinear design "
      << (L.dominated[3] ? "dominated" : "not dominated") << ".";
    findings.push_back(html_escape(d.str()));
  }
  {
    // Paper's peaks vs ours for its nonlinear designs.
    std::ostringstream s;
    s << "Resonance peaks of the paper's nonlinear designs under our linear frequency response: ";
    bool first = true;
    for (const auto& row : peaks.rows)
      if (row[1] == "paper, nonlinear") {
        s << (first ? "" : "; ") << row[0] << " " << row[3] << " " << row[4] << " Hz (paper " << row[6] << " Hz)";
        first = false;
      }
    s << ".";
    findings.push_back(html_escape(s.str()));
  }

  // ---- designs into summary.json ---------------------------------------------------------
  for (const auto& L : layouts) {
    json jl;
    for (const DesignResult* d : {&L.paper_lin, &L.paper_nl, &L.ours_lin, &L.ours_nl})
      jl["designs"].push_back(design_json(L.lm.model, *d));
    jl["pareto_points"] = L.front.size();
    jl["nsga2_evaluations"] = L.nsga_evaluations;
    jl["dominated_by_front"] = L.dominated;
    summary["layouts"][L.key] = jl;
  }

  // ---- write: tables, figures, page, summary -------------------------------------------------
  log("writing " + std::to_string(tables.size()) + " tables and drawing " + std::to_string(figs.size()) + " figures with gnuplot");
  fs::create_directories(dir / "tables");
  fs::create_directories(dir / "figures");
  for (const auto& t : tables) write_csv(t, dir / "tables" / (t.name + ".csv"));
  for (const auto& f : figs) write_figure_sources(f, dir / "figures");
  draw_figures(figs, dir / "figures", o.gnuplot, static_cast<int>(threads));

  std::ostringstream h;
  h << R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>isd reproduce — Feng et al. 2025, nonlinear-stiffness ISD suspensions</title>
<style>
body{font-family:system-ui,-apple-system,"DejaVu Sans",sans-serif;max-width:1240px;margin:2em auto;padding:0 1.2em;color:#222;line-height:1.45}
h1{font-size:1.6em;border-bottom:2px solid #1f77b4;padding-bottom:.2em}h2{margin-top:2em;color:#1f4e79;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.86em;margin:.6em 0;display:block;overflow-x:auto}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:right;white-space:nowrap}thead th{background:#eef3f8;text-align:center}
tbody th{text-align:left;background:#fafafa}caption{text-align:left;font-weight:600;padding:.3em 0}
figure{margin:1.2em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:.9em;color:#444}
.findings li{margin:.4em 0}.meta{font-size:.85em;color:#555}a.csv{font-weight:normal;font-size:.85em}
code{background:#f3f3f3;padding:0 .25em}
</style>
<script>
// Self-check for headless browsers (tests/report): record script errors and broken images in
// attributes on <html>, which `chromium --dump-dom` shows.
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message || e)); }, true);
window.addEventListener('load', function () {
  var imgs = document.images, bad = 0;
  for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) ++bad;
  var r = document.documentElement;
  r.setAttribute('data-images', String(imgs.length));
  r.setAttribute('data-broken-images', String(bad));
  r.setAttribute('data-js-errors', String(window.__errors.length));
  r.setAttribute('data-status', bad === 0 && window.__errors.length === 0 ? 'ok' : 'error');
});
</script>
</head><body>
)";
  h << "<h1>Reproduction of “Performance Analysis of Nonlinear Stiffness Suspension Based on Multi-Objective "
       "Optimization” (Feng et al., Machines 2025, 13, 1011)</h1>\n";
  h << "<p class=\"meta\">Generated by <code>isd reproduce</code> " << html_escape(build_versions()["isd"]) << " on "
    << iso_time() << ", seed " << o.seed << (o.quick ? ", <strong>quick smoke run (not converged)</strong>" : "")
    << ". Road: class " << road.road_class << ", " << fmt(road.speed_m_per_s, 3) << " m/s, G0 = " << fmt(road.g0(), 3)
    << " m³, f0 = " << fmt(road.f0_hz, 3) << " Hz, s = " << fmt(road.intensity_scale, 4)
    << ". Every number on this page was computed in this run; the settings are in <code>summary.json</code>.</p>\n";
  h << "<h2 id=\"findings\">Findings</h2>\n<ul class=\"findings\">\n";
  for (const auto& f : findings) h << "<li>" << f << "</li>\n";
  h << "</ul>\n";
  auto table_by = [&](const std::string& name) -> const Table& {
    for (const auto& t : tables)
      if (t.name == name) return t;
    throw ReproduceError("internal: no table " + name);
  };
  auto figure_html = [&](const Figure& f) {
    h << "<figure id=\"" << f.name << "\"><img alt=\"" << html_escape(f.caption) << "\" width=\"" << f.width << "\" height=\""
      << f.height << "\" src=\"data:image/png;base64," << base64_file(dir / "figures" / (f.name + ".png")) << "\">"
      << "<figcaption>" << html_escape(f.caption) << " <a href=\"figures/" << f.name << ".svg\">SVG</a> · <a href=\"figures/"
      << f.name << ".png\">PNG</a> · <a href=\"figures/src/" << f.name << ".gp\">gnuplot script</a></figcaption></figure>\n";
  };
  auto figures_with = [&](const std::string& part) {
    for (const auto& f : figs)
      if (f.name.find(part) != std::string::npos) figure_html(f);
  };
  h << "<h2 id=\"calibration\">1. Calibration and road</h2>\n";
  for (const auto& t : tables)
    if (t.name.rfind("calibration", 0) == 0) h << table_html(t);
  figures_with("fig02_");
  h << "<h2 id=\"baseline\">2. Passive baseline</h2>\n" << table_html(table_by("passive"));
  h << "<h2 id=\"tables\">3. Tables 3, 4 and 5</h2>\n" << table_html(table_by("table3_designs"))
    << table_html(table_by("table4_parallel")) << table_html(table_by("table5_series"))
    << table_html(table_by("cubic_term"));
  h << "<h2 id=\"time\">4. Time histories (Figs. 3–8)</h2>\n";
  for (int n = 3; n <= 8; ++n) figures_with("fig0" + std::to_string(n) + "_");
  h << "<h2 id=\"frequency\">5. Frequency responses (Figs. 9–11)</h2>\n";
  for (int n = 9; n <= 11; ++n) figures_with((n < 10 ? "fig0" : "fig") + std::to_string(n) + "_");
  h << table_html(table_by("resonance_peaks"));
  h << "<h2 id=\"eps\">6. ε sweeps (Figs. 12–17)</h2>\n";
  for (int n = 12; n <= 17; ++n) figures_with("fig" + std::to_string(n) + "_");
  h << table_html(table_by("eps_sweep"));
  h << "<h2 id=\"pareto\">7. Pareto fronts</h2>\n";
  figures_with("_pareto_");
  h << table_html(table_by("pareto"));
  h << "<h2 id=\"settings\">8. Settings</h2>\n<p class=\"meta\">Models: passive — " << html_escape(passive.source)
    << "; parallel_isd — " << html_escape(layouts[0].lm.source) << "; series_isd — " << html_escape(layouts[1].lm.source)
    << ". Tools: " << html_escape(gnuplot_version) << "; ";
  for (const auto& [k, v] : build_versions()) h << html_escape(k) << " " << html_escape(v) << "; ";
  h << "threads " << threads << ".</p>\n</body></html>\n";
  {
    std::ofstream os(dir / "report.html");
    os << h.str();
    if (!os) throw ReproduceError("cannot write report.html");
  }

  ReproduceResult result;
  result.n_figures = static_cast<int>(figs.size());
  result.n_tables = static_cast<int>(tables.size());
  result.elapsed_s = log.elapsed();
  summary["versions"] = build_versions();
  summary["versions"]["gnuplot"] = gnuplot_version;
  summary["sizes"] = {{"ga_population", z.ga_population}, {"ga_generations", z.ga_generations},
                      {"nsga2_population", z.nsga_population}, {"nsga2_generations", z.nsga_generations},
                      {"calibration_population", z.cal_population}, {"calibration_generations", z.cal_generations},
                      {"eval_duration_s", z.eval_duration_s}, {"sweep_duration_s", z.sweep_duration_s},
                      {"sweep_points", z.sweep_points}, {"freq_points", z.freq_points}, {"dt_s", z.dt_s}};
  summary["figures"] = json::array();
  for (const auto& f : figs) summary["figures"].push_back(f.name);
  summary["tables"] = json::array();
  for (const auto& t : tables) summary["tables"].push_back(t.name);
  summary["findings"] = findings;
  summary["elapsed_s"] = result.elapsed_s;
  summary["rerun"] = std::string("isd reproduce --seed ") + std::to_string(o.seed) + (o.quick ? " --quick" : "");
  std::ofstream js(dir / "summary.json");
  js << summary.dump(2) << "\n";
  if (!js) throw ReproduceError("cannot write summary.json");
  return result;
}

}  // namespace

std::string check_gnuplot(const std::string& gnuplot) {
  std::string out;
  const int rc = detail::run_capture(detail::shell_quote(gnuplot) + " --version", out);
  if (rc != 0)
    throw ReproduceError("gnuplot is needed to draw the figures but '" + gnuplot +
                         "' could not be run (exit " + std::to_string(rc) + "); install gnuplot (Debian: apt-get install gnuplot-nox)");
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  std::string terms;
  detail::run_capture(detail::shell_quote(gnuplot) + " -e " + detail::shell_quote("set terminal"), terms);
  for (const char* t : {"pngcairo", "svg"})
    if (terms.find(std::string(" ") + t + " ") == std::string::npos && terms.find(std::string(" ") + t + "\n") == std::string::npos)
      throw ReproduceError(out + " has no '" + t + "' terminal; install a gnuplot built with cairo (Debian: gnuplot-nox)");
  return out;
}

ReproduceResult run_reproduce(const ReproduceOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("reproduce: the output directory is empty");
  if (options.threads < 0) throw std::invalid_argument("reproduce: threads must be ≥ 0");
  {
    sim::RoadSpec r;  // validate the overrides before any work
    if (options.road_class) sim::road_class_g0(*options.road_class);
    if (options.speed_m_per_s) r.speed_m_per_s = *options.speed_m_per_s;
    if (options.g0_m3) r.g0_m3 = *options.g0_m3;
    if (options.f0_hz) r.f0_hz = *options.f0_hz;
    if (options.intensity_scale) r.intensity_scale = *options.intensity_scale;
    r.validate();
  }
  // Before any work: never replace a directory isd did not make (`--out .`, `--out ~`, a file).
  {
    fs::path out = fs::absolute(options.out_dir).lexically_normal();
    if (!out.has_filename()) out = out.parent_path();  // "dir/" and "." name the directory itself
    support::check_replaceable_dir(out);
  }
  Logger log{options};
  // Before anything is written: a run without gnuplot would end without figures.
  const std::string gp_version = check_gnuplot(options.gnuplot);
  log("using " + gp_version);

  // A fresh directory beside out_dir (mkdtemp, with the .isd-output marker), removed on failure and
  // swapped into place at the end: the old output survives until the new one is complete.
  support::OutputDir dir(options.out_dir);
  ReproduceResult r = run_into(options, dir.path(), gp_version, log);
  if (options.should_stop && options.should_stop()) throw Interrupted("interrupted");
  dir.commit();
  r.out_dir = dir.final_path().string();
  r.report_html = (dir.final_path() / "report.html").string();
  r.elapsed_s = log.elapsed();
  log("done in " + fmt(r.elapsed_s, 3) + " s: " + r.report_html);
  return r;
}

int reproduce(const ReproduceOptions& options) {
  auto say = [&](const std::string& msg) {
    if (options.progress) options.progress(msg);
    if (options.log != nullptr) *options.log << msg << "\n";
    if (!options.progress && options.log == nullptr) std::cerr << msg << "\n";
  };
  try {
    run_reproduce(options);
    return 0;
  } catch (const Interrupted&) {
    say("isd reproduce: interrupted; the previous output (if any) is unchanged");
    return 130;
  } catch (const std::invalid_argument& e) {
    say(std::string("isd reproduce: error: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    say(std::string("isd reproduce: error: ") + e.what());
    return 1;
  }
}

}  // namespace isd::report
