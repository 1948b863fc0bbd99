// The state of one run and the helpers its steps share (run.h).
#include "run.h"

#include "paper.h"

#include <algorithm>
#include <ctime>
#include <iomanip>
#include <sstream>
#include <thread>

namespace isd::report::detail {

RunSizes sizes_for(bool quick) {
  // The Ceres time limits (calibration, refinement) are safety nets far above what convergence takes
  // (milliseconds here): a limit that binds would make the result depend on the machine's load and
  // break "same seed, same tables", e.g. under the sanitizers.
  if (quick) return {12, 2, 24, 6, 8, 2, 30.0, 30.0, 20.0, 10.0, 3, 40, 5.0, 10.0, 1e-3};
  // Normal run: the paper's GA exactly; NSGA-II and the calibration large enough to converge; the
  // simulation lengths make the 95 % half-widths ≈ 1 % (final) and keep the run under 2 minutes.
  return {paper::kGaPopulation,
          paper::kGaGenerations,
          100,
          100,
          40,
          60,
          60.0,
          60.0,
          600.0,
          200.0,
          21,
          400,
          5.0,
          10.0,
          1e-3};
}

void Logger::operator()(const std::string& msg) const {
  const double t = elapsed();
  std::ostringstream os;
  os << "[reproduce " << std::fixed << std::setprecision(1) << std::setw(5) << t << " s] " << msg;
  if (o.progress) o.progress(os.str());
  if (o.log != nullptr) *o.log << os.str() << "\n" << std::flush;
}

Run::Run(const ReproduceOptions& options, fs::path out, std::string gnuplot_ver, const Logger& logger)
    : o(options),
      dir(std::move(out)),
      gnuplot_version(std::move(gnuplot_ver)),
      log(logger),
      z(sizes_for(options.quick)),
      threads(options.threads > 0 ? static_cast<unsigned>(options.threads)
                                  : std::max(1u, std::thread::hardware_concurrency())),
      seed(static_cast<unsigned>(options.seed)) {
  summary["settings"] = {{"seed", o.seed},
                         {"quick", o.quick},
                         {"threads", threads},
                         {"out_dir", o.out_dir},
                         {"skip_calibration", o.skip_calibration}};
  summary["started_utc"] = iso_time();
}

double Run::paper_J(const std::vector<double>& rms) const { return optim::paper_objective(rms, rms_pass).J; }

const Table& Run::table(const std::string& name) const {
  for (const auto& t : tables)
    if (t.name == name) return t;
  throw ReproduceError("internal: no table " + name);
}

/// The three scored outputs' indices in a model.
std::array<int, 3> output_indices(const Model& m) {
  std::array<int, 3> idx{};
  for (int k = 0; k < 3; ++k) {
    idx[k] = m.output_index(paper::kOutputs[k]);
    if (idx[k] < 0) throw ReproduceError("model '" + m.name() + "' has no output " + paper::kOutputs[k]);
  }
  return idx;
}

namespace {
std::vector<double> pick3(const std::vector<double>& v, const std::array<int, 3>& idx) {
  if (v.empty()) return {};
  return {v[idx[0]], v[idx[1]], v[idx[2]]};
}
}  // namespace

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

/// A failure of a design we must evaluate is an error of the run.
Eval evaluate(const Model& m, const std::vector<double>& p, const sim::RoadSpec& road, sim::RmsMethod method,
              const sim::SimOptions& so, const std::string& what) {
  const sim::RmsResult r = sim::rms(m, p, road, method, so);
  if (!r.ok())
    throw ReproduceError("evaluating " + what + " by " + sim::to_string(method) + ": " + sim::to_string(r.status) +
                         ": " + r.message);
  const auto idx = output_indices(m);
  return {pick3(r.rms, idx), pick3(r.ci95, idx), sim::to_string(method)};
}

std::vector<std::vector<double>> batch_sums_of_squares(const Model& m, const std::vector<double>& p,
                                                       const sim::RoadSpec& road, const sim::SimOptions& so,
                                                       const std::string& what, Eval* eval) {
  const sim::TimeHistory th = sim::simulate(m, p, road, so);
  if (!th.rms.ok())
    throw ReproduceError("simulating " + what + ": " + sim::to_string(th.rms.status) + ": " + th.rms.message);
  const auto idx = output_indices(m);
  const size_t batches = static_cast<size_t>(std::max(2, so.batches));
  std::vector<std::vector<double>> ss(3, std::vector<double>(batches, 0.0));
  for (int k = 0; k < 3; ++k) {
    const std::vector<double>& y = th.y[static_cast<size_t>(idx[k])];
    if (y.size() < batches) throw ReproduceError("simulating " + what + ": fewer samples than batches");
    const size_t len = y.size() / batches;
    for (size_t i = 0; i < y.size(); ++i) ss[k][std::min(i / len, batches - 1)] += y[i] * y[i];
  }
  if (eval != nullptr)
    *eval = {pick3(th.rms.rms, idx), pick3(th.rms.ci95, idx), sim::to_string(sim::RmsMethod::Simulation)};
  return ss;
}

SimJ simulated_J(const std::vector<std::vector<double>>& d, const std::vector<std::vector<double>>& p) {
  if (d.size() != 3 || p.size() != 3 || d[0].size() != p[0].size() || d[0].size() < 2)
    throw ReproduceError("internal: simulated_J needs 3 outputs with the same batches for design and passive");
  const size_t B = d[0].size();
  // J from the sums without batch `skip` (skip = B: all batches).
  auto J_without = [&](size_t skip, std::vector<double>* ratios) {
    std::vector<double> r(3);
    for (int k = 0; k < 3; ++k) {
      double sd = 0, sp = 0;
      for (size_t b = 0; b < B; ++b)
        if (b != skip) sd += d[k][b], sp += p[k][b];
      r[k] = std::sqrt(sd / sp);
    }
    if (ratios != nullptr) *ratios = r;
    // The half-width is that of the smooth part: the penalty is a step, and a replicate that
    // crosses it would say nothing about the noise of J (out.J carries the penalty if it applies).
    return optim::paper_objective_from_ratios(r[0], r[1], r[2]).J -
           (std::max({r[0], r[1], r[2]}) > 1.0 ? optim::Weights{}.penalty : 0.0);
  };
  SimJ out;
  (void)J_without(B, &out.ratios);
  std::vector<double> jk(B);
  std::vector<std::vector<double>> rk(B);
  double mean = 0;
  for (size_t b = 0; b < B; ++b) mean += (jk[b] = J_without(b, &rk[b])) / static_cast<double>(B);
  const double t = sim::student_t_quantile(0.975, static_cast<int>(B) - 1),
               f = static_cast<double>(B - 1) / static_cast<double>(B);
  double var = 0;
  for (double v : jk) var += (v - mean) * (v - mean);
  out.ci95 = t * std::sqrt(var * f);
  // The "no worse than passive" penalty applies only where a ratio is above 1 beyond its own 95 %
  // half-width (jackknife likewise): an optimum that sits on the constraint (DTL = passive) must not
  // be penalised by the noise of one road draw; one within its CI of 1 is marked instead.
  out.ratio_ci95.assign(3, 0.0);
  bool worse = false;
  for (int k = 0; k < 3; ++k) {
    double m = 0, v = 0;
    for (size_t b = 0; b < B; ++b) m += rk[b][k] / static_cast<double>(B);
    for (size_t b = 0; b < B; ++b) v += (rk[b][k] - m) * (rk[b][k] - m);
    out.ratio_ci95[k] = t * std::sqrt(v * f);
    worse = worse || out.ratios[k] - out.ratio_ci95[k] > 1.0;
    out.on_constraint = out.on_constraint || (out.ratios[k] > 1.0 && out.ratios[k] - out.ratio_ci95[k] <= 1.0);
  }
  out.J = optim::paper_objective_from_ratios(out.ratios[0], out.ratios[1], out.ratios[2]).J;
  if (!worse && out.on_constraint) out.J -= optim::Weights{}.penalty;
  return out;
}

void evaluate_simulated(const Run& r, const Model& m, DesignResult& d, const std::string& what) {
  const auto ss = batch_sums_of_squares(m, d.p, r.road, r.eval_so, what, &d.eval);
  const SimJ sj = simulated_J(ss, r.pass_batch_ss);
  d.J = sj.J;
  d.J_ci95 = sj.ci95;
  d.ratios = sj.ratios;
}

void evaluate_exact(const Run& r, DesignResult& d) {
  d.eval = d.cov;
  d.J = r.paper_J(d.eval.rms);
  d.J_ci95 = NAN;
  d.ratios.clear();
  for (size_t k = 0; k < 3; ++k) d.ratios.push_back(d.eval.rms[k] / r.rms_pass[k]);
}

std::string iso_time() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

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
  if (std::isfinite(d.J_ci95)) j["J_ci95"] = d.J_ci95;
  if (std::isfinite(d.J_ga)) j["J_ga"] = d.J_ga;
  if (std::isfinite(d.J_refined)) j["J_refined"] = d.J_refined;
  if (std::isfinite(d.J_refine_from_ga)) j["J_refined_from_ga_best"] = d.J_refine_from_ga;
  if (std::isfinite(d.J_refine_from_paper)) j["J_refined_from_paper_design"] = d.J_refine_from_paper;
  for (const auto& [from, J] : d.refine_starts) j["refine_starts"].push_back({{"from", from}, {"J", J}});
  if (d.evaluations) j["evaluations"] = d.evaluations;
  if (!d.refine_note.empty()) j["refine"] = d.refine_note;
  return j;
}

optim::DesignProblem design_problem(const Run& r, const Model& m, bool nonlinear, sim::RmsMethod method) {
  optim::DesignProblem prob;
  prob.model = m;
  prob.base_params = with_params(m, {{"eps", 0.0}, {"k3", 0.0}});
  for (const auto& v : optim::variables_from_model_bounds(m))
    if (nonlinear || (v.name != "eps" && v.name != "k3")) prob.variables.push_back(v);
  prob.road = r.road;
  prob.method = method;
  prob.baseline_rms = r.rms_pass;
  return prob;
}

}  // namespace isd::report::detail
