// `isd derive NET [--port A B]` and `isd codegen NET -o DIR`: the symbolic side, no compilation.
#include "isd/app/commands.h"
#include "isd/app/common.h"

#include "isd/support/files.h"

#include "isd/codegen/emit_network.h"
#include "isd/codegen/standalone.h"
#include "isd/synth/derive.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/implicit.h"
#include "isd/realise/positive_real.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

namespace isd::cli {
namespace {

// GiNaC's own printer orders terms by hash, which changes from run to run; synth's does not.
std::string str(const GiNaC::ex& e) { return synth::canonical_string(e); }

/// A rational function written as (numerator polynomial in s)/(denominator polynomial in s).
std::string rational_in_s(const GiNaC::ex& h, const GiNaC::symbol& s) {
  const GiNaC::ex nd = h.normal().numer_denom();
  const GiNaC::ex n = GiNaC::collect(nd.op(0).expand(), s);
  const GiNaC::ex d = GiNaC::collect(nd.op(1).expand(), s);
  if (d.is_equal(GiNaC::ex(1))) return str(n);
  return "(" + str(n) + ")/(" + str(d) + ")";
}

/// Every parameter with its default and, for a design variable, its bounds: {NAME: {value, bounds}}.
nlohmann::ordered_json parameters_json(const synth::Network& net) {
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& p : net.params) {
    nlohmann::ordered_json e;
    e["value"] = p.value;
    if (p.lo) e["bounds"] = {*p.lo, *p.hi};
    params[p.name] = e;
  }
  return params;
}

/// The same as text: "parameters:" and a line "  NAME = VALUE  [LO, HI]" each.
void print_parameters(std::ostream& o, const synth::Network& net) {
  o << "parameters:\n";
  for (const auto& p : net.params) {
    o << "  " << p.name << " = " << fmt(p.value);
    if (p.lo) o << "  [" << fmt(*p.lo) << ", " << fmt(*p.hi) << "]";
    o << '\n';
  }
}

struct DeriveArgs {
  CommonOptions common;
  std::vector<std::string> port;
  bool numeric = false;
  std::string format;                       ///< --format (with --numeric): text, json, matlab, csv
  std::string transfer_functions = "auto";  ///< --transfer-functions: auto, symbolic, none
};

// Beyond this many states `auto` leaves the symbolic transfer functions out: their numerators and
// denominators are determinants of polynomial matrices whose expanded terms grow combinatorially
// with the network (the 14-state full car takes minutes, a 50-mass chain would never finish), while
// the equations themselves derive in seconds (docs/derivation.md, "Cost").
constexpr size_t kAutoTransferFunctionStates = 12;
// And beyond this many parameters: a stiffness summing 10⁴ of them makes every determinant's
// expansion a product of 10⁴-term sums (minutes), where the equations take a second.
constexpr size_t kAutoTransferFunctionParams = 100;

/// --set on the symbolic model: each named parameter is replaced by its value, an exact rational
/// (the shortest decimal that reads back as the double), in everything printed. The parameter list
/// shows the values set. Names are checked as for every subcommand.
GiNaC::exmap set_values(synth::Network& net, const std::vector<std::string>& sets) {
  std::vector<double> values;
  for (const auto& p : net.params) values.push_back(p.value);
  apply_sets(net, sets, values);
  GiNaC::exmap out;
  for (const auto& s : sets) {
    const std::string name = split_set(s).first;
    for (size_t i = 0; i < net.params.size(); ++i)
      if (net.params[i].name == name) {
        net.params[i].value = values[i];
        out[net.params[i].symbol] = exact_decimal(values[i]);
      }
  }
  return out;
}

void substitute(synth::DerivedModel& m, const GiNaC::exmap& values) {
  if (values.empty()) return;
  for (auto& e : m.rhs) e = e.subs(values);
  for (auto& e : m.outputs) e = e.subs(values);
  for (auto& e : m.transfer_functions) e = e.subs(values).normal();
  for (GiNaC::matrix* M : {&m.A, &m.B, &m.C, &m.D}) *M = GiNaC::ex_to<GiNaC::matrix>(M->subs(values));
  for (auto& c : m.conditions) c.expr = c.expr.subs(values);
  for (auto& b : m.implicit_blocks) {
    b.M = GiNaC::ex_to<GiNaC::matrix>(b.M.subs(values));
    for (auto& e : b.r) e = e.subs(values);
  }
}

// A one-port file without a road (`port A B`): there is no vehicle to derive, only its admittance.
int run_derive_port(const DeriveArgs& a, const std::string& path, const synth::Network& net,
                    const GiNaC::exmap& values) {
  const std::vector<std::string> port = a.port.empty() ? std::vector<std::string>{net.port_a, net.port_b} : a.port;
  const GiNaC::ex y = synth::admittance(net, port[0], port[1], net.s).subs(values).normal();
  const std::string text = realise::rational_string(y, net.s);
  if (a.common.json) {
    nlohmann::ordered_json j;
    j["network"] = net.name;
    j["file"] = path;
    j["one_port"] = true;
    j["parameters"] = parameters_json(net);
    // The contract's keys, empty: a one-port has no states or road of its own.
    j["states"] = nlohmann::ordered_json::array();
    j["equations"] = nlohmann::ordered_json::object();
    j["transfer_functions"] = nlohmann::ordered_json::object();
    j["admittance"] = text;
    j["port"] = port;
    std::cout << j.dump(2) << '\n';
    return kOk;
  }
  std::ostream& o = std::cout;
  o << "one-port " << net.name << "  (" << path << ")\n\n";
  print_parameters(o, net);
  o << "\nadmittance Y(s) = F/V between " << port[0] << " and " << port[1] << " (masses removed): " << text << '\n';
  return kOk;
}

int run_derive(const DeriveArgs& a) {
  note_ignored_road_options(a.common, "derive");
  if (!a.format.empty() && !a.numeric) throw UsageError("--format applies to 'derive --numeric' only");
  if (a.numeric) {
    if (!a.port.empty()) throw UsageError("--numeric prints the vehicle's A, B, C, D; it does not take --port");
    return run_derive_numeric(a.common, !a.format.empty() ? a.format : a.common.json ? "json" : "text");
  }
  const std::string path = resolve(a.common.network);
  synth::Network net = parse_filled(path, a.common.fills);
  const GiNaC::exmap values = set_values(net, a.common.sets);
  if (net.road_node.empty() && !net.port_a.empty()) return run_derive_port(a, path, net, values);
  if (a.transfer_functions != "auto" && a.transfer_functions != "symbolic" && a.transfer_functions != "none")
    throw UsageError("--transfer-functions must be auto, symbolic or none, not '" + a.transfer_functions + "'");
  // derive() is derive_linear() plus the symbolic transfer functions: they are asked for, or small.
  // Asked for, they are exact: the derivation inverts every inertance block symbolically then
  // (synth::DeriveOptions), where a large coupled block would otherwise take the M-form route.
  synth::DeriveOptions options;
  options.symbolic_inverse = a.transfer_functions == "symbolic";
  synth::DerivedModel m = synth::derive_linear(net, options);
  std::string tf_note;
  if (a.transfer_functions == "symbolic" ||
      (a.transfer_functions == "auto" && m.implicit_blocks.empty() && m.states.size() <= kAutoTransferFunctionStates &&
       m.params.size() <= kAutoTransferFunctionParams))
    synth::add_transfer_functions(m);
  else if (a.transfer_functions == "auto" && !m.implicit_blocks.empty())
    tf_note = "left out: M a = r is solved numerically for a coupled inertance block of " +
              std::to_string(m.implicit_blocks.front().nodes.size()) +
              " nodes (its symbolic inverse grows exponentially with the block); --transfer-functions symbolic "
              "forces the symbolic inverse and them, --numeric gives them at the parameter values";
  else if (a.transfer_functions == "auto")
    tf_note = "left out: " + std::to_string(m.states.size()) + " states, " + std::to_string(m.params.size()) +
              " parameters (auto derives them up to " + std::to_string(kAutoTransferFunctionStates) + " states and " +
              std::to_string(kAutoTransferFunctionParams) +
              " parameters: beyond, the symbolic determinants grow combinatorially); --transfer-functions "
              "symbolic forces them, --numeric gives them at the parameter values";
  else
    tf_note = "left out (--transfer-functions none)";
  substitute(m, values);
  std::optional<GiNaC::ex> y;
  std::vector<std::string> port = a.port;
  if (port.empty() && !net.port_a.empty()) port = {net.port_a, net.port_b};  // the file's own port
  if (!port.empty()) y = synth::admittance(net, port[0], port[1], m.s).subs(values).normal();

  if (a.common.json) {
    nlohmann::ordered_json j;
    j["network"] = m.name;
    j["file"] = path;
    j["parameters"] = parameters_json(net);
    j["states"] = m.state_names;
    if (m.several_inputs) {  // the ABI's u: three per road, then one per force (docs/network-format.md)
      std::vector<std::string> names;
      for (const auto& u : m.inputs) names.push_back(u.get_name());
      j["inputs"] = names;
      nlohmann::ordered_json roads = nlohmann::ordered_json::array(), forces = nlohmann::ordered_json::array();
      for (size_t i = 0; i < m.road_nodes.size(); ++i)
        roads.push_back({{"node", m.road_nodes[i]},
                         {"track", m.track_names[static_cast<size_t>(m.road_track[i])]},
                         {"delay", str(m.road_delay[i])}});
      for (size_t k = 0; k < m.force_names.size(); ++k)
        forces.push_back(
            {{"name", m.force_names[k]}, {"node", m.force_nodes[k]}, {"intensity", str(m.force_intensity[k])}});
      j["roads"] = roads;
      j["forces"] = forces;
    } else {
      j["inputs"] = {"q", "qd", "qdd"};
    }
    nlohmann::ordered_json eq = nlohmann::ordered_json::object();
    for (size_t i = 0; i < m.states.size(); ++i) eq[m.state_names[i]] = str(m.rhs[i]);
    j["equations"] = eq;
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (size_t i = 0; i < m.outputs.size(); ++i) out[m.output_names[i]] = str(m.outputs[i]);
    j["outputs"] = out;
    nlohmann::ordered_json tf = nlohmann::ordered_json::object();
    for (size_t i = 0; i < m.transfer_functions.size(); ++i)
      tf[m.output_names[i]] = rational_in_s(m.transfer_functions[i], m.s);
    j["transfer_functions"] = tf;
    if (!tf_note.empty()) j["transfer_functions_note"] = tf_note;
    if (y) {
      j["admittance"] = realise::rational_string(*y, m.s);
      j["port"] = port;
    } else {
      j["admittance"] = nullptr;
    }
    auto matrix = [](const GiNaC::matrix& M) {
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (unsigned r = 0; r < M.rows(); ++r) {
        nlohmann::ordered_json row = nlohmann::ordered_json::array();
        for (unsigned c = 0; c < M.cols(); ++c) row.push_back(str(M(r, c)));
        rows.push_back(row);
      }
      return rows;
    };
    j["linearization"] = {{"A", matrix(m.A)}, {"B", matrix(m.B)}, {"C", matrix(m.C)}, {"D", matrix(m.D)}};
    j["input_order"] = m.input_order;
    j["nonlinear"] = m.nonlinear;
    nlohmann::ordered_json conds = nlohmann::ordered_json::array();
    for (const auto& c : m.conditions) conds.push_back({{"nonzero", str(c.expr)}, {"reason", c.reason}});
    j["conditions"] = conds;
    if (!m.implicit_blocks.empty()) {
      nlohmann::ordered_json blocks = nlohmann::ordered_json::array();
      for (const auto& b : m.implicit_blocks) {
        std::vector<std::string> r;
        for (const auto& e : b.r) r.push_back(str(e));
        blocks.push_back(
            {{"nodes", b.nodes}, {"M", matrix(b.M)}, {"r", r}, {"inverse", matrix(b.inverse)}, {"det", str(b.det)}});
      }
      j["implicit_blocks"] = blocks;
    }
    std::cout << j.dump(2) << '\n';
    return kOk;
  }

  std::ostream& o = std::cout;
  o << "network " << m.name << "  (" << path << ")\n\n";
  print_parameters(o, net);
  o << "\nstates (" << m.states.size() << "): ";
  for (const auto& s : m.state_names) o << s << ' ';
  o << "\ninputs: q (road displacement), qd = dq/dt, qdd = d2q/dt2\n";
  if (m.several_inputs) {
    o << "all inputs:";
    for (const auto& u : m.inputs) o << ' ' << u.get_name();
    o << "\n";
    for (size_t i = 0; i < m.road_nodes.size(); ++i)
      o << "  road " << m.road_nodes[i] << ": track " << m.track_names[static_cast<size_t>(m.road_track[i])]
        << ", delay " << str(m.road_delay[i]) << " s\n";
    for (size_t k = 0; k < m.force_names.size(); ++k)
      o << "  force " << m.force_names[k] << " on " << m.force_nodes[k] << ", intensity " << str(m.force_intensity[k])
        << " N^2 s\n";
  }
  o << "\nequations of motion:\n";
  for (size_t i = 0; i < m.states.size(); ++i) o << "  d/dt " << m.state_names[i] << " = " << str(m.rhs[i]) << '\n';
  for (const auto& b : m.implicit_blocks) {
    o << "\nwhere M a = r for the accelerations a of the coupled inertance block";
    for (const auto& n : b.nodes) o << ' ' << n;
    o << " is solved numerically: " << str(b.inverse(0, 0)) << " … are the entries of M^-1, " << str(b.det)
      << " its determinant, with\n";
    for (unsigned r = 0; r < b.M.rows(); ++r)
      for (unsigned c = r; c < b.M.cols(); ++c)
        if (!b.M(r, c).is_zero()) o << "  M[" << b.nodes[r] << "," << b.nodes[c] << "] = " << str(b.M(r, c)) << '\n';
    for (size_t r = 0; r < b.r.size(); ++r) o << "  r[" << b.nodes[r] << "] = " << str(b.r[r]) << '\n';
  }
  o << "\noutputs:\n";
  for (size_t i = 0; i < m.outputs.size(); ++i) o << "  " << m.output_names[i] << " = " << str(m.outputs[i]) << '\n';
  o << "\ntransfer functions from road displacement Q(s) (linearised about zero deflection):\n";
  for (size_t i = 0; i < m.transfer_functions.size(); ++i)
    o << "  " << m.output_names[i] << "(s)/Q(s) = " << rational_in_s(m.transfer_functions[i], m.s) << '\n';
  if (!tf_note.empty()) o << "  (" << tf_note << ")\n";
  if (!m.conditions.empty()) {
    o << "\nthe model exists when:\n";
    for (const auto& c : m.conditions) o << "  " << str(c.expr) << " != 0   (else: " << c.reason << ")\n";
  }
  if (y)
    o << "\nadmittance Y(s) = F/V between " << port[0] << " and " << port[1] << ": "
      << realise::rational_string(*y, m.s) << '\n';
  return kOk;
}

struct CodegenArgs {
  std::string network;
  std::string out_dir;
  std::vector<std::string> fills;
};

int run_codegen(const CodegenArgs& a) {
  const std::string path = resolve(a.network);
  const codegen::EmittedCode code = codegen::emit_network(parse_filled(path, a.fills));
  // Everything a user needs to build it elsewhere: the model, the ABI header, a CMakeLists.txt,
  // written into DIR as one unit (support::write_files: all on disk before any is renamed into
  // place, so a full disk never leaves a new header beside an old source); DIR itself is never
  // replaced, so files of the user's beside them stay.
  std::string written;
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [rel, text] : codegen::standalone_files(code)) {
    const std::filesystem::path p = std::filesystem::path(a.out_dir) / rel;
    std::error_code ec;
    std::filesystem::create_directories(p.parent_path(), ec);
    if (ec) throw std::runtime_error("cannot create '" + p.parent_path().string() + "': " + ec.message());
    files.emplace_back(p.string(), text);
    written += (written.empty() ? "" : ", ") + p.string();
  }
  support::write_files(files);
  message("wrote " + written + " (model hash " + code.hash + ")");
  message("build it with `cmake -S " + a.out_dir + " -B " + a.out_dir + "/build && cmake --build " + a.out_dir +
          "/build`, or as a shared object: " + codegen::standalone_compile_command(code, a.out_dir));
  return kOk;
}

}  // namespace

