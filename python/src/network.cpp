// isd.Network (network.h): loading through the CLI's load(), analyses through isd_sim.
#include "network.h"

#include "bridge.h"
#include "isd/app/sim_args.h"
#include "isd/app/state_space.h"
#include "isd/app/hinf_input.h"

#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"
#include "isd/sim/hinf.h"
#include "isd/sim/inputs.h"
#include "isd/support/files.h"
#include "isd/synth/network.h"

#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace py = pybind11;

namespace isd::python {
namespace {

/// The road keyword arguments (the CLI's road options) into CommonOptions; other keywords are an
/// error naming what the call takes.
cli::CommonOptions road_options(const py::kwargs& kw, const std::string& call) {
  cli::CommonOptions o;
  for (const auto& [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    if (v.is_none()) continue;
    if (key == "road")
      o.road_class = py::str(v).cast<std::string>();
    else if (key == "speed")
      o.speed = number_arg(v, "speed");
    else if (key == "g0")
      o.g0 = number_arg(v, "g0");
    else if (key == "f0")
      o.f0 = number_arg(v, "f0");
    else if (key == "intensity_scale")
      o.intensity_scale = number_arg(v, "intensity_scale");
    else if (key == "kappa")
      o.kappa = number_arg(v, "kappa");
    else
      throw InputError(call + "() got an unexpected keyword argument '" + key +
                       "' (road options: road, speed, g0, f0, intensity_scale, kappa)");
  }
  return o;
}

/// "what: status: message", the text `isd` prints for an analysis that produced no numbers, raised
/// as the exception of the CLI's exit status for it.
[[noreturn]] void raise_status(sim::Status st, const std::string& what, const std::string& msg) {
  const std::string text = what + ": " + sim::to_string(st) + ": " + msg;
  if (st == sim::Status::Inadmissible || st == sim::Status::Unstable || st == sim::Status::Unsupported)
    throw InputError(text);
  throw RunError(text);
}

py::array_t<double> array(const std::vector<double>& v) { return py::array_t<double>(v.size(), v.data()); }

py::array_t<std::complex<double>> array(const std::vector<std::complex<double>>& v) {
  return py::array_t<std::complex<double>>(v.size(), v.data());
}

py::array_t<double> matrix(const std::vector<double>& m, int rows, int cols) {
  py::array_t<double> a({rows, cols});
  std::copy(m.begin(), m.end(), a.mutable_data());
  return a;
}

/// The same checks as `isd rms/simulate` apply to --duration, --dt, --transient, --integrator, --rtol.
sim::SimOptions sim_options(double duration, double dt, double transient, unsigned long long seed,
                            const std::string& integrator, double rtol) {
  sim::SimOptions o;
  try {
    o.integrator = sim::parse_integrator(integrator);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (!(rtol >= 1e-12 && rtol <= 0.1)) throw InputError("rtol must be between 1e-12 and 0.1");
  o.rtol = rtol;
  o.duration_s = duration;
  o.dt_s = dt;
  o.transient_s = transient;
  o.seed = seed;
  if (seed > cli::kMaxSeed) throw InputError("seed must be an integer from 0 to " + std::to_string(cli::kMaxSeed));
  if (!(o.duration_s > 0) || !(o.dt_s > 0) || !(o.transient_s >= 0))
    throw InputError("duration and dt must be positive and transient non-negative");
  if (o.duration_s / o.dt_s > 2e9) throw InputError("duration/dt asks for more than 2e9 steps");
  return o;
}

py::dict road_dict(const sim::RoadSpec& road) {
  py::dict d;
  d["class"] = std::string(1, road.road_class);
  d["speed_m_per_s"] = road.speed_m_per_s;
  d["g0_m3"] = road.g0();
  d["n0_per_m"] = road.n0_per_m;
  d["f0_hz"] = road.f0_hz;
  d["intensity_scale"] = road.intensity_scale;
  if (road.white_velocity()) d["kappa_m3_per_cycle"] = road.kappa();
  return d;
}

}  // namespace

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string templ = std::string(base && *base ? base : "/tmp") + "/isd-python-XXXXXX";
  if (mkdtemp(templ.data()) == nullptr) throw RunError("cannot create a temporary folder for a network text");
  path = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

Network::Network(const std::string& net, const py::dict& sets, const py::dict& fills, std::shared_ptr<TempDir> temp,
                 std::vector<std::string> inputs)
    : source_(net), inputs_(std::move(inputs)), temp_(std::move(temp)) {
  for (const auto& [k, v] : sets) {
    const std::string name = py::str(k).cast<std::string>();
    sets_.push_back(
        name + "=" +
        (py::isinstance<py::str>(v) ? v.cast<std::string>() : exact_text(number_arg(v, "set['" + name + "']"))));
  }
  for (const auto& [k, v] : fills)
    fills_.push_back(py::str(k).cast<std::string>() + "=" + py::str(v).cast<std::string>());
  // A network met for the first time is derived: a long call. The linear answers need no compile
  // (docs/codegen.md); a simulation compiles it when first asked (compiled()).
  loaded_ = long_call([&] { return cli::load_linear(source_, sets_, fills_, inputs_); });
  if (loaded_.net.origin != "interpreted") compiled_ = loaded_;
}

const cli::Loaded& Network::compiled() const {
  if (!compiled_) compiled_ = long_call([&] { return cli::load(source_, sets_, fills_, inputs_); });
  return *compiled_;
}

py::dict Network::params() const {
  py::dict d;
  const auto names = loaded_.net.model.param_names();
  for (size_t i = 0; i < names.size(); ++i) d[py::str(names[i])] = loaded_.params[i];
  return d;
}

std::vector<std::string> Network::inputs() const {
  const Model& model = loaded_.net.model;
  std::vector<std::string> in{"q", "qd", "qdd"};
  for (int i = 1; i < model->n_roads; ++i)
    for (const char* d : {"q_", "qd_", "qdd_"}) in.push_back(d + std::string(model->road_nodes[i]));
  for (int i = 0; i < model->n_forces; ++i) in.push_back("f_" + std::string(model->force_names[i]));
  return in;
}

py::dict Network::rms(const std::string& method_name, const py::kwargs& kw) const {
  // The simulation options are keywords too (as on the command line).
  double duration = 100, dt = 1e-3, transient = 5;
  unsigned long long seed = 1;
  std::string integrator = "auto";
  double rtol = 1e-6;
  py::kwargs road_kw;
  for (const auto& [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    if (key == "duration")
      duration = number_arg(v, "duration");
    else if (key == "dt")
      dt = number_arg(v, "dt");
    else if (key == "transient")
      transient = number_arg(v, "transient");
    else if (key == "seed")
      seed = v.cast<unsigned long long>();
    else if (key == "integrator")
      integrator = v.cast<std::string>();
    else if (key == "rtol")
      rtol = v.cast<double>();
    else
      road_kw[k] = v;
  }
  const sim::RmsMethod method = cli::rms_method(method_name);
  const sim::RoadSpec road = road_for(road_options(road_kw, "rms"));
  const sim::SimOptions so = sim_options(duration, dt, transient, seed, integrator, rtol);
  const Model& model = method == sim::RmsMethod::Covariance ? loaded_.net.model : compiled().net.model;
  const sim::RmsResult r = long_call([&] { return sim::rms(model, loaded_.params, road, method, so); });
  if (!r.ok()) raise_status(r.status, "rms of '" + model.name() + "'", r.message);
  py::dict d, values, ci;
  d["network"] = model.name();
  d["method"] = sim::to_string(r.method);
  const auto outs = model.output_names();
  for (size_t i = 0; i < outs.size(); ++i) values[py::str(outs[i])] = r.rms[i];
  d["rms"] = values;
  if (!r.ci95.empty()) {
    for (size_t i = 0; i < outs.size(); ++i) ci[py::str(outs[i])] = r.ci95[i];
    d["ci95"] = ci;
  }
  if (r.iterations > 0) d["iterations"] = r.iterations;
  if (!r.refused.empty()) {  // non-stationary outputs: NaN in rms, the reason here (docs/inputs.md)
    py::dict why;
    for (size_t i = 0; i < outs.size(); ++i)
      if (!r.refused[i].empty()) why[py::str(outs[i])] = r.refused[i];
    d["refused"] = why;
  }
  d["notes"] = r.notes;
  d["road"] = road_dict(road);
  if (method == sim::RmsMethod::Simulation) {
    py::dict s;
    s["duration_s"] = so.duration_s;
    s["dt_s"] = so.dt_s;
    s["transient_s"] = so.transient_s;
    s["seed"] = so.seed;
    s["batches"] = so.batches;
    s["integrator"] = r.integrator;  // the one that ran, as `isd rms --json`
    if (r.integrator == "cvode") s["rtol"] = so.rtol;
    d["simulation"] = s;
  }
  return d;
}

py::dict Network::freq(const py::object& frequencies, const std::string& method_name, const py::object& amplitude,
                       const py::kwargs& kw) const {
  // The CLI's cap on --points, checked before the array is converted or anything allocated.
  const Py_ssize_t count = PyObject_Length(frequencies.ptr());
  if (count < 0) {
    PyErr_Clear();
    throw InputError("f_hz must be a sequence or array of frequencies in Hz");
  }
  if (count > cli::kMaxPoints)
    throw InputError("f_hz has " + std::to_string(count) + " frequencies; at most " + std::to_string(cli::kMaxPoints) +
                     " (as isd freq --points)");
  std::vector<double> f_hz;
  try {
    f_hz = frequencies.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw InputError("f_hz must be a sequence or array of numbers (frequencies in Hz)");
  }
  const sim::RoadSpec road = road_for(road_options(kw, "freq"));
  sim::FreqMethod method;
  try {
    method = sim::parse_freq_method(method_name);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  sim::FreqOptions fo;
  if (!amplitude.is_none()) {
    fo.amplitude_m = number_arg(amplitude, "amplitude");
    if (!(fo.amplitude_m > 0)) throw InputError("amplitude must be positive (metres of road displacement)");
  }
  // The nonlinear methods integrate the equations: the compiled model.
  const Model& model = method == sim::FreqMethod::Linear ? loaded_.net.model : compiled().net.model;
  const auto outs = model.output_names();
  py::dict d;
  if (sim::several_inputs(model)) {
    if (method != sim::FreqMethod::Linear)
      throw InputError("'" + model.name() + "' has several inputs: only method='linear' is available for it");
    const sim::InputResponses r = long_call([&] { return sim::input_responses(model, loaded_.params, road, f_hz); });
    for (size_t o = 0; o < outs.size(); ++o) d[py::str(outs[o])] = array(r.h[0][o]);
    return d;
  }
  sim::FreqResult r;
  std::vector<std::vector<std::complex<double>>> h;
  long_call([&] {
    // freq_response decides admissibility and stability exactly as `isd freq`; linear_response
    // gives the same solve's complex values.
    r = sim::freq_response(model, loaded_.params, f_hz, method, fo);
    if (r.ok() && method == sim::FreqMethod::Linear) h = sim::linear_response(model, loaded_.params, f_hz);
  });
  if (!r.ok()) raise_status(r.status, "frequency response of '" + model.name() + "'", r.message);
  for (size_t o = 0; o < outs.size(); ++o)
    d[py::str(outs[o])] =
        method == sim::FreqMethod::Linear ? py::object(array(h[o])) : py::object(array(r.magnitude[o]));
  return d;
}

py::dict Network::hinf(const py::object& input, double tolerance, const py::kwargs& kw) const {
  const sim::RoadSpec road = cli::road_from(road_options(kw, "hinf"));
  if (!(tolerance >= 1e-13 && tolerance <= 0.1)) throw InputError("tolerance must be between 1e-13 and 0.1");
  const int channel = cli::hinf_input_index(loaded_, input.is_none() ? std::string() : input.cast<std::string>());
  const Model& model = loaded_.net.model;
  sim::HinfOptions o;
  o.tolerance = tolerance;
  sim::HinfResult r;
  {
    py::gil_scoped_release release;
    r = sim::hinf(model, loaded_.params, channel, road, o);
  }
  if (!r.ok()) raise_status(r.status, "H-infinity norm of '" + model.name() + "'", r.message);
  py::dict d, values, freq;
  const auto outs = model.output_names();
  for (size_t k = 0; k < outs.size(); ++k) {
    values[py::str(outs[k])] = r.value[k];
    freq[py::str(outs[k])] = r.frequency_hz[k];
  }
  d["network"] = model.name();
  d["from"] = r.from;
  d["linearised"] = r.linearised;
  d["hinf"] = values;
  d["frequency_hz"] = freq;
  d["tolerance"] = tolerance;
  d["eigen_solves"] = r.eigen_solves;
  d["notes"] = r.notes;
  return d;
}

py::dict Network::simulate(double duration, double dt, unsigned long long seed, double transient, int decimate,
                           const std::string& integrator, double rtol, const py::kwargs& kw) const {
  const sim::RoadSpec road = road_for(road_options(kw, "simulate"));
  const sim::SimOptions so = sim_options(duration, dt, transient, seed, integrator, rtol);
  if (decimate < 1) throw InputError("decimate must be >= 1");
  const Model& model = compiled().net.model;
  sim::TimeHistory h;
  std::vector<std::vector<double>> roads;
  if (road.signals) {  // every input's signal by its name, then the outputs and the run's figures
    const sim::SignalHistory sh = long_call([&] {
      try {
        return sim::simulate_signals(model, loaded_.params, road, *road.signals, so, decimate);
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
    });
    if (!sh.rms.ok()) raise_status(sh.rms.status, "simulation of '" + model.name() + "'", sh.rms.message);
    py::dict d, peak, vdv, ms;
    d["t"] = array(sh.t);
    for (size_t i = 0; i < road.signals->inputs.size(); ++i)
      d[py::str(road.signals->inputs[i].name)] = array(sh.inputs[i]);
    const auto outs = model.output_names();
    for (size_t o = 0; o < outs.size(); ++o) {
      d[py::str(outs[o])] = array(sh.y[o]);
      peak[py::str(outs[o])] = sh.peak[o];
      vdv[py::str(outs[o])] = sh.vdv[o];
      ms[py::str(outs[o])] = sh.mean_square[o];
    }
    d["peak"] = peak;
    d["vdv"] = vdv;
    d["mean_square"] = ms;
    return d;
  }
  long_call([&] {
    if (sim::several_inputs(model)) {
      sim::InputsHistory ih = sim::simulate_inputs(model, loaded_.params, road, so, decimate);
      h.t = std::move(ih.t);
      if (!ih.roads.empty()) h.q = ih.roads[0];
      h.y = std::move(ih.y);
      h.rms = std::move(ih.rms);
      roads = std::move(ih.roads);
    } else {
      h = sim::simulate(model, loaded_.params, road, so, decimate);
    }
  });
  if (!h.rms.ok()) raise_status(h.rms.status, "simulation of '" + model.name() + "'", h.rms.message);
  py::dict d;
  d["t"] = array(h.t);
  d["q"] = array(h.q);
  for (size_t i = 1; i < roads.size(); ++i) d[py::str("q_" + std::string(model->road_nodes[i]))] = array(roads[i]);
  const auto outs = model.output_names();
  // As `isd simulate --json`: peak, vdv = (∫y⁴dt)^¼ and mean_square = (1/T)∫y²dt over the kept samples.
  py::dict peak, vdv, ms;
  const double step = dt * decimate;
  for (size_t o = 0; o < outs.size(); ++o) {
    d[py::str(outs[o])] = array(h.y[o]);
    double pk = 0, s2 = 0, s4 = 0;
    for (double v : h.y[o]) pk = std::max(pk, std::fabs(v)), s2 += v * v, s4 += v * v * v * v;
    peak[py::str(outs[o])] = pk;
    vdv[py::str(outs[o])] = std::pow(s4 * step, 0.25);
    ms[py::str(outs[o])] = s2 / static_cast<double>(std::max<size_t>(h.t.size(), 1));
  }
  d["peak"] = peak;
  d["vdv"] = vdv;
  d["mean_square"] = ms;
  return d;
}

py::tuple Network::linear() const {
  const cli::StateSpace ss = cli::state_space(loaded_);
  return py::make_tuple(matrix(ss.A, ss.n, ss.n), matrix(ss.B, ss.n, ss.nu), matrix(ss.C, ss.ny, ss.n),
                        matrix(ss.D, ss.ny, ss.nu));
}

py::object Network::cli(const std::string& subcommand, const std::vector<std::string>& options) const {
  std::vector<std::string> args{subcommand, source_};
  for (const auto& s : sets_) args.insert(args.end(), {"--set", s});
  for (const auto& f : fills_) args.insert(args.end(), {"--fill", f});
  for (const auto& i : inputs_) args.insert(args.end(), {"--input", i});
  args.insert(args.end(), options.begin(), options.end());
  args.push_back("--json");
  return run_cli_json(args);
}

Network load_string(const std::string& text, const py::dict& sets, const py::dict& fills) {
  // The limit of network files (support::read_input_file), before anything is parsed or written.
  if (text.size() > support::kMaxInputBytes)
    throw InputError("<string>: the network text is larger than " + std::to_string(support::kMaxInputBytes >> 20) +
                     " MiB, the limit for input files");
  (void)synth::parse_network(text, "<string>");  // a syntax error names the text, not a temporary file
  auto dir = std::make_shared<TempDir>();
  const std::string path = dir->path + "/network.isd";
  support::write_file(path, text);
  return Network(path, sets, fills, dir);
}

}  // namespace isd::python
