// `isd modes NET` and `isd derive NET --numeric`: the linearisation as numbers, at the parameter
// values after --set (docs/cli.md "Numeric linear analysis").
#include "isd/app/commands.h"
#include "isd/app/state_space.h"
#include "isd/app/common.h"

#include "isd/sim/modes.h"
#include "isd/synth/derive.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/implicit.h"

#include <cmath>
#include <complex>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace isd::cli {
namespace {

using nlohmann::ordered_json;

std::string full(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

ordered_json complex_json(std::complex<double> z) { return ordered_json::array({number(z.real()), number(z.imag())}); }

struct ModesArgs {
  CommonOptions common;
};

int run_modes(const ModesArgs& a) {
  note_ignored_road_options(a.common, "modes");
  const Loaded l = load_linear(a.common.network, a.common.sets, a.common.fills);
  const Model& model = l.net.model;
  const sim::ModesResult r = sim::modes(model, l.params);
  if (!r.ok()) {
    std::cerr << "isd: error: modes: " << r.message << '\n';
    return r.status == sim::ModesResult::Status::NotTrusted ? kFailure : kBadInput;
  }
  const auto states = model.state_names();
  if (model->is_nonlinear)
    message("the network is nonlinear: these are the modes of its linearisation about zero deflection");
  if (a.common.json) {
    ordered_json j;
    j["network"] = model.name();
    ordered_json shape_states = ordered_json::array();
    for (int k : r.shape_states) shape_states.push_back(states[static_cast<size_t>(k)]);
    j["shape_states"] = shape_states;
    ordered_json ms = ordered_json::array(), real = ordered_json::array();
    for (const auto& m : r.modes) {
      ordered_json e;
      if (m.oscillatory) {
        e["frequency_hz"] = number(m.frequency_hz);
        e["damping_ratio"] = number(m.damping_ratio);
      } else {
        e["time_constant_s"] = number(m.time_constant_s);
      }
      e["eigenvalue"] = complex_json(m.eigenvalue);
      e["error_bound"] = number(m.error_bound);
      e["repeated"] = m.repeated;
      ordered_json shape = ordered_json::object();
      for (size_t i = 0; i < r.shape_states.size(); ++i)
        shape[states[static_cast<size_t>(r.shape_states[i])]] = {
            {"magnitude", number(std::abs(m.shape[i]))}, {"phase_deg", number(std::arg(m.shape[i]) * 180 / M_PI)}};
      e["shape"] = shape;
      (m.oscillatory ? ms : real).push_back(e);
    }
    j["modes"] = ms;
    j["real_modes"] = real;
    print_json(j);
    return kOk;
  }
  std::ostream& o = std::cout;
  o << "modes of " << model.name() << " (linearisation; shapes over ";
  for (size_t i = 0; i < r.shape_states.size(); ++i)
    o << (i ? ", " : "") << states[static_cast<size_t>(r.shape_states[i])];
  o << ", largest component 1)\n";
  o << std::left << std::setw(14) << "frequency_Hz" << std::setw(14) << "damping_ratio"
    << "shape (magnitude∠phase°)\n";
  for (const auto& m : r.modes) {
    if (m.oscillatory)
      o << std::setw(14) << fmt(m.frequency_hz, 6) << std::setw(14) << fmt(m.damping_ratio, 6);
    else
      o << std::setw(14) << "real" << std::setw(14) << ("tau=" + fmt(m.time_constant_s, 4) + "s");
    for (size_t i = 0; i < m.shape.size(); ++i)
      o << (i ? "  " : "") << fmt(std::abs(m.shape[i]), 4) << "∠" << fmt(std::arg(m.shape[i]) * 180 / M_PI, 4);
    if (m.repeated) o << "  (repeated eigenvalue: one shape of its eigenspace)";
    o << '\n';
  }
  return kOk;
}

/// Numerator and denominator coefficients (descending powers of s, denominator monic) of a transfer
/// function with the parameters substituted exactly.
std::pair<std::vector<double>, std::vector<double>> coefficients(const GiNaC::ex& h, const GiNaC::symbol& s) {
  const GiNaC::ex nd = h.normal().numer_denom();
  const GiNaC::ex n = nd.op(0).expand(), d = nd.op(1).expand();
  const int dn = n.degree(s), dd = d.degree(s);
  const GiNaC::ex lead = d.coeff(s, dd);
  auto coeffs = [&](const GiNaC::ex& p, int deg) {
    std::vector<double> c;
    for (int k = deg; k >= 0; --k) c.push_back(synth::evaluate(p.coeff(s, k) / lead, {}));
    return c;
  };
  return {coeffs(n, std::max(dn, 0)), coeffs(d, dd)};
}

ordered_json matrix_json(const std::vector<double>& M, int rows, int cols) {
  ordered_json out = ordered_json::array();
  for (int r = 0; r < rows; ++r) {
    ordered_json row = ordered_json::array();
    for (int c = 0; c < cols; ++c) row.push_back(number(M[static_cast<size_t>(r * cols + c)]));
    out.push_back(row);
  }
  return out;
}

std::string matlab_matrix(const std::string& name, const std::vector<double>& M, int rows, int cols) {
  std::ostringstream o;
  o << name << " = [";
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) o << (c ? " " : "") << full(M[static_cast<size_t>(r * cols + c)]);
    o << (r + 1 < rows ? ";\n     " : "");
  }
  o << "];\n";
  return o.str();
}

}  // namespace

