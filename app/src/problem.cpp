// The design problem of `isd optimize` (problem.h).
#include "isd/app/problem.h"

#include "isd/search/program.h"
#include "isd/synth/problem.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace isd::cli {

namespace {

optim::ExprProgram convert(const synth::Rpn& rpn, const synth::SourceLoc& loc) {
  try {
    return search::to_program(rpn);
  } catch (const std::invalid_argument& e) {
    throw synth::Error(loc, e.what());
  }
}

struct Converter {
  const synth::Network& network;
  const Model& model;
  const Loaded* baseline;
  std::string baseline_name;

  /// rms(OUT, IN, …): the model's input channels (sim::RmsResult::input_variance: its tracks, then
  /// its forces; a one-road model has the one channel `default`; with signal inputs the independent
  /// random signals, synth::Network::stochastic_signals()), ascending. Naming every channel is
  /// the total, so it becomes rms(OUT) (and works with every method).
  std::vector<int> input_channels(const synth::ProblemRef& r, bool shares) const {
    if (r.inputs.empty()) return {};
    std::vector<std::string> channels;
    if (shares && network.has_signal_inputs()) {  // the shares of the signal inputs' covariance (sim/signals.h)
      channels = network.stochastic_signals();
    } else if (model->n_roads > 0) {
      for (int t = 0; t < model->n_tracks; ++t) channels.emplace_back(model->track_names[t]);
      for (int k = 0; k < model->n_forces; ++k) channels.emplace_back(model->force_names[k]);
    } else {
      channels.emplace_back(synth::kDefaultTrack);
    }
    std::vector<int> out;
    for (const std::string& name : r.inputs) {
      const auto it = std::find(channels.begin(), channels.end(), name);
      if (it == channels.end()) throw synth::Error(r.loc, "'" + name + "' is not an input of the compiled model");
      out.push_back(static_cast<int>(it - channels.begin()));
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    if (out.size() == channels.size()) out.clear();
    return out;
  }

  optim::CompiledExpr operator()(const GiNaC::ex& e, const synth::ProblemRefs& refs, const std::string& text,
                                 const synth::SourceLoc& loc) const {
    const synth::CompiledProblemExpr c = synth::compile_problem_expr(network, e, refs, text, loc);
    optim::CompiledExpr out;
    out.text = text;
    for (const synth::ProblemRef& r : c.refs) {
      optim::ExprRef ref;
      ref.name = r.name;
      if (r.kind == synth::ProblemRef::Param) {
        ref.kind = optim::ExprRef::Param;
        ref.index = model.param_index(r.name);
      } else if (r.kind == synth::ProblemRef::Rms) {
        ref.kind = optim::ExprRef::Rms;
        ref.index = model.output_index(r.name);
        ref.inputs = input_channels(r, true);
      } else if (r.kind == synth::ProblemRef::Hinf) {
        // hinf(OUT, IN): IN's channel; a one-road model's only input needs none (its track name is allowed).
        ref.kind = optim::ExprRef::Hinf;
        ref.index = model.output_index(r.name);
        if (model->n_roads > 0 && !r.inputs.empty()) ref.inputs = input_channels(r, false);
        if (model->n_roads > 0 && r.inputs.empty() && model->n_tracks + model->n_forces > 1)
          throw synth::Error(r.loc, "hinf(" + r.name + ") needs its input named, hinf(" + r.name +
                                        ", INPUT): the network has several (its road tracks and forces)");
      } else if (r.kind == synth::ProblemRef::Peak || r.kind == synth::ProblemRef::Vdv ||
                 r.kind == synth::ProblemRef::MeanSquare) {
        // peak(OUT), vdv(OUT), mean_square(OUT): over a simulation of the deterministic inputs alone.
        ref.kind = r.kind == synth::ProblemRef::Peak  ? optim::ExprRef::Peak
                   : r.kind == synth::ProblemRef::Vdv ? optim::ExprRef::Vdv
                                                      : optim::ExprRef::MeanSquare;
        ref.index = model.output_index(r.name);
        const bool deterministic = std::any_of(network.inputs.begin(), network.inputs.end(),
                                               [](const synth::Input& in) { return !in.stochastic; });
        if (!deterministic)
          throw synth::Error(r.loc, std::string(optim::ref_function(ref.kind)) + "(" + r.name +
                                        ") is over the deterministic inputs (step, bump, harmonic, chirp, table, or "
                                        "same of one), and network '" +
                                        network.name +
                                        "' has none: add one, e.g. --input \"bump NODE disp bump height = 0.05 "
                                        "duration = 0.1\" (docs/inputs.md)");
      } else {
        ref.kind = optim::ExprRef::Baseline;
        if (baseline == nullptr)
          throw synth::Error(r.loc,
                             "baseline(" + r.name +
                                 ") needs a baseline network: give --baseline NET or a 'baseline FILE' line in the "
                                 "network file");
        ref.index = baseline->net.model.output_index(r.name);
        if (ref.index < 0)
          throw synth::Error(r.loc, "the baseline '" + baseline_name + "' has no output '" + r.name + "'");
      }
      if (ref.index < 0) throw synth::Error(r.loc, "'" + r.name + "' is not in the compiled model");
      out.refs.push_back(ref);
    }
    out.value = convert(c.value, loc);
    for (const auto& d : c.d) out.d.push_back(convert(d, loc));
    out.validate();
    return out;
  }
};

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

}  // namespace

ProblemStatements parse_problem(const synth::Network& net, const ProblemOptions& o) {
  ProblemStatements st;
  // Statements: the options' objectives replace the file's; constraints add up.
  std::vector<synth::ObjectiveStatement>& objectives = st.objectives;
  if (o.objectives.empty()) {
    objectives = net.objectives;
  } else {
    for (const auto& text : o.objectives) objectives.push_back(synth::parse_objective_option(net, text));
  }
  if (objectives.empty())
    throw UsageError("network '" + net.name +
                     "' states no objective: give --objective EXPR or add 'objective NAME = EXPR' "
                     "to " +
                     net.file + " (docs/optimization.md)");
  std::vector<synth::ConstraintStatement>& constraints = st.constraints;
  constraints = net.constraints;
  for (const auto& text : o.constraints) constraints.push_back(synth::parse_constraint_option(net, text));
  // The engineering shorthands, written in the language.
  if (o.max_static_deflection)
    constraints.push_back(synth::parse_constraint_option(net, "m1*9.81/k1 <= " + num(*o.max_static_deflection),
                                                         "--max-static-deflection"));
  if (o.min_body_frequency)
    constraints.push_back(synth::parse_constraint_option(
        net, "sqrt(k1/m1)/(2*3.141592653589793) >= " + num(*o.min_body_frequency), "--min-body-frequency"));
  if (o.max_working_space)
    constraints.push_back(
        synth::parse_constraint_option(net, "3*rms(SWS) <= " + num(*o.max_working_space), "--max-working-space"));

  // The baseline: --baseline, else the file's `baseline FILE` (relative to the file), else none.
  std::optional<Loaded>& base = st.baseline;
  std::string& baseline_desc = st.baseline_desc;
  if (o.baseline) {
    base = o.linear_baseline ? load_linear(*o.baseline, o.baseline_sets) : load(*o.baseline, o.baseline_sets);
    baseline_desc = *o.baseline + " (--baseline)";
  } else if (!net.baseline_file.empty()) {
    std::filesystem::path p(net.baseline_file);
    if (p.is_relative()) p = std::filesystem::path(net.file).parent_path() / p;
    try {
      base = o.linear_baseline ? load_linear(p.string(), o.baseline_sets) : load(p.string(), o.baseline_sets);
    } catch (const UsageError& e) {
      throw synth::Error(net.baseline_loc, std::string("cannot load the baseline: ") + e.what());
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const synth::Error*>(&e) != nullptr) throw;
      throw synth::Error(net.baseline_loc, std::string("cannot load the baseline: ") + e.what());
    }
    baseline_desc = net.baseline_file + " (" + net.file + ":" + std::to_string(net.baseline_loc.line) + ")";
  } else {
    if (!o.baseline_sets.empty())
      throw UsageError("--baseline-set needs a baseline (--baseline NET or 'baseline FILE')");
    baseline_desc = "none";
  }

