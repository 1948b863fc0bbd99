// `isd rms`, `isd freq`, `isd simulate`, `isd sweep`: analyses of one design.
#include "isd/app/commands.h"
#include "isd/app/common.h"
#include "isd/app/sim_args.h"
#include "isd/app/units.h"

#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"
#include "isd/sim/inputs.h"
#include "isd/sim/psd.h"
#include "isd/support/files.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace isd::cli {

using nlohmann::ordered_json;

void check_points(int points) {
  if (points > kMaxPoints) throw UsageError("--points must be at most " + std::to_string(kMaxPoints));
}

void add_sim_options(CLI::App& sub, SimArgs& s, bool duration_required) {
  auto* d =
      sub.add_option("--duration", s.duration, "simulated time after the transient, s (default 100)")->type_name("T");
  if (duration_required) d->required();
  sub.add_option("--dt", s.dt, "RK4 step, s (default 0.001); the road noise is held over each step")->type_name("DT");
  sub.add_option("--transient", s.transient, "discarded start, s (default 5)")->type_name("T");
  add_seed_option(sub, s.seed, "seed of the road realisation, 0 to 4294967295 (default 1)");
  add_integrator_options(sub, s.integrator, s.rtol);
}

void add_integrator_options(CLI::App& sub, std::string& integrator, std::optional<double>& rtol) {
  sub.add_option("--integrator", integrator,
                 "rk4 | cvode (implicit BDF, for stiff networks) | auto (default: RK4 when it is stable at --dt for "
                 "the fastest mode, else CVODE)")
      ->type_name("I");
  sub.add_option("--rtol", rtol, "CVODE's relative tolerance per step, 1e-12 to 0.1 (default 1e-6)")->type_name("R");
}

void set_integrator(sim::SimOptions& o, const std::string& integrator, const std::optional<double>& rtol) {
  try {
    o.integrator = sim::parse_integrator(integrator);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--integrator: ") + e.what());
  }
  if (rtol) o.rtol = *rtol;
  if (!(o.rtol >= 1e-12 && o.rtol <= 0.1)) throw UsageError("--rtol must be between 1e-12 and 0.1");
}

sim::SimOptions sim_options(const SimArgs& s) {
  sim::SimOptions o;
  if (s.duration) o.duration_s = *s.duration;
  if (s.dt) o.dt_s = *s.dt;
  if (s.transient) o.transient_s = *s.transient;
  o.seed = s.seed;
  if (!(o.duration_s > 0) || !(o.dt_s > 0) || !(o.transient_s >= 0))
    throw UsageError("--duration and --dt must be positive and --transient non-negative");
  if (o.duration_s / o.dt_s > 2e9) throw UsageError("--duration/--dt asks for more than 2e9 steps");
  set_integrator(o, s.integrator, s.rtol);
  return o;
}

/// Exit status and stderr message for an analysis that did not produce numbers.
int report_status(sim::Status st, const std::string& what, const std::string& msg) {
  std::cerr << "isd: error: " << what << ": " << sim::to_string(st) << ": " << msg << '\n';
  // An inadmissible or unstable design is bad input (a named reason); divergence is a failure while running.
  return (st == sim::Status::Inadmissible || st == sim::Status::Unstable || st == sim::Status::Unsupported) ? kBadInput
                                                                                                            : kFailure;
}