StateSpace state_space(const Loaded& l) {
  const Model& model = l.net.model;
  const Prepared prep = prepare(model, l.params);
  StateSpace ss;
  ss.n = model.n_states(), ss.ny = model.n_outputs(), ss.nu = isd_model_n_inputs(&model.raw());
  const auto size = [](int r, int c) { return static_cast<size_t>(r) * static_cast<size_t>(c); };
  ss.A.resize(size(ss.n, ss.n)), ss.B.resize(size(ss.n, ss.nu)), ss.C.resize(size(ss.ny, ss.n));
  ss.D.resize(size(ss.ny, ss.nu));
  model->linear(prep.p.data(), prep.cache.data(), ss.A.data(), ss.B.data(), ss.C.data(), ss.D.data());
  ss.states = model.state_names(), ss.outputs = model.output_names();
  ss.inputs = {"q", "qd", "qdd"};
  for (int i = 1; i < model->n_roads; ++i)
    for (const char* d : {"q_", "qd_", "qdd_"}) ss.inputs.push_back(d + std::string(model->road_nodes[i]));
  for (int i = 0; i < model->n_forces; ++i) ss.inputs.push_back("f_" + std::string(model->force_names[i]));
  return ss;
}

int run_derive_numeric(const CommonOptions& common, const std::string& format) {
  const Loaded l = load_linear(common.network, common.sets, common.fills);
  const Model& model = l.net.model;
  const StateSpace ss = state_space(l);
  const int n = ss.n, ny = ss.ny, nu = ss.nu;
  const std::vector<double>&A = ss.A, &B = ss.B, &C = ss.C, &D = ss.D;
  const std::vector<std::string>&states = ss.states, &outputs = ss.outputs, &inputs = ss.inputs;

  if (format == "matlab") {
    std::ostream& o = std::cout;
    o << "% isd derive " << model.name() << " --numeric --format matlab: x' = A x + B u, y = C x + D u\n";
    o << "% states: ";
    for (const auto& s : states) o << s << ' ';
    o << "\n% inputs: ";
    for (const auto& s : inputs) o << s << ' ';
    o << "(q: road displacement, m; qd = dq/dt, qdd = d2q/dt2; f_: forces, N)\n% outputs: ";
    for (const auto& s : outputs) o << s << ' ';
    o << '\n'
      << matlab_matrix("A", A, n, n) << matlab_matrix("B", B, n, nu) << matlab_matrix("C", C, ny, n)
      << matlab_matrix("D", D, ny, nu);
    o << "sys = ss(A, B, C, D, 'StateName', {";
    for (size_t i = 0; i < states.size(); ++i) o << (i ? ", " : "") << "'" << states[i] << "'";
    o << "}, 'InputName', {";
    for (size_t i = 0; i < inputs.size(); ++i) o << (i ? ", " : "") << "'" << inputs[i] << "'";
    o << "}, 'OutputName', {";
    for (size_t i = 0; i < outputs.size(); ++i) o << (i ? ", " : "") << "'" << outputs[i] << "'";
    o << "});\n";
    return kOk;
  }
  if (format == "csv") {
    // Long format, one entry a row: loads into pandas/MATLAB tables and back into matrices by name.
    std::ostream& o = std::cout;
    o << "matrix,row,column,row_name,column_name,value\n";
    auto rows = [&](const char* name, const std::vector<double>& M, const std::vector<std::string>& rn,
                    const std::vector<std::string>& cn) {
      for (size_t r = 0; r < rn.size(); ++r)
        for (size_t c = 0; c < cn.size(); ++c)
          o << name << ',' << r << ',' << c << ',' << rn[r] << ',' << cn[c] << ',' << full(M[r * cn.size() + c])
            << '\n';
    };
    rows("A", A, states, states);
    rows("B", B, states, inputs);
    rows("C", C, outputs, states);
    rows("D", D, outputs, inputs);
    return kOk;
  }
  if (format != "json" && format != "text")
    throw UsageError("--format must be json, matlab or csv, got '" + format + "'");

  // Transfer functions of the linearisation with the parameter values substituted exactly, before
  // the determinants: those are then of polynomials in s alone (the symbolic ones of derive() take
  // minutes for the half and full car). The same exact rational functions, so the same numbers.
  synth::DerivedModel m = synth::derive_linear(l.net.network);
  GiNaC::exmap values;
  for (size_t i = 0; i < l.net.network.params.size(); ++i)
    values[l.net.network.params[i].symbol] = exact_decimal(l.params[i]);
  values = synth::implicit_values(m, values);  // M-form stand-ins, exact for exact values
  for (GiNaC::matrix* M : {&m.A, &m.B, &m.C, &m.D})
    for (unsigned r = 0; r < M->rows(); ++r)
      for (unsigned c = 0; c < M->cols(); ++c) (*M)(r, c) = (*M)(r, c).subs(values).normal();
  synth::add_transfer_functions(m);
  const std::vector<std::complex<double>> eig = sim::eigenvalues(A, n);

  ordered_json j;
  j["network"] = model.name();
  j["states"] = states;
  j["inputs"] = inputs;
  j["outputs"] = outputs;
  ordered_json params = ordered_json::object();
  for (size_t i = 0; i < l.params.size(); ++i) params[l.net.network.params[i].name] = l.params[i];
  j["parameters"] = params;
  j["A"] = matrix_json(A, n, n);
  j["B"] = matrix_json(B, n, nu);
  j["C"] = matrix_json(C, ny, n);
  j["D"] = matrix_json(D, ny, nu);
  ordered_json ev = ordered_json::array();
  for (const auto& e : eig) ev.push_back(complex_json(e));
  j["eigenvalues"] = ev;
  ordered_json tfs = ordered_json::object();
  for (size_t k = 0; k < m.transfer_functions.size(); ++k) {
    const auto [num, den] = coefficients(m.transfer_functions[k].subs(values), m.s);
    ordered_json t;
    t["numerator"] = num;
    t["denominator"] = den;
    ordered_json z = ordered_json::array(), p = ordered_json::array();
    for (const auto& r : sim::polynomial_roots(num)) z.push_back(complex_json(r));
    for (const auto& r : sim::polynomial_roots(den)) p.push_back(complex_json(r));
    t["zeros"] = z;
    t["poles"] = p;
    tfs[m.output_names[k]] = t;
  }
  j["transfer_functions"] = tfs;
  if (format == "json") {
    print_json(j);
    return kOk;
  }
  std::ostream& o = std::cout;
  o << "network " << model.name() << ": x' = A x + B u, y = C x + D u at the values after --set\n";
  auto print_matrix = [&](const char* name, const std::vector<double>& M, int rows, int cols) {
    o << '\n' << name << " (" << rows << "x" << cols << "):\n";
    for (int r = 0; r < rows; ++r) {
      o << " ";
      for (int c = 0; c < cols; ++c) o << ' ' << std::setw(13) << fmt(M[static_cast<size_t>(r * cols + c)], 6);
      o << '\n';
    }
  };
  o << "states: ";
  for (const auto& s : states) o << s << ' ';
  o << "\ninputs: ";
  for (const auto& s : inputs) o << s << ' ';
  o << "\noutputs: ";
  for (const auto& s : outputs) o << s << ' ';
  o << '\n';
  print_matrix("A", A, n, n);
  print_matrix("B", B, n, nu);
  print_matrix("C", C, ny, n);
  print_matrix("D", D, ny, nu);
  o << "\neigenvalues of A:";
  for (const auto& e : eig)
    o << "  " << fmt(e.real(), 6) << (e.imag() < 0 ? "-" : "+") << fmt(std::abs(e.imag()), 6) << "j";
  o << "\n\ntransfer functions from Q(s), descending powers of s (denominator monic):\n";
  for (const auto& [name, t] : tfs.items()) {
    o << "  " << name << ": num " << t["numerator"].dump() << "  den " << t["denominator"].dump() << '\n';
  }
  return kOk;
}

Runner add_modes(CLI::App& app) {
  auto a = std::make_shared<ModesArgs>();
  auto* sub = app.add_subcommand("modes", "natural frequencies, damping ratios and mode shapes of the linearisation");
  add_common_options(*sub, a->common);
  sub->footer(
      "Examples:\n  isd modes series_isd\n  isd modes passive --set k1=20000 --json\n"
      "A mode whose eigenvalue the arithmetic cannot resolve (a defective linearisation) is refused, exit 1.");
  return [a] { return run_modes(*a); };
}

}  // namespace isd::cli