  return st;
}

void compile_problem(const synth::Network& net, const Model& model, const ProblemStatements& st,
                     optim::DesignProblem& pb) {
  const std::optional<Loaded>& base = st.baseline;
  const Converter convert{net, model, base ? &*base : nullptr, base ? base->net.model.name() : ""};
  pb.objectives.clear();
  for (const auto& s : st.objectives) pb.objectives.push_back({s.name, convert(s.expr, s.refs, s.text, s.loc)});
  pb.problem_constraints.clear();
  for (const auto& s : st.constraints) {
    optim::ProblemConstraint c;
    c.text = s.text;
    c.less_equal = s.less_equal;
    c.lhs = convert(s.lhs, s.refs, s.text, s.loc);
    c.rhs = convert(s.rhs, s.refs, s.text, s.loc);
    pb.problem_constraints.push_back(std::move(c));
  }
  pb.outputs = model.output_names();
  if (base) {
    pb.baseline_model = base->net.model;
    pb.baseline_params = base->params;
  }
}

void build_design_problem(const Loaded& l, const ProblemOptions& o, optim::DesignProblem& pb,
                          std::string& baseline_desc) {
  const ProblemStatements st = parse_problem(l.net.network, o);
  compile_problem(l.net.network, l.net.model, st, pb);
  baseline_desc = st.baseline_desc;
}

std::string describe_problem(const optim::DesignProblem& pb, const std::string& baseline_desc,
                             const std::string& algorithm) {
  std::ostringstream s;
  s << "# problem\n";
  for (size_t i = 0; i < pb.objectives.size(); ++i)
    s << (i == 0 ? "minimise     " : "             ") << pb.objectives[i].name
      << (pb.objectives[i].name == pb.objectives[i].expr.text ? "" : " = " + pb.objectives[i].expr.text) << '\n';
  for (size_t i = 0; i < pb.problem_constraints.size(); ++i)
    s << (i == 0 ? "subject to   " : "             ") << pb.problem_constraints[i].text << '\n';
  s << "over         ";
  for (size_t i = 0; i < pb.variables.size(); ++i)
    s << (i ? ", " : "") << pb.variables[i].name << " in [" << fmt(pb.variables[i].lo) << ", "
      << fmt(pb.variables[i].hi) << "]";
  s << "\nbaseline     " << baseline_desc << '\n';
  s << "method       " << sim::to_string(pb.method) << ", " << algorithm << '\n';
  const sim::RoadSpec& r = pb.road;
  s << "road         class " << r.road_class << ", " << fmt(r.speed_m_per_s) << " m/s, G0 = " << fmt(r.g0())
    << " m^3, f0 = " << fmt(r.f0_hz) << " Hz, n0 = " << fmt(r.n0_per_m) << " 1/m, scale " << fmt(r.intensity_scale)
    << '\n';
  return s.str();
}

}  // namespace isd::cli