Runner add_derive(CLI::App& app) {
  auto a = std::make_shared<DeriveArgs>();
  auto* sub =
      app.add_subcommand("derive", "the symbolic model: states, equations of motion, transfer functions, admittance");
  add_common_options(*sub, a->common);
  sub->add_option("--port", a->port,
                  "admittance Y(s) = F/V between nodes A and B (masses removed, other nodes free); default: the "
                  "file's 'port A B'")
      ->expected(2)
      ->type_name("A B");
  sub->add_flag("--numeric", a->numeric,
                "A, B, C, D, eigenvalues and transfer-function coefficients, poles and zeros as numbers at the "
                "values after --set");
  sub->add_option("--transfer-functions", a->transfer_functions,
                  "auto (default: symbolic up to " + std::to_string(kAutoTransferFunctionStates) + " states and " +
                      std::to_string(kAutoTransferFunctionParams) + " parameters, else left out), symbolic, none")
      ->type_name("MODE");
  sub->add_option("--format", a->format, "with --numeric: text (default), json (= --json), matlab (an ss model), csv")
      ->type_name("F");
  sub->footer(
      "Examples:\n  isd derive series_isd\n  isd derive series_isd --set b=300 --json\n"
      "  isd derive parts/series_strut.isd\n  isd derive passive --numeric --format matlab > passive.m");
  return [a] { return run_derive(*a); };
}

Runner add_codegen(CLI::App& app) {
  auto a = std::make_shared<CodegenArgs>();
  auto* sub = app.add_subcommand(
      "codegen", "write the specialised C++ for a network, with the model ABI header and a CMakeLists.txt to build it");
  sub->add_option("network", a->network, "network file (.isd) or shipped network name")->required();
  sub->add_option("-o,--out", a->out_dir, "output directory")->required()->type_name("DIR");
  sub->add_option("--fill", a->fills, "fill the network's slot SLOT with a one-port file or shipped part (repeatable)")
      ->type_name("SLOT=FILE");
  return [a] { return run_codegen(*a); };
}

}  // namespace isd::cli
