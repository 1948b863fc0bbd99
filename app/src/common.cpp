#include "isd/app/common.h"
#include "isd/support/nearest.h"

#include "isd/app/distributed.h"

#include "isd/generated/registry.h"
#include "isd/synth/parse_admittance.h"
#include "isd/support/files.h"
#include "isd/synth/compose.h"
#include "isd/realise/positive_real.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>

namespace isd::cli {

void add_common_options(CLI::App& sub, CommonOptions& o, bool with_network) {
  if (with_network)
    sub.add_option("network", o.network,
                   std::string("network file (.isd) or the name of a shipped network in networks/ (built in: ") +
                       isd_generated_names() + ")")
        ->required();
  sub.add_option("--set", o.sets, "override a parameter, NAME=VALUE (repeatable)")->type_name("NAME=VALUE");
  sub.add_option("--road", o.road_class, "road class A..H (default C)")->type_name("CLASS");
  sub.add_option("--speed", o.speed, "vehicle speed in m/s (default 20)")->type_name("V");
  sub.add_option("--g0", o.g0, "road roughness Gq(n0) in m^3, overrides the class value")->type_name("G");
  sub.add_option("--f0", o.f0, "road filter lower cut-off in Hz (default 0.01; 0: white road velocity)")
      ->type_name("HZ");
  sub.add_option("--intensity-scale", o.intensity_scale, "road intensity scale s (default 1)")->type_name("S");
  sub.add_option("--kappa", o.kappa,
                 "white-velocity road of the H2 literature: f0 = 0 and s*G0*n0^2 = K in m^3/cycle "
                 "(not with --road, --g0, --intensity-scale or a non-zero --f0)")
      ->type_name("K");
  sub.add_option("--fill", o.fills,
                 "fill the network's slot SLOT with a one-port: a file with 'port A B' or a shipped part in parts/ "
                 "(series_strut, parallel_strut, maxwell_mount); its parameters become SLOT.NAME (repeatable)")
      ->type_name("SLOT=FILE");
  sub.add_option(
         "--input", o.inputs,
         "add an input as if written in the file: \"NAME NODE QUANTITY KIND [KEY = EXPR]...\" (docs/inputs.md); "
         "one on a node a 'road' drives replaces that road (repeatable)")
      ->type_name("\"STATEMENT\"");
  sub.add_flag("--json", o.json, "machine-readable result on stdout (messages go to stderr)");
}

void note_ignored_road_options(const CommonOptions& o, const std::string& subcommand) {
  if (o.road_class || o.speed || o.g0 || o.f0 || o.intensity_scale || o.kappa)
    message("note: " + subcommand + " does not depend on the road; the road options given change nothing");
}

std::vector<std::pair<std::string, std::string>> fill_pairs(const std::vector<std::string>& fills) {
  std::vector<std::pair<std::string, std::string>> out;
  try {
    for (const auto& f : fills) out.push_back(synth::parse_fill_option(f));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return out;
}

void reject_fills(const CommonOptions& o, const std::string& subcommand) {
  if (!o.fills.empty())
    throw UsageError("--fill " + o.fills.front() + ": 'isd " + subcommand +
                     "' runs the paper's shipped networks, which have no slots");
}

synth::Network parse_filled(const std::string& path, const std::vector<std::string>& fills) {
  synth::Network net = synth::parse_network_file(path);
  try {
    synth::fill_slots(net, fill_pairs(fills));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  note_input(net);
  return net;
}

CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string why =
            "seed must be an integer from 0 to " + std::to_string(kMaxSeed) + ", got '" + text + "'";
        if (text.empty() || text.size() > 10 || text.find_first_not_of("0123456789") != std::string::npos) return why;
        if (std::stoull(text) > kMaxSeed) return why;
        return {};
      },
      "0.." + std::to_string(kMaxSeed), "SEED");
}

namespace {

CLI::Validator whole_number_validator(const std::string& option, unsigned long long max, const std::string& hint) {
  return CLI::Validator(
      [option, max, hint](std::string& text) -> std::string {
        const std::string why = option + " must be a whole number from 1 to " + std::to_string(max) + ", got '" + text +
                                "'" + (hint.empty() ? "" : " (" + hint + ")");
        if (text.empty() || text.size() > 12 || text.find_first_not_of("0123456789") != std::string::npos) return why;
        const unsigned long long v = std::stoull(text);
        if (v < 1 || v > max) return why;
        return {};
      },
      "1.." + std::to_string(max), "N");
}

}  // namespace

void add_ga_size_options(CLI::App& sub, std::optional<unsigned>& population, std::optional<unsigned>& generations,
                         const std::string& population_help, const std::string& generations_help) {
  sub.add_option("--population", population, population_help)
      ->type_name("N")
      ->check(whole_number_validator("--population", kMaxPopulation,
                                     "for a wider search give more --generations or --starts"));
  sub.add_option("--generations", generations, generations_help)
      ->type_name("N")
      ->check(whole_number_validator("--generations", kMaxGenerations, ""));
}