namespace {

/// The run's settings for --json ("simulation"): what was asked for and the integrator that ran.
ordered_json simulation_json(const sim::SimOptions& so, const sim::RmsResult& r) {
  ordered_json j = {{"duration_s", so.duration_s},   {"dt_s", so.dt_s},
                    {"transient_s", so.transient_s}, {"seed", so.seed},
                    {"batches", so.batches},         {"integrator", r.integrator}};
  if (r.integrator == "cvode") j["rtol"] = so.rtol;
  return j;
}

/// Which integrator ran, and why, on stderr (the result on stdout is unchanged).
void say_integrator(const sim::RmsResult& r) {
  if (!r.integrator_note.empty()) message(r.integrator_note);
}

ordered_json rms_json(const Loaded& l, const sim::RmsResult& r) {
  const Model& model = l.net.model;
  ordered_json j;
  j["method"] = sim::to_string(r.method);
  ordered_json rms = ordered_json::object();
  for (int i = 0; i < model.n_outputs(); ++i) rms[model->output_names[i]] = number(r.rms[static_cast<size_t>(i)]);
  j["rms"] = rms;
  j["units"] = units_json(l.net.network);
  if (!r.ci95.empty()) {
    ordered_json ci = ordered_json::object();
    for (int i = 0; i < model.n_outputs(); ++i) ci[model->output_names[i]] = number(r.ci95[static_cast<size_t>(i)]);
    j["ci95"] = ci;
  }
  if (r.iterations > 0) j["iterations"] = r.iterations;
  if (!r.refused.empty()) {  // non-stationary outputs (docs/inputs.md): null in rms, the reason here
    ordered_json why = ordered_json::object();
    for (int i = 0; i < model.n_outputs(); ++i)
      if (!r.refused[static_cast<size_t>(i)].empty()) why[model->output_names[i]] = r.refused[static_cast<size_t>(i)];
    j["refused"] = why;
  }
  if (!r.notes.empty()) j["notes"] = r.notes;
  return j;
}

void print_rms_text(const Loaded& l, const sim::RmsResult& r) {
  const Model& model = l.net.model;
  const std::vector<std::string> units = output_units(l.net.network);
  // Deterministic inputs alone (a bump, a measured profile): the RMS is over the run, not stationary.
  bool stochastic = l.net.network.inputs.empty();
  for (const auto& in : l.net.network.inputs) stochastic |= in.stochastic;
  std::cout << (stochastic ? "# stationary RMS, method " : "# RMS over the run (deterministic inputs), method ")
            << sim::to_string(r.method) << '\n';
  for (int i = 0; i < model.n_outputs(); ++i) {
    const auto k = static_cast<size_t>(i);
    const std::string unit = k < units.size() && !units[k].empty() ? " " + units[k] : "";
    // NaN: refused (a note says why); never printed as a number.
    std::cout << std::left << std::setw(8) << model->output_names[i] << ' '
              << (std::isnan(r.rms[k]) ? std::string("refused") : fmt(r.rms[k]) + unit);
    if (!r.ci95.empty()) std::cout << "  ± " << fmt(r.ci95[k], 3) << unit << " (95 %)";
    std::cout << '\n';
  }
  for (int i = 0; i < model.n_outputs() && !r.refused.empty(); ++i)
    if (!r.refused[static_cast<size_t>(i)].empty())
      std::cerr << "isd: note: " << model->output_names[i] << " refused: " << r.refused[static_cast<size_t>(i)] << '\n';
  for (const auto& n : r.notes) std::cerr << "isd: note: " << n << '\n';
}

ordered_json road_json(const sim::RoadSpec& road) {
  ordered_json j = {{"class", std::string(1, road.road_class)},
                    {"speed_m_per_s", road.speed_m_per_s},
                    {"g0_m3", road.g0()},
                    {"n0_per_m", road.n0_per_m},
                    {"f0_hz", road.f0_hz},
                    {"intensity_scale", road.intensity_scale}};
  if (road.white_velocity()) j["kappa_m3_per_cycle"] = road.kappa();  // the H2 literature's κ
  return j;
}

// ---- rms ----
struct RmsArgs {
  CommonOptions common;
  SimArgs sim;
  std::string method = "covariance";
};

int run_rms(const RmsArgs& a) {
  const sim::RmsMethod method = rms_method(a.method);
  (void)road_from(a.common);  // bad road options first
  const sim::SimOptions so = sim_options(a.sim);
  // The covariance method needs only the linearisation: no compile (docs/codegen.md).
  Loaded l = method == sim::RmsMethod::Covariance ? load_linear(a.common) : load(a.common);
  const sim::RoadSpec road = road_from(a.common, l);
  const Model& model = l.net.model;
  std::optional<SimulationProgress> progress;
  if (method == sim::RmsMethod::Simulation) progress.emplace(model.name(), so.duration_s);
  const sim::RmsResult r = sim::rms(model, l.params, road, method, so);
  progress.reset();
  // An ill-conditioned covariance still prints the outputs it can vouch for (the refused ones are
  // null / "refused" with a note), then fails with the reason: a failure while running, exit 1.
  const bool partial = !r.ok() && r.reason == "ill-conditioned" && !r.rms.empty();
  if (!r.ok() && !partial) return report_status(r.status, "rms of '" + model.name() + "'", r.message);
  if (method == sim::RmsMethod::Simulation) say_integrator(r);
  if (a.common.json) {
    ordered_json j = rms_json(l, r);
    j["network"] = model.name();
    j["road"] = road_json(road);
    if (method == sim::RmsMethod::Simulation) j["simulation"] = simulation_json(so, r);
    print_json(j);
  } else {
    print_rms_text(l, r);
  }
  if (partial) {
    std::cerr << "isd: error: rms of '" << model.name() << "': ill-conditioned: " << r.message << '\n';
    return kFailure;
  }
  return kOk;
}

// ---- freq ----
struct FreqArgs {
  CommonOptions common;
  double from = 0, to = 0;
  int points = 0;
  std::optional<double> amplitude;
  std::string method = "linear";
  bool psd = false;
};

/// `psd` {output: [..]} (one-sided, unit²/Hz) and `psd_units` of `isd freq --psd`, into `j`.
void add_psd_json(ordered_json& j, const Loaded& l, const std::vector<std::vector<double>>& psd) {
  const Model& model = l.net.model;
  const std::vector<std::string> units = output_units(l.net.network);
  ordered_json out = ordered_json::object(), pu = ordered_json::object();
  for (int o = 0; o < model.n_outputs(); ++o) {
    const auto k = static_cast<size_t>(o);
    ordered_json col = ordered_json::array();
    for (double v : psd[k]) col.push_back(number(v));
    out[model->output_names[o]] = col;
    const std::string u = k < units.size() ? psd_unit(units[k]) : "";
    pu[model->output_names[o]] = u.empty() ? ordered_json() : ordered_json(u);
  }
  j["psd"] = out;
  j["psd_units"] = pu;
}

/// Text of --psd: the columns psd_OUTPUT… after the magnitudes of row k.
void print_psd_row(const std::vector<std::vector<double>>& psd, size_t k) {
  for (const auto& col : psd) std::cout << ',' << col[k];
}
void print_psd_header(const Model& model) {
  for (int o = 0; o < model.n_outputs(); ++o) std::cout << ",psd_" << model->output_names[o];
}

// A model of several inputs (docs/analysis.md): `magnitude` and `phase_deg` are the response to the
// first track's profile per unit amplitude (Σ_i H_i e^{−jωτ_i} over its roads, exact); `inputs` holds
// every track and force input as {name: {kind, magnitude, phase_deg}} (forces per newton).
int freq_several_inputs(const FreqArgs& a, const Loaded& l, const std::vector<double>& f) {
  const Model& model = l.net.model;
  const std::vector<double>& p = l.params;
  sim::InputResponses r;
  std::vector<std::vector<double>> psd;
  try {
    const sim::RoadSpec road = road_from(a.common, l);
    if (a.psd && road.signals) throw UsageError("--psd is not available for a network with signal inputs yet");
    r = sim::input_responses(model, p, road, f);
    if (a.psd) psd = sim::output_psd(model, p, road, f);
  } catch (const InadmissibleError& e) {
    return report_status(sim::Status::Inadmissible, "frequency response of '" + model.name() + "'", e.what());
  }
  constexpr double kDeg = 57.295779513082320876798154814105;
  auto table = [&](size_t c, bool phase) {
    ordered_json out = ordered_json::object();
    for (int o = 0; o < model.n_outputs(); ++o) {
      ordered_json col = ordered_json::array();
      for (const auto& h : r.h[c][static_cast<size_t>(o)])
        col.push_back(number(phase ? std::arg(h) * kDeg : std::abs(h)));
      out[model->output_names[o]] = col;
    }
    return out;
  };
  if (a.common.json) {
    ordered_json j;
    j["network"] = model.name();
    j["method"] = "linear";
    j["frequency_hz"] = f;
    j["magnitude"] = table(0, false);
    j["phase_deg"] = table(0, true);
    ordered_json in = ordered_json::object();
    for (size_t c = 0; c < r.names.size(); ++c)
      in[r.names[c]] = {
          {"kind", r.is_force[c] ? "force" : "track"}, {"magnitude", table(c, false)}, {"phase_deg", table(c, true)}};
    j["inputs"] = in;
    j["units"] = units_json(l.net.network);
    if (a.psd) add_psd_json(j, l, psd);
    print_json(j);
    return kOk;
  }
  // Text: one magnitude column per (input, output), the first track's without a prefix.
  std::cout << "f_hz";
  for (size_t c = 0; c < r.names.size(); ++c)
    for (int o = 0; o < model.n_outputs(); ++o)
      std::cout << ',' << (c == 0 ? std::string() : r.names[c] + ":") << model->output_names[o];
  if (a.psd) print_psd_header(model);
  std::cout << '\n' << std::setprecision(10);
  for (size_t k = 0; k < f.size(); ++k) {
    std::cout << f[k];
    for (size_t c = 0; c < r.names.size(); ++c)
      for (int o = 0; o < model.n_outputs(); ++o) std::cout << ',' << std::abs(r.h[c][static_cast<size_t>(o)][k]);
    if (a.psd) print_psd_row(psd, k);
    std::cout << '\n';
  }
  return kOk;
}

int run_freq(const FreqArgs& a) {
  sim::FreqMethod method;
  std::vector<double> f;
  check_points(a.points);
  try {
    method = sim::parse_freq_method(a.method);
    if (!(a.from > 0)) throw UsageError("--from must be positive (Hz), got " + fmt(a.from));
    if (!(a.from < a.to))
      throw UsageError("--from must be below --to (got --from " + fmt(a.from) + " --to " + fmt(a.to) + ")");
    if (!(a.to <= sim::kMaxFrequencyHz))
      throw UsageError("--to must be at most " + fmt(sim::kMaxFrequencyHz) +
                       " Hz (higher frequencies overflow the solve)");
    if (a.points < 2) throw UsageError("--points must be at least 2");
    f = sim::log_space(a.from, a.to, a.points);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  sim::FreqOptions fo;
  if (a.amplitude) {
    if (!(*a.amplitude > 0)) throw UsageError("--amplitude must be positive (metres of road displacement)");
    fo.amplitude_m = *a.amplitude;
  }
  if (a.psd && method != sim::FreqMethod::Linear)
    throw UsageError("--psd is the PSD of the linearised model: use it with --method linear");
  const sim::RoadSpec road = road_from(a.common);
  Loaded l = method == sim::FreqMethod::Linear ? load_linear(a.common) : load(a.common);
  const Model& model = l.net.model;
  if (sim::several_inputs(model) || l.net.network.has_signal_inputs()) {
    if (method != sim::FreqMethod::Linear)
      throw UsageError("'" + model.name() + "' has several inputs: only --method linear is available for it");
    return freq_several_inputs(a, l, f);
  }
  if (method != sim::FreqMethod::Linear && a.points > 50)
    message(std::string(sim::to_string(method)) + " at " + std::to_string(a.points) + " frequencies…");
  const sim::FreqResult r = sim::freq_response(model, l.params, f, method, fo);
  if (!r.ok()) return report_status(r.status, "frequency response of '" + model.name() + "'", r.message);
  // The linear method's status has checked stability: a stationary PSD exists.
  const std::vector<std::vector<double>> psd =
      a.psd ? sim::output_psd(model, l.params, road, f) : std::vector<std::vector<double>>{};

  std::vector<std::vector<sim::Peak>> peaks;
  for (const auto& mag : r.magnitude) peaks.push_back(sim::find_peaks(r.frequency_hz, mag));
  if (a.common.json) {
    ordered_json j;
    j["network"] = model.name();
    j["method"] = sim::to_string(method);
    if (method != sim::FreqMethod::Linear) j["amplitude_m"] = fo.amplitude_m;
    j["frequency_hz"] = r.frequency_hz;
    ordered_json mag = ordered_json::object(), pk = ordered_json::object();
    for (int i = 0; i < model.n_outputs(); ++i) {
      const auto k = static_cast<size_t>(i);
      ordered_json col = ordered_json::array();
      for (double v : r.magnitude[k]) col.push_back(number(v));
      mag[model->output_names[i]] = col;
      ordered_json pl = ordered_json::array();
      for (const auto& p : peaks[k]) pl.push_back({{"frequency_hz", p.frequency_hz}, {"magnitude", p.magnitude}});
      pk[model->output_names[i]] = pl;
    }
    j["magnitude"] = mag;
    if (!r.phase_deg.empty()) {  // the linear method (the nonlinear ones give magnitudes only)
      ordered_json ph = ordered_json::object();
      for (int i = 0; i < model.n_outputs(); ++i) {
        ordered_json col = ordered_json::array();
        for (double v : r.phase_deg[static_cast<size_t>(i)]) col.push_back(number(v));
        ph[model->output_names[i]] = col;
      }
      j["phase_deg"] = ph;
    }
    j["peaks"] = pk;
    j["units"] = units_json(l.net.network);
    if (a.psd) add_psd_json(j, l, psd);
    print_json(j);
  } else {
    std::cout << "f_hz";
    for (int i = 0; i < model.n_outputs(); ++i) std::cout << ',' << model->output_names[i];
    if (a.psd) print_psd_header(model);
    std::cout << '\n' << std::setprecision(10);
    for (size_t k = 0; k < r.frequency_hz.size(); ++k) {
      std::cout << r.frequency_hz[k];
      for (const auto& m : r.magnitude) std::cout << ',' << m[k];
      if (a.psd) print_psd_row(psd, k);
      std::cout << '\n';
    }
    for (int i = 0; i < model.n_outputs(); ++i)
      for (const auto& p : peaks[static_cast<size_t>(i)])
        std::cerr << "isd: peak of " << model->output_names[i] << " at " << fmt(p.frequency_hz, 4)
                  << " Hz: " << fmt(p.magnitude, 5) << '\n';
  }
  return kOk;
}

// ---- simulate ----
struct SimulateArgs {
  CommonOptions common;
  SimArgs sim;
  std::string csv;
  int decimate = 1;
};

// Row by row into `s` (a file or stdout): the text is never held whole in memory.
// One road: `t,q,OUTPUTS…`. Several roads: `t,q,q_NODE2,…,OUTPUTS…` — q is the first road's
// displacement, then one column per further road named by its node (docs/analysis.md).
void write_history_csv(std::ostream& s, const Model& model, const sim::TimeHistory& h,
                       const std::vector<std::vector<double>>* more_roads = nullptr) {
  s << "t,q";
  if (more_roads)
    for (int i = 1; i < model->n_roads; ++i) s << ",q_" << model->road_nodes[i];
  for (int i = 0; i < model.n_outputs(); ++i) s << ',' << model->output_names[i];
  s << '\n' << std::setprecision(12);
  for (size_t k = 0; k < h.t.size(); ++k) {
    s << h.t[k] << ',' << h.q[k];
    if (more_roads)
      for (size_t i = 1; i < more_roads->size(); ++i) s << ',' << (*more_roads)[i][k];
    for (const auto& y : h.y) s << ',' << y[k];
    s << '\n';
  }
}

// A network with signal inputs (docs/inputs.md): the CSV has t, every input's signal (named after
// the input), then the outputs; the JSON adds peak, vdv and mean_square over the run.
int simulate_signal_inputs(const SimulateArgs& a, const Loaded& l, const sim::RoadSpec& road,
                           const sim::SimOptions& so) {
  const Model& model = l.net.model;
  sim::SignalHistory h;
  try {
    h = sim::simulate_signals(model, l.params, road, *road.signals, so, a.decimate);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (!h.rms.ok()) return report_status(h.rms.status, "simulation of '" + model.name() + "'", h.rms.message);
  const auto write = [&](std::ostream& s) {
    s << 't';
    for (const sim::SignalInput& in : road.signals->inputs) s << ',' << in.name;
    for (int i = 0; i < model.n_outputs(); ++i) s << ',' << model->output_names[i];
    s << '\n' << std::setprecision(12);
    for (size_t k = 0; k < h.t.size(); ++k) {
      s << h.t[k];
      for (const auto& v : h.inputs) s << ',' << v[k];
      for (const auto& y : h.y) s << ',' << y[k];
      s << '\n';
    }
  };
  const bool to_file = !a.csv.empty() && a.csv != "-";
  if (to_file) {
    support::OutputFile out(a.csv);
    write(out.stream());
    out.commit();
    message("wrote " + std::to_string(h.t.size()) + " rows to " + a.csv);
  } else if (a.csv == "-") {
    write(std::cout);
  }
  if (a.common.json) {
    ordered_json j = rms_json(l, h.rms);
    j["network"] = model.name();
    j["samples"] = h.t.size();
    for (const auto& [key, v] : {std::pair<const char*, const std::vector<double>*>{"peak", &h.peak},
                                 {"vdv", &h.vdv},
                                 {"mean_square", &h.mean_square}}) {
      ordered_json o = ordered_json::object();
      for (int i = 0; i < model.n_outputs(); ++i) o[model->output_names[i]] = number((*v)[static_cast<size_t>(i)]);
      j[key] = o;
    }
    sim::SimOptions ran = so;
    if (!road.signals->any_stochastic()) ran.transient_s = 0;  // deterministic inputs alone start at rest at t = 0
    j["simulation"] = simulation_json(ran, h.rms);
    if (!a.csv.empty()) j["csv"] = a.csv;
    print_json(j);
  } else if (a.csv.empty()) {
    write(std::cout);
  } else if (to_file) {
    print_rms_text(l, h.rms);
  }
  return kOk;
}

int run_simulate(const SimulateArgs& a) {
  const sim::RoadSpec road = road_from(a.common);
  const sim::SimOptions so = sim_options(a.sim);
  if (a.decimate < 1) throw UsageError("--decimate must be ≥ 1");
  if (a.csv == "-" && a.common.json) throw UsageError("--csv - and --json would both write to stdout");
  if (!a.csv.empty() && a.csv != "-") support::check_replaceable_file(a.csv);  // refuse before simulating
  Loaded l = load(a.common);
  std::optional<SimulationProgress> progress(std::in_place, l.net.model.name(), so.duration_s);
  if (l.net.network.has_signal_inputs()) return simulate_signal_inputs(a, l, road_from(a.common, l), so);
  const Model& model = l.net.model;
  sim::TimeHistory h;
  std::vector<std::vector<double>> roads;
  const std::vector<std::vector<double>>* more = nullptr;
  if (sim::several_inputs(model)) {  // every road's displacement goes into the CSV
    sim::InputsHistory ih = sim::simulate_inputs(model, l.params, road, so, a.decimate);
    h.t = std::move(ih.t);
    if (!ih.roads.empty()) h.q = ih.roads[0];
    h.y = std::move(ih.y);
    h.rms = std::move(ih.rms);
    roads = std::move(ih.roads);
    more = &roads;
  } else {
    h = sim::simulate(model, l.params, road, so, a.decimate);
  }
  progress.reset();
  if (!h.rms.ok()) return report_status(h.rms.status, "simulation of '" + model.name() + "'", h.rms.message);
  say_integrator(h.rms);
  const bool to_file = !a.csv.empty() && a.csv != "-";
  if (to_file) {
    support::OutputFile out(a.csv);  // removed again if anything below throws or a signal comes
    write_history_csv(out.stream(), model, h, more);
    out.commit();
    message("wrote " + std::to_string(h.t.size()) + " rows to " + a.csv);
  } else if (a.csv == "-") {
    write_history_csv(std::cout, model, h, more);
  }
  if (a.common.json) {
    ordered_json j = rms_json(l, h.rms);
    j["network"] = model.name();
    j["samples"] = h.t.size();
    // peak, vdv = (∫y⁴dt)^¼, mean_square = (1/T)∫y²dt over the kept samples (every one unless --decimate).
    ordered_json peak = ordered_json::object(), vdv = ordered_json::object(), ms = ordered_json::object();
    const double step = so.dt_s * a.decimate;
    for (int i = 0; i < model.n_outputs(); ++i) {
      double pk = 0, s2 = 0, s4 = 0;
      for (double v : h.y[static_cast<size_t>(i)]) pk = std::max(pk, std::fabs(v)), s2 += v * v, s4 += v * v * v * v;
      const double n = static_cast<double>(std::max<size_t>(h.t.size(), 1));
      peak[model->output_names[i]] = number(pk);
      vdv[model->output_names[i]] = number(std::pow(s4 * step, 0.25));
      ms[model->output_names[i]] = number(s2 / n);
    }
    j["peak"] = peak;
    j["vdv"] = vdv;
    j["mean_square"] = ms;
    j["simulation"] = simulation_json(so, h.rms);
    if (!a.csv.empty()) j["csv"] = a.csv;
    print_json(j);
  } else if (a.csv.empty()) {
    write_history_csv(std::cout, model, h, more);
  } else if (to_file) {
    print_rms_text(l, h.rms);
  }
  return kOk;
}

}  // namespace

Runner add_rms(CLI::App& app) {
  auto a = std::make_shared<RmsArgs>();
  auto* sub = app.add_subcommand("rms", "stationary RMS of every output under the random road");
  add_common_options(*sub, a->common);
  sub->add_option("--method", a->method, "covariance (exact, linearised) | simulation | equivalent-linearization")
      ->type_name("M");
  add_sim_options(*sub, a->sim, false);
  return [a] { return run_rms(*a); };
}

Runner add_freq(CLI::App& app) {
  auto a = std::make_shared<FreqArgs>();
  auto* sub = app.add_subcommand("freq", "amplitude of each output per unit road-displacement amplitude");
  add_common_options(*sub, a->common);
  sub->add_option("--from", a->from, "lowest frequency, Hz")->required()->type_name("F1");
  sub->add_option("--to", a->to, "highest frequency, Hz")->required()->type_name("F2");
  sub->add_option("--points", a->points, "number of log-spaced frequencies (at most 100000)")
      ->required()
      ->type_name("N");
  sub->add_option("--amplitude", a->amplitude, "road amplitude for the nonlinear methods, m (default 0.01)")
      ->type_name("A");
  sub->add_option("--method", a->method, "linear | harmonic-balance | sine-dwell")->type_name("M");
  sub->add_flag("--psd", a->psd,
                "also each output's one-sided PSD under the road, unit²/Hz (JSON `psd`; text columns psd_OUTPUT)");
  return [a] { return run_freq(*a); };
}

Runner add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* sub = app.add_subcommand("simulate", "time histories of the road and every output");
  add_common_options(*sub, a->common);
  add_sim_options(*sub, a->sim, true);
  sub->add_option("--csv", a->csv, "write t,q,OUTPUTS… to FILE, '-' for stdout (default: CSV on stdout unless --json)")
      ->type_name("FILE");
  sub->add_option("--decimate", a->decimate, "keep every N-th step in the history (default 1)")->type_name("N");
  return [a] { return run_simulate(*a); };
}

}  // namespace isd::cli
