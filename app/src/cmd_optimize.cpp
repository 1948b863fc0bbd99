// `isd optimize`, `isd calibrate paper`, `isd reproduce`: the long-running jobs.
#include "isd/app/class_optimize.h"
#include "isd/app/commands.h"
#include "isd/app/common.h"
#include "isd/synth/inputs.h"
#include "isd/app/distributed.h"
#include "isd/app/optimum_file.h"
#include "isd/app/problem.h"
#include "isd/app/sim_args.h"

#include "isd/draw/schematic.h"
#include "isd/optim/calibrate.h"
#include "isd/optim/optimize.h"
#include "isd/report/reproduce.h"
#include "isd/support/files.h"
#include "isd/support/interrupt.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

namespace isd::cli {
namespace {

using nlohmann::ordered_json;

/// Throttled progress lines on stderr: silent for the first second, then at most two a second.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(unsigned generations) : generations_(generations) {}
  void operator()(const optim::Progress& p) {
    if (!throttle_.due()) return;
    std::cerr << "isd: generation " << p.generation << '/' << generations_ << ", " << p.evaluations
              << " evaluations, best J = " << fmt(p.best_J, 6) << '\n';
  }

 private:
  unsigned generations_;
  support::ProgressThrottle throttle_{std::chrono::milliseconds(1000), std::chrono::milliseconds(500)};
};

struct OptimizeArgs {
  CommonOptions common;
  std::string algorithm = "paper-ga";
  std::string method = "covariance";
  bool refine = true;          ///< the multi-start refinement (docs/optimization.md); --no-refine: the GA alone
  unsigned refine_starts = 0;  ///< --refine-starts K: starts refined (0: by problem size)
  ProblemOptions problem;
  unsigned seed = 1;
  unsigned threads = 0;
  std::optional<unsigned> population, generations;
  std::vector<std::string> variables;
  std::optional<double> duration, dt;
  std::string integrator = "auto";
  std::optional<double> rtol;
  std::string output;
  std::string optimum;  ///< -o FILE.isd: the optimum as a network file (optimum_file.h)
  unsigned starts = 1;
  std::optional<std::string> checkpoint;
  std::string slot, cls;  ///< --slot NAME --class C (class_optimize.h)
};

ordered_json result_json(const optim::OptimizeResult& r) {
  ordered_json j;
  j["algorithm"] = r.algorithm;
  j["method"] = r.method;
  ordered_json best = ordered_json::object();
  for (const auto& [k, v] : r.best) best[k] = v;
  j["best"] = best;
  j["J"] = number(r.J);
  ordered_json objectives = ordered_json::object();
  for (size_t i = 0; i < r.objective_names.size() && i < r.objectives.size(); ++i)
    objectives[r.objective_names[i]] = number(r.objectives[i]);
  j["objectives"] = objectives;
  j["feasible"] = r.feasible;
  ordered_json constraints = ordered_json::array();
  for (size_t i = 0; i < r.constraint_texts.size() && i < r.constraint_value.size(); ++i)
    constraints.push_back({{"expr", r.constraint_texts[i]},
                           {"value", number(r.constraint_value[i])},
                           {"bound", number(r.constraint_bound[i])},
                           {"satisfied", static_cast<bool>(r.constraint_satisfied[i])}});
  j["constraints"] = constraints;
  j["objective"] = {{"J1", r.objective.J1}, {"J2", r.objective.J2}, {"penalty", r.objective.penalty}};
  auto by_output = [&](const std::vector<double>& v) {
    ordered_json o = ordered_json::object();
    for (size_t i = 0; i < r.outputs.size() && i < v.size(); ++i) o[r.outputs[i]] = number(v[i]);
    return o;
  };
  j["rms"] = by_output(r.rms);
  if (!r.ci95.empty()) j["ci95"] = by_output(r.ci95);
  j["passive_rms"] = by_output(r.passive_rms);
  j["decrease_percent"] = by_output(r.decrease_percent);
  j["evaluations"] = r.evaluations;
  j["infeasible"] = r.infeasible;
  ordered_json reasons = ordered_json::object();
  for (const auto& [why, count] : r.infeasible_reasons) reasons[why] = count;
  j["infeasible_reasons"] = reasons;
  j["generations"] = r.generations;
  j["history"] = r.history;
  j["interrupted"] = r.interrupted;
  if (!r.pareto.empty()) {
    ordered_json front = ordered_json::array();
    for (const auto& p : r.pareto) {
      ordered_json params = ordered_json::object();
      for (const auto& [k, v] : p.params) params[k] = v;
      ordered_json rms = ordered_json::object(), ratios = ordered_json::object();
      for (size_t i = 0; i < r.outputs.size() && i < p.rms.size(); ++i) {
        rms[r.outputs[i]] = number(p.rms[i]);
        if (i < p.ratios.size()) ratios[r.outputs[i]] = number(p.ratios[i]);
      }
      ordered_json objs = ordered_json::object();
      for (size_t i = 0; i < r.objective_names.size() && i < p.objectives.size(); ++i)
        objs[r.objective_names[i]] = number(p.objectives[i]);
      ordered_json m{{"params", params}, {"rms", rms},         {"ratios", ratios},
                     {"J", number(p.J)}, {"objectives", objs}, {"feasible", p.feasible}};
      if (!p.feasible) m["reason"] = p.reason;
      front.push_back(m);
    }
    j["pareto"] = front;
    // Infeasible members of the final population that the front leaves out, by reason.
    ordered_json dropped = ordered_json::object();
    for (const auto& [why, count] : r.pareto_dropped) dropped[why] = count;
    j["pareto_dropped"] = dropped;
    j["final_population"] = r.final_population;
  }
  // peak(), vdv(), mean_square(): the simulation each evaluation ran (optim/time_domain.h).
  if (r.time_domain_dt_s > 0)
    j["time_domain"] = {{"duration_s", r.time_domain_duration_s},
                        {"dt_s", r.time_domain_dt_s},
                        {"inputs", "deterministic"},
                        {"how", r.time_domain_how}};
  // CONTRACT (Additions II): which derivatives the local solve used, and whether it converged.
  j["gradient"] = !r.refine.ran ? "none" : r.refine.exact ? "exact" : "numeric";
  j["converged"] = r.refine.ran && r.refine.converged;
  if (r.refine.ran)
    j["refine"] = {{"accepted", r.refine.accepted},
                   {"initial_J", number(r.refine.initial_J)},
                   {"final_J", number(r.refine.final_J)},
                   {"initial_cost", number(r.refine.initial_cost)},
                   {"final_cost", number(r.refine.final_cost)},
                   {"iterations", r.refine.iterations},
                   {"termination", r.refine.termination},
                   {"derivatives", r.refine.derivatives},
                   {"rms_evaluations", r.refine.rms_evaluations},
                   {"jacobian_evaluations", r.refine.jacobian_evaluations},
                   {"starts", r.refine.start_J.size()},
                   {"start_J", r.refine.start_J},
                   {"final_solve", r.refine.final_solve}};
  ordered_json bounds = ordered_json::array();
  for (const auto& b : r.bounds)
    bounds.push_back(
        {{"name", b.name}, {"value", b.value}, {"lo", b.lo}, {"hi", b.hi}, {"position", b.position}, {"note", b.note}});
  j["bounds"] = bounds;
  return j;
}

// The plain line of a result that is not a converged local optimum, with what to try (empty when
// it converged).
std::string convergence_note(const optim::OptimizeResult& r) {
  if (r.interrupted) return "";
  if (!r.refine.ran)
    return "not converged: the GA's best design was not refined to a local optimum (--no-refine was given; "
           "--starts N runs N independent searches)";
  if (r.refine.converged) return "";
  std::string what = r.refine.termination;
  if (what.size() > 160) what = what.substr(0, 157) + "...";
  return "not converged: the refinement stopped short (" + what +
         "); try --refine-starts K or --starts N for more starting designs, more --generations, or bounds that "
         "exclude the singular corner the solve ran into" +
         (r.refine.exact ? "" : " (its derivatives were numeric: " + r.refine.derivatives + ")");
}

void print_result_text(const optim::OptimizeResult& r, std::ostream& out = std::cout) {
  out << "# " << r.algorithm << " (" << r.method << "), " << r.evaluations << " evaluations, " << r.generations
      << " generations" << (r.interrupted ? ", INTERRUPTED" : "") << '\n';
  out << "best design:\n";
  for (const auto& [k, v] : r.best) out << "  " << k << " = " << fmt(v, 7) << '\n';
  out << "J = " << fmt(r.J, 7) << (r.feasible ? "" : "  (INFEASIBLE: a constraint is violated)") << '\n';
  for (size_t i = 0; i < r.objective_names.size() && i < r.objectives.size(); ++i)
    out << "objective " << r.objective_names[i] << " = " << fmt(r.objectives[i], 7) << '\n';
  for (size_t i = 0; i < r.constraint_texts.size() && i < r.constraint_value.size(); ++i)
    out << "constraint " << r.constraint_texts[i] << ": " << fmt(r.constraint_value[i], 7)
        << (r.constraint_satisfied[i] ? " (met, bound " : " (VIOLATED, bound ") << fmt(r.constraint_bound[i], 7)
        << ")\n";
  // The baseline columns only when there is a baseline (no "nan %" without one).
  bool baseline = false;
  for (size_t i = 0; i < r.outputs.size() && i < r.passive_rms.size(); ++i) baseline |= std::isfinite(r.passive_rms[i]);
  const auto pad = [](const std::string& t, size_t width) {
    return t + std::string(t.size() < width ? width - t.size() : 1, ' ');
  };
  out << pad("output", 9) << (baseline ? pad("rms", 13) + pad("baseline", 13) + "decrease" : "rms") << '\n';
  for (size_t i = 0; i < r.outputs.size(); ++i) {
    out << pad(r.outputs[i], 9);
    // No RMS at all when the problem has no rms() and the network no stochastic input.
    const std::string rms = i < r.rms.size() ? fmt(r.rms[i]) : "-";
    if (!baseline) {
      out << rms << '\n';
      continue;
    }
    const double base = i < r.passive_rms.size() ? r.passive_rms[i] : NAN;
    const double dec = i < r.decrease_percent.size() ? r.decrease_percent[i] : NAN;
    out << pad(rms, 13) << pad(std::isfinite(base) ? fmt(base) : "-", 13)
        << (std::isfinite(dec) ? fmt(dec, 4) + " %" : "-") << '\n';
  }
  for (const auto& b : r.bounds) out << "bound: " << b.note << '\n';
  if (r.time_domain_dt_s > 0) out << "time domain: deterministic inputs alone, " << r.time_domain_how << '\n';
  if (const std::string note = convergence_note(r); !note.empty()) out << note << '\n';
  if (!r.pareto.empty()) {
    size_t bad = 0;
    for (const auto& p : r.pareto) bad += p.feasible ? 0 : 1;
    out << "pareto front: " << r.pareto.size() << " designs";
    if (bad) out << ", " << bad << " of them INFEASIBLE (the population has no feasible design)";
    out << " (use --json for them)\n";
    std::uint64_t n_dropped = 0;
    for (const auto& [why, count] : r.pareto_dropped) n_dropped += count;
    if (n_dropped) {
      out << "left off the front: " << n_dropped << " infeasible of the final population of " << r.final_population
          << " (";
      bool first = true;
      for (const auto& [why, count] : r.pareto_dropped)
        out << (first ? "" : ", ") << count << " " << why, first = false;
      out << ")\n";
    }
  }
}

// The refinement's options: --refine-starts K (0: by problem size), the rest the library's defaults.
optim::MultiStartOptions multistart_options(const OptimizeArgs& a) {
  optim::MultiStartOptions o;
  o.starts = a.refine_starts;
  return o;
}

// --starts N (docs/scale-out.md): N independent GA (+ refinement) runs with seeds SEED … SEED+N−1,
// one task each, across the ranks under mpirun; the best is kept (feasible first, then the lower J,
// then the earlier start), so the result depends on N and SEED only.
template <typename Configure>
int run_multi_start(const OptimizeArgs& a, const optim::DesignProblem& pb, const Configure& configure,
                    const std::string& network_path, const Loaded& l) {
  const auto task = [&](size_t i) {
    auto o = configure(optim::GaOptions{});
    o.seed = a.seed + static_cast<unsigned>(i);
    o.progress = nullptr;
    distrib::Json t;
    try {
      optim::OptimizeResult r = a.algorithm == "paper-ga" ? optim::optimize_paper_ga(pb, o) : [&] {
        auto n = configure(optim::Nsga2Options{});
        n.seed = o.seed;
        n.progress = nullptr;
        return optim::optimize_nsga2(pb, n);
      }();
      if (a.refine && !r.interrupted && !support::interrupt_received())
        optim::refine_multistart(pb, r, multistart_options(a));
      std::ostringstream text;
      print_result_text(r, text);
      t["admissible"] = true;
      t["J"] = distrib::encode_double(r.J);
      t["feasible"] = r.feasible;
      t["interrupted"] = r.interrupted;
      t["result"] = result_json(r);
      t["text"] = text.str();
    } catch (const optim::NoAdmissibleDesign& e) {
      t["admissible"] = false;
      t["reason"] = e.what();
    }
    return t;
  };
  // A start read back from a checkpoint must be one the task above could have written.
  const auto check = [](const distrib::Json& t) {
    const auto boolean = [&](const char* key) {
      if (!checked_field(t, key).is_boolean())
        throw std::invalid_argument(std::string("\"") + key + "\" is not true/false");
      return t[key].get<bool>();
    };
    if (!boolean("admissible")) {
      if (!checked_field(t, "reason").is_string()) throw std::invalid_argument("\"reason\" is not text");
      return;
    }
    distrib::decode_double(checked_field(t, "J"));
    boolean("feasible");
    boolean("interrupted");
    if (!checked_field(t, "text").is_string()) throw std::invalid_argument("\"text\" is not text");
    const distrib::Json& r = checked_field(t, "result");
    const distrib::Json& rms = checked_field(r, "rms");
    if (!rms.is_object()) throw std::invalid_argument("\"rms\" is not an object");
    for (const auto& [name, v] : rms.items())
      if (!v.is_null()) checked_nonnegative(v, "the RMS of " + name);
    if (!checked_field(r, "best").is_object()) throw std::invalid_argument("\"best\" is not an object");
  };
  const std::vector<distrib::Json> results =
      distrib::run_tasks(a.starts, task, run_options("starts", a.checkpoint, network_path, check));
  if (!distrib::is_root()) return kOk;
  std::optional<size_t> best;
  ordered_json start_J = ordered_json::array();
  for (size_t i = 0; i < results.size(); ++i) {
    const distrib::Json& t = results[i];
    if (!t.at("admissible").get<bool>()) {
      start_J.push_back(nullptr);
      continue;
    }
    const double J = distrib::decode_double(t.at("J"));
    start_J.push_back(number(J));
    if (!best) {
      best = i;
      continue;
    }
    const distrib::Json& b = results[*best];
    const bool f = t.at("feasible").get<bool>(), bf = b.at("feasible").get<bool>();
    const double bJ = distrib::decode_double(b.at("J"));
    if ((f && !bf) || (f == bf && (J < bJ || (std::isnan(bJ) && !std::isnan(J))))) best = i;
  }
  if (!best) throw std::runtime_error(results.front().at("reason").get<std::string>() + " (in every start)");
  const distrib::Json& w = results[*best];
  ordered_json j = w.at("result");
  j["starts"] = a.starts;
  j["start"] = *best;
  j["start_seed"] = a.seed + *best;
  j["start_J"] = start_J;
  message("best of " + std::to_string(a.starts) + " starts: start " + std::to_string(*best) + " (seed " +
          std::to_string(a.seed + *best) + ")");
  if (!a.output.empty()) {
    write_file_atomic(a.output, j.dump(2) + "\n");
    message("wrote " + a.output);
  }
  if (!a.optimum.empty()) {
    std::map<std::string, double> best_values;
    for (const auto& [name, v] : j.at("best").items()) best_values[name] = v.template get<double>();
    write_optimum_file(a.optimum, network_path, l, best_values);
    message("wrote " + a.optimum + " (the network with the best design as its defaults)");
  }
  if (a.common.json) {
    print_json(j);
    const std::string text = w.at("text").get<std::string>();  // its convergence line, on stderr
    if (const size_t at = text.find("\nnot converged: "); at != std::string::npos)
      message(text.substr(at + 1, text.find('\n', at + 1) - at - 1));
  } else {
    std::cout << w.at("text").get<std::string>();
  }
  return w.at("interrupted").get<bool>() ? 130 : kOk;
}

// --slot NAME --class C: the slot's admittance over a class (class_optimize.h); the paper GA then the
// refinement on each face of the class, covariance method.
int run_optimize_class(const OptimizeArgs& a) {
  if (!a.optimum.empty())
    throw UsageError(
        "-o is not available with --class: the optimum is an admittance, realised as a one-port in "
        "the JSON's \"realisation\"");
  if (a.algorithm != "paper-ga" || a.method != "covariance" || !a.variables.empty())
    throw UsageError(
        "--class optimises with the paper GA and the refinement on the covariance method, over the "
        "admittance's coefficients (no --algorithm, --method or --variables)");
  if (!a.output.empty()) support::check_replaceable_file(a.output);
  const ClassOutcome c = optimize_class_cli(
      ClassRequest{a.common, a.problem, a.slot, a.cls, a.seed, a.threads, a.population, a.generations});
  ordered_json j = result_json(c.r.result);
  add_class_json(c, j);
  if (!a.output.empty()) write_file_atomic(a.output, j.dump(2) + "\n");
  if (a.common.json) {
    print_json(j);
  } else {
    print_result_text(c.r.result);
    print_class_text(c);
  }
  return kOk;
}

int run_optimize(const OptimizeArgs& a) {
  if (!a.slot.empty() || !a.cls.empty()) return distrib::is_root() ? run_optimize_class(a) : kOk;
  // Under mpirun one start runs on rank 0 alone (it is not split: the GA's threads are).
  if (a.starts <= 1 && !distrib::is_root()) return kOk;
  if (a.starts < 1 || a.starts > 100000) throw UsageError("--starts must be 1 to 100000");
  if (a.checkpoint && a.starts <= 1) throw UsageError("--checkpoint records finished starts: it needs --starts N > 1");
  if (a.algorithm != "paper-ga" && a.algorithm != "nsga2")
    throw UsageError("--algorithm must be paper-ga or nsga2, got '" + a.algorithm + "'");
  optim::DesignProblem pb;
  pb.method = rms_method(a.method);
  pb.road = road_from(a.common);
  if (a.duration) pb.sim.duration_s = *a.duration;
  if (a.dt) pb.sim.dt_s = *a.dt;
  pb.time_domain.duration_s = a.duration;  // peak(), vdv(), mean_square(): their run (optim/time_domain.h)
  pb.time_domain.dt_s = a.dt;
  pb.sim.seed = a.seed;
  set_integrator(pb.sim, a.integrator, a.rtol);

  // The covariance objectives need only the linearisation: no compile (docs/codegen.md).
  Loaded l = pb.method == sim::RmsMethod::Covariance ? load_linear(a.common) : load(a.common);
  pb.model = l.net.model;
  pb.base_params = l.params;
  // Signal inputs (docs/inputs.md): their keys are evaluated once, at the loaded parameters.
  pb.road.signals = input_signals(l.net.network, l.params, pb.road);
  try {
    if (a.variables.empty()) {
      pb.variables = optim::variables_from_model_bounds(pb.model);
      // Bounds come from the parsed file (the source of truth), not the compiled table.
      for (auto& v : pb.variables) {
        const auto& p = l.net.network.params[static_cast<size_t>(v.index)];
        if (p.lo) v.lo = *p.lo, v.hi = *p.hi;
      }
    } else {
      for (const auto& name : a.variables) {
        const synth::Param* p = l.net.network.find_param(name);
        if (p == nullptr) no_such_parameter("--variables", pb.model.name(), name, pb.model.param_names());
        if (!p->lo)
          throw UsageError("--variables: parameter '" + name + "' has no bounds [LO, HI] in the network file");
        pb.variables.push_back(optim::make_variable(pb.model, name, *p->lo, *p->hi));
      }
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (pb.variables.empty())
    throw UsageError("network '" + pb.model.name() + "' declares no design variables (param NAME = V [LO, HI])");
  if (pb.road.signals) {
    std::vector<std::string> names;
    for (const auto& v : pb.variables) names.push_back(v.name);
    if (synth::inputs_depend_on(l.net.network, names))
      throw UsageError("an input of '" + pb.model.name() +
                       "' depends on a design variable: input keys are evaluated once, at the loaded parameters "
                       "(docs/inputs.md)");
  }

  std::string baseline_desc;
  ProblemOptions problem = a.problem;
  problem.linear_baseline = pb.method == sim::RmsMethod::Covariance;
  build_design_problem(l, problem, pb, baseline_desc);
  // On stderr, with the progress lines: stdout holds only the result (nothing when there is none).
  if (!a.common.json) std::cerr << describe_problem(pb, baseline_desc, a.algorithm) << std::flush;

  if (!a.output.empty()) support::check_replaceable_file(a.output);  // refuse before the work
  if (!a.optimum.empty()) {
    std::vector<std::string> names;
    for (const auto& v : pb.variables) names.push_back(v.name);
    check_optimum_file(a.optimum, resolve(a.common.network), l, a.common.fills, names);
  }

  optim::OptimizeResult r;
  // The GA stops between generations and Ceres between iterations; the best design so far is then
  // written and the exit status is 130. A second Ctrl-C ends at once (interrupt.h).
  support::StopScope stop_scope;
  // The two algorithms' option structs share these fields.
  auto configure = [&a](auto o) {
    if (a.population) o.population = *a.population;
    if (a.generations) o.generations = *a.generations;
    o.seed = a.seed;
    o.threads = a.threads;
    auto printer = std::make_shared<ProgressPrinter>(o.generations);
    o.progress = [printer](const optim::Progress& p) { (*printer)(p); };
    return o;
  };
  if (a.starts > 1) return run_multi_start(a, pb, configure, resolve(a.common.network), l);
  if (a.algorithm == "paper-ga")
    r = optim::optimize_paper_ga(pb, configure(optim::GaOptions{}));
  else
    r = optim::optimize_nsga2(pb, configure(optim::Nsga2Options{}));
  if (a.refine && !r.interrupted && !support::interrupt_received()) {
    message("refining from J = " + fmt(r.J, 7));
    const optim::RefineReport& rep = optim::refine_multistart(pb, r, multistart_options(a));
    message("refined from " + std::to_string(rep.start_J.size()) + " starts: J = " + fmt(rep.final_J, 7) +
            (rep.accepted ? "" : " (not accepted: kept the GA's design)") + ", " + std::to_string(rep.iterations) +
            " iterations, " + std::to_string(rep.rms_evaluations) +
            " RMS evaluations; derivatives: " + rep.derivatives);
  }
  if (support::interrupt_received()) r.interrupted = true;

  const ordered_json j = result_json(r);
  if (!a.output.empty()) {
    write_file_atomic(a.output, j.dump(2) + "\n");
    message("wrote " + a.output + (r.interrupted ? " (partial: interrupted)" : ""));
  }
  if (!a.optimum.empty()) {
    write_optimum_file(a.optimum, resolve(a.common.network), l, r.best);
    message("wrote " + a.optimum + " (the network with the best design as its defaults" +
            (r.interrupted ? ", so far: interrupted)" : ")"));
  }
  if (a.common.json) {
    print_json(j);
    if (const std::string note = convergence_note(r); !note.empty()) message(note);
  } else {
    print_result_text(r);
  }
  if (r.interrupted) {
    message("interrupted after " + std::to_string(r.generations) +
            " generations; the result is the best design so far");
    return 130;
  }
  return kOk;
}

struct CalibrateArgs {
  CommonOptions common;
  std::string what;
  unsigned seed = 1;
  unsigned threads = 0;
  bool weight_by_precision = false;
};

int run_calibrate(const CalibrateArgs& a) {
  if (a.what != "paper") throw UsageError("isd calibrate knows one data set: 'paper' (got '" + a.what + "')");
  reject_fills(a.common, "calibrate");
  const sim::RoadSpec road = road_from(a.common);
  const Loaded passive = load("passive", {}), parallel = load("parallel_isd", {}), series = load("series_isd", {});
  optim::CalibrationOptions o;
  o.seed = a.seed;
  o.threads = a.threads;
  o.weight_by_precision = a.weight_by_precision;
  message("calibrating the passive k1, c, road intensity scale and f0 against the paper's 15 RMS values…");
  const auto cases = optim::paper_calibration_cases(passive.net.model, parallel.net.model, series.net.model);
  const optim::CalibrationResult r = optim::calibrate(cases, road, o);

  ordered_json j;
  ordered_json est = ordered_json::object(), se = ordered_json::object();
  for (const auto& [k, v] : r.estimates) est[k] = v;
  for (const auto& [k, v] : r.standard_errors) se[k] = number(v);
  j["estimates"] = est;
  j["standard_errors"] = se;
  ordered_json res = ordered_json::array();
  for (const auto& e : r.residuals)
    res.push_back({{"quantity", e.quantity},
                   {"paper", e.paper},
                   {"model", number(e.model)},
                   {"relative", number(e.relative)},
                   {"printed_precision_relative", e.precision_relative}});
  j["residuals"] = res;
  j["max_relative_residual"] = r.max_relative_residual;
  j["rms_relative_residual"] = r.rms_relative_residual;
  j["correlation"] = {{"names", r.names}, {"matrix", r.correlation}};
  j["passive_rms"] = {{"BA", r.passive_rms.at(0)}, {"SWS", r.passive_rms.at(1)}, {"DTL", r.passive_rms.at(2)}};
  j["evaluations"] = r.evaluations;
  j["termination"] = r.termination;
  j["eql_max_relative_difference"] = r.eql_max_relative_difference;
  j["notes"] = r.notes;
  if (a.common.json) {
    print_json(j);
    return kOk;
  }
  std::cout << "estimate            value         std. error\n";
  for (const auto& [k, v] : r.estimates) {
    const auto it = r.standard_errors.find(k);
    std::cout << k << std::string(20 - std::min<size_t>(19, k.size()), ' ') << fmt(v, 6) << "   "
              << (it != r.standard_errors.end() ? fmt(it->second, 3) : "-") << '\n';
  }
  std::cout << "\nresidual                         paper        model        relative\n";
  for (const auto& e : r.residuals)
    std::cout << e.quantity << std::string(33 - std::min<size_t>(32, e.quantity.size()), ' ') << fmt(e.paper) << "   "
              << fmt(e.model) << "   " << fmt(100 * e.relative, 3) << " %\n";
  std::cout << "max |relative residual| = " << fmt(100 * r.max_relative_residual, 3) << " %\n";
  for (const auto& n : r.notes) std::cout << "note: " << n << '\n';
  return kOk;
}

struct ReproduceArgs {
  CommonOptions common;
  report::ReproduceOptions options;
};

int run_reproduce(ReproduceArgs& a) {
  auto& o = a.options;
  const CommonOptions& c = a.common;
  reject_fills(c, "reproduce");
  if (c.road_class) {
    if (c.road_class->size() != 1) throw UsageError("--road takes one letter A..H");
    o.road_class = static_cast<char>(std::toupper(static_cast<unsigned char>((*c.road_class)[0])));
  }
  o.speed_m_per_s = c.speed;
  o.g0_m3 = c.g0;
  o.f0_hz = c.f0;
  o.intensity_scale = c.intensity_scale;
  o.log = &std::cerr;
  // The page shows the three networks as `isd draw` draws them.
  for (const char* name : {"passive", "parallel_isd", "series_isd"})
    o.network_drawings.emplace_back(name, draw::schematic_svg(synth::parse_network_file(resolve(name))));
  // The report stops between its steps (should_stop); a step still running half a second after Ctrl-C is
  // ended by the watcher, which removes the temporary directory. The previous output stays.
  o.should_stop = [] { return support::interrupt_received(); };
  support::StopScope stop_scope(std::chrono::milliseconds(500));
  const int status = report::reproduce(o);
  if (status == kOk && c.json) print_json({{"out_dir", o.out_dir}, {"report", o.out_dir + "/report.html"}});
  return status;
}

}  // namespace

Runner add_optimize(CLI::App& app) {
  auto a = std::make_shared<OptimizeArgs>();
  auto* sub = app.add_subcommand("optimize",
                                 "the paper's GA on J, or the NSGA-II Pareto front, then optional Ceres refinement");
  add_common_options(*sub, a->common);
  sub->add_option("--algorithm", a->algorithm, "paper-ga (default) | nsga2")->type_name("A");
  sub->add_option("--method", a->method, "RMS method: covariance (default) | simulation | equivalent-linearization")
      ->type_name("M");
  sub->add_flag("--refine,!--no-refine", a->refine,
                "refine from the best designs of the GA's distinct basins, then a final Newton solve from the best "
                "(the default; --no-refine: the GA's design alone)");
  sub->add_option("--refine-starts", a->refine_starts,
                  "designs (best of distinct basins) the refinement starts from (default: min(8, 2 + variables))")
      ->type_name("K");
  sub->add_option("--objective", a->problem.objectives,
                  "objective to minimise, EXPR or NAME = EXPR (repeatable; replaces the file's objectives)")
      ->type_name("EXPR");
  sub->add_option("--constraint", a->problem.constraints,
                  "constraint \"EXPR <= EXPR\" or >= (repeatable; adds to the file's)")
      ->type_name("\"EXPR <= EXPR\"");
  sub->add_option("--baseline", a->problem.baseline,
                  "the network baseline(OUT) is measured on (default: the file's 'baseline FILE')")
      ->type_name("NET");
  sub->add_option("--baseline-set", a->problem.baseline_sets, "override a baseline parameter, NAME=VALUE (repeatable)")
      ->type_name("NAME=VALUE");
  add_seed_option(*sub, a->seed, "seed of the GA and of the road realisation, 0 to 4294967295 (default 1)");
  sub->add_option("--threads", a->threads, "worker threads (default: all cores); results do not depend on it")
      ->type_name("N");
  add_ga_size_options(*sub, a->population, a->generations, "population size (default 60)", "generations (default 20)");
  sub->add_option("--variables", a->variables, "design variables (default: every parameter with bounds), e.g. k1,b,c")
      ->delimiter(',')
      ->type_name("NAMES");
  sub->add_option("--max-static-deflection", a->problem.max_static_deflection,
                  "shorthand: --constraint \"m1*9.81/k1 <= M\"")
      ->type_name("M");
  sub->add_option("--min-body-frequency", a->problem.min_body_frequency,
                  "shorthand: --constraint \"sqrt(k1/m1)/(2*pi) >= HZ\"")
      ->type_name("HZ");
  sub->add_option("--max-working-space", a->problem.max_working_space, "shorthand: --constraint \"3*rms(SWS) <= M\"")
      ->type_name("M");
  sub->add_option("--duration", a->duration,
                  "simulated time per evaluation, s: of the simulation method (default 100) and of peak(), vdv(), "
                  "mean_square() (default: the last event's end plus settling, docs/optimization.md)")
      ->type_name("T");
  sub->add_option("--dt", a->dt,
                  "RK4 step, s: of the simulation method (default 0.001) and of peak(), vdv(), mean_square() "
                  "(default: from the fastest mode and the signals)")
      ->type_name("DT");
  add_integrator_options(*sub, a->integrator, a->rtol);
  sub->add_option("--output", a->output, "also write the JSON result to FILE (written on interruption too)")
      ->type_name("FILE");
  sub->add_option("-o,--optimum", a->optimum,
                  "also write the network file with the best design as its defaults (comments kept), so that "
                  "'isd rms FILE.isd' reproduces it")
      ->type_name("FILE.isd");
  sub->add_option("--starts", a->starts,
                  "N independent runs with seeds SEED … SEED+N-1, the best kept; split across ranks under mpirun "
                  "(default 1)")
      ->type_name("N");
  add_checkpoint_option(*sub, a->checkpoint);
  sub->add_option("--slot", a->slot, "with --class: the slot that becomes an admittance of the class")
      ->type_name("NAME");
  sub->add_option("--class", a->cls,
                  "optimise the slot's admittance over biquadratic|bicubic positive-real functions and realise it")
      ->type_name("C");
  return [a] { return run_optimize(*a); };
}

Runner add_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* sub = app.add_subcommand("calibrate", "identify what the paper leaves unstated from its own RMS tables");
  sub->add_option("data", a->what, "the data set: paper")->required();
  add_common_options(*sub, a->common, false);
  add_seed_option(*sub, a->seed, "seed of the global search, 0 to 4294967295 (default 1)");
  sub->add_option("--threads", a->threads, "worker threads (default: all cores)")->type_name("N");
  sub->add_flag("--weight-by-precision", a->weight_by_precision,
                "divide each residual by the paper's printed precision");
  return [a] { return run_calibrate(*a); };
}

Runner add_reproduce(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  auto* sub = app.add_subcommand("reproduce", "the whole paper: tables, figures and a report");
  add_common_options(*sub, a->common, false);
  sub->add_option("--out", a->options.out_dir,
                  "output directory (default ./reproduce-out); an existing one is replaced only if isd made it")
      ->type_name("DIR");
  add_seed_option(*sub, a->options.seed, "master seed, 0 to 4294967295 (default 1)");
  sub->add_flag("--quick", a->options.quick, "smoke run: tiny GA, short simulations (still writes every file)");
  sub->add_option("--threads", a->options.threads, "worker threads (default: all cores)")->type_name("N");
  sub->add_flag("--skip-calibration", a->options.skip_calibration,
                "use the contract's road defaults and the shipped passive k1, c");
  return [a] { return run_reproduce(*a); };
}

}  // namespace isd::cli