sim::RoadSpec road_from(const CommonOptions& o) {
  sim::RoadSpec road;
  try {
    if (o.road_class) {
      if (o.road_class->size() != 1)
        throw std::invalid_argument("road class must be one letter A..H, got '" + *o.road_class + "'");
      road.road_class = static_cast<char>(std::toupper(static_cast<unsigned char>((*o.road_class)[0])));
      sim::road_class_g0(road.road_class);  // validates
    }
    if (o.speed) road.speed_m_per_s = *o.speed;
    if (o.g0) road.g0_m3 = *o.g0;
    if (o.f0) road.f0_hz = *o.f0;
    if (o.intensity_scale) road.intensity_scale = *o.intensity_scale;
    if (o.kappa) {
      // κ fixes the road's whole intensity; another intensity option beside it would be ambiguous.
      if (o.road_class || o.g0 || o.intensity_scale || (o.f0 && *o.f0 != 0.0))
        throw std::invalid_argument(
            "--kappa sets the whole white-velocity road (f0 = 0, s*G0*n0^2 = K): do not combine it with "
            "--road, --g0, --intensity-scale or a non-zero --f0");
      if (!(std::isfinite(*o.kappa) && *o.kappa > 0))
        throw std::invalid_argument("--kappa must be positive and finite (m^3/cycle), got " + std::to_string(*o.kappa));
      road.f0_hz = 0.0;
      road.intensity_scale = 1.0;
      road.g0_m3 = *o.kappa / (road.n0_per_m * road.n0_per_m);  // so that s*G0*n0^2 = K exactly
    }
    road.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return road;
}

namespace {

double parse_number(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw UsageError(what + ": '" + text + "' is not a finite number");
  // ERANGE also flags subnormal results (1e-308), which are finite and exact enough; only a
  // non-zero number that underflows all the way to 0 is out of range.
  if (errno == ERANGE && v == 0) throw UsageError(what + ": '" + text + "' is too small for a double (it would be 0)");
  return v;
}

// The parameter an element's coefficient is, when the coefficient is a bare parameter symbol.
const synth::Param* bare_param(const synth::Network& n, const synth::Element& e) {
  if (!e.coefficient || !GiNaC::is_a<GiNaC::symbol>(*e.coefficient)) return nullptr;
  const auto& sym = GiNaC::ex_to<GiNaC::symbol>(*e.coefficient);
  for (const auto& p : n.params)
    if (p.symbol.is_equal(sym)) return &p;
  return nullptr;
}

}  // namespace

std::vector<std::string> param_names(const synth::Network& n) {
  std::vector<std::string> names;
  for (const auto& p : n.params) names.push_back(p.name);
  return names;
}

void no_such_parameter(const std::string& option, const std::string& network, const std::string& name,
                       const std::vector<std::string>& params) {
  throw UsageError(option + ": network '" + network + "' has no parameter '" + name + "'" +
                   support::suggestion(name, params, 40));
}

void apply_sets(const codegen::LoadedNetwork& net, const std::vector<std::string>& sets, std::vector<double>& params) {
  apply_sets(net.network, sets, params);
}

std::pair<std::string, std::string> split_set(const std::string& s) {
  const auto trim = [](const std::string& t) {
    const auto a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  const auto eq = s.find('=');
  std::pair<std::string, std::string> out;
  if (eq != std::string::npos) out = {trim(s.substr(0, eq)), trim(s.substr(eq + 1))};
  if (out.first.empty() || out.second.empty()) throw UsageError("--set expects NAME=VALUE, got '" + s + "'");
  return out;
}

void apply_sets(const synth::Network& n, const std::vector<std::string>& sets, std::vector<double>& params) {
  for (const auto& s : sets) {
    const auto [name, value] = split_set(s);
    int index = -1;
    for (size_t i = 0; i < n.params.size(); ++i)
      if (n.params[i].name == name) index = static_cast<int>(i);
    if (index < 0) no_such_parameter("--set " + s, n.name, name, param_names(n));
    params[static_cast<size_t>(index)] = parse_number(value, "--set " + name);
  }
  // Physical sanity: masses positive, bare element coefficients non-negative.
  for (const auto& e : n.elements) {
    const synth::Param* p = bare_param(n, e);
    if (p == nullptr) continue;
    const double v = params[static_cast<size_t>(p - n.params.data())];
    if (e.kind == synth::ElementKind::Mass && !(v > 0))
      throw UsageError("unphysical value: " + p->name + " = " + fmt(v) + " is the mass of '" + e.name +
                       "' and must be positive");
    if (e.kind != synth::ElementKind::Mass && v < 0)
      throw UsageError("unphysical value: " + p->name + " = " + fmt(v) + " is the coefficient of " +
                       (e.kind == synth::ElementKind::Spring   ? "spring"
                        : e.kind == synth::ElementKind::Damper ? "damper"
                                                               : "inerter") +
                       " '" + e.name + "' and must not be negative");
  }
  for (size_t i = 0; i < n.params.size(); ++i) {
    const auto& p = n.params[i];
    if (p.lo && p.hi && (params[i] < *p.lo || params[i] > *p.hi))
      warning(p.name + " = " + fmt(params[i]) + " is outside its optimisation bounds [" + fmt(*p.lo) + ", " +
              fmt(*p.hi) + "] (allowed for analysis; bounds bind the optimiser)");
  }
}

sim::RmsMethod rms_method(const std::string& name) {
  try {
    return sim::parse_rms_method(name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

std::string resolve(const std::string& network) {
  try {
    return codegen::resolve_network(network);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

namespace {

/// Admittance elements need not be positive real (docs/network-format.md), but a user should know
/// when one is not: no network of springs, dampers and inerters has that admittance.
void warn_unless_positive_real(const synth::Network& net, const std::vector<double>& params) {
  GiNaC::exmap values;
  for (size_t i = 0; i < net.params.size() && i < params.size(); ++i)
    if (std::isfinite(params[i])) values[net.params[i].symbol] = exact_decimal(params[i]);
  for (const synth::Element& e : net.elements) {
    if (e.kind != synth::ElementKind::Admittance) continue;
    try {
      const realise::PositiveRealReport r = realise::check_positive_real(e.law.subs(values).normal(), net.s);
      if (!r.positive_real)
        warning("admittance '" + e.name + "' is not positive real at these parameter values (" +
                (r.reasons.empty() ? std::string("see isd pr-check") : r.reasons.front()) +
                "): no passive network of springs, dampers and inerters has it; it is analysed as given");
    } catch (const std::exception&) {
      // Not a rational function with rational coefficients at these values: nothing to decide.
    }
  }
}

}  // namespace

namespace {

Loaded load_with(const std::string& network, const std::vector<std::string>& sets,
                 const std::vector<std::string>& fills, const std::vector<std::string>& inputs, bool interpret) {
  Loaded out;
  codegen::LoadOptions lo;
  lo.interpret = interpret;
  lo.fills = fill_pairs(fills);
  lo.inputs = inputs;
  lo.want_derived = false;  // a network loaded before is not derived again (the emission cache)
  lo.on_compile = [](const codegen::CompileEvent& e) {
    message("compiled network '" + e.model + "' with " + e.compiler + " in " + fmt(e.seconds, 3) + " s (" +
            (e.object.empty() ? std::string("not cached") : "cached as " + e.object) + ")");
  };
  lo.on_compile_start = [](const std::string& model) {
    message("compiling network '" + model + "' (its first run: the compiled model is cached for the next)…");
  };
  out.net = codegen::load_network(resolve(network), lo);
  out.params.clear();
  for (const auto& p : out.net.network.params) out.params.push_back(p.value);
  apply_sets(out.net, sets, out.params);
  warn_unless_positive_real(out.net.network, out.params);
  note_input(out.net.network, out.net.model->source_hash ? out.net.model->source_hash : "");
  return out;
}

}  // namespace

Loaded load(const CommonOptions& o) { return load(o.network, o.sets, o.fills, o.inputs); }
Loaded load(const std::string& network, const std::vector<std::string>& sets, const std::vector<std::string>& fills,
            const std::vector<std::string>& inputs) {
  return load_with(network, sets, fills, inputs, false);
}
Loaded load_linear(const CommonOptions& o) { return load_linear(o.network, o.sets, o.fills, o.inputs); }
Loaded load_linear(const std::string& network, const std::vector<std::string>& sets,
                   const std::vector<std::string>& fills, const std::vector<std::string>& inputs) {
  return load_with(network, sets, fills, inputs, true);
}

GiNaC::ex exact_decimal(double v) {
  char buf[64];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    // strtod, not stod: stod throws out_of_range for subnormal values, which --set accepts.
    if (std::strtod(buf, nullptr) == v) break;
  }
  return synth::parse_admittance(buf, {}, GiNaC::symbol("s"));
}

void message(const std::string& text) { std::cerr << "isd: " << text << '\n'; }
void warning(const std::string& text) { std::cerr << "isd: warning: " << text << '\n'; }

SimulationProgress::SimulationProgress(const std::string& network, double simulated_seconds)
    : what_("simulating '" + network + "', " + fmt(simulated_seconds) + " s"), scope_([this](double fraction) {
        if (throttle_.due()) message(what_ + ": " + std::to_string(static_cast<int>(100 * fraction)) + " %");
      }) {}

SimulationProgress::~SimulationProgress() {
  if (throttle_.due(true)) message(what_ + ": done in " + fmt(throttle_.seconds(), 3) + " s");
}

void print_json(const nlohmann::ordered_json& j) { std::cout << j.dump(2) << '\n'; }

nlohmann::ordered_json number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::string fmt(double v, int significant) {
  std::ostringstream s;
  s.precision(significant);
  s << v;
  return s.str();
}

void write_file_atomic(const std::string& path, const std::string& text) { support::write_file(path, text); }

}  // namespace isd::cli

namespace isd::cli {
double number_option(const std::string& text, const std::string& what) { return parse_number(text, what); }
}  // namespace isd::cli
