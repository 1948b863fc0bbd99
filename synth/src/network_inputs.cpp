// synth/src/network_inputs.cpp — the `input` statement and its shorthands (docs/inputs.md):
// `input NAME NODE QUANTITY KIND [FILE|OTHER] [KEY = EXPR]…`, read after the file's second pass
// (its keys name parameters), and from the command line (`--input`, add_inputs()).
#include "isd/synth/inputs.h"
#include "isd/support/files.h"

#include "bodies.h"
#include "isd/support/nearest.h"
#include "network_reader.h"

#include "isd/support/enum_names.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

namespace isd::synth {

using GiNaC::ex;

constexpr support::EnumName<InputQuantity> kQuantityNames[] = {{InputQuantity::Disp, "disp"},
                                                               {InputQuantity::Vel, "vel"},
                                                               {InputQuantity::Acc, "acc"},
                                                               {InputQuantity::Force, "force"}};
constexpr support::EnumName<SignalKind> kSignalKindNames[] = {
    {SignalKind::Road, "road"},   {SignalKind::White, "white"},       {SignalKind::Step, "step"},
    {SignalKind::Bump, "bump"},   {SignalKind::Harmonic, "harmonic"}, {SignalKind::Chirp, "chirp"},
    {SignalKind::Table, "table"}, {SignalKind::Same, "same"}};

const char* input_quantity_name(InputQuantity q) { return support::name_of(kQuantityNames, q, "disp"); }

const char* signal_kind_name(SignalKind k) { return support::name_of(kSignalKindNames, k, "white"); }

bool Network::has_signal_inputs() const {
  return std::any_of(inputs.begin(), inputs.end(), [](const Input& i) { return !i.shorthand; });
}

const Input* Network::find_input(const std::string& n) const {
  for (const Input& i : inputs)
    if (i.name == n) return &i;
  return nullptr;
}

std::vector<std::string> Network::stochastic_signals() const {
  std::vector<std::string> out;
  for (const Input& in : inputs) {
    if (!in.stochastic) continue;
    const Input* root = &in;
    for (size_t hops = 0; !root->same.empty() && hops < inputs.size(); ++hops) {
      const Input* next = find_input(root->same);
      if (next == nullptr) break;
      root = next;
    }
    const std::string name =
        root->kind == SignalKind::Road && root->slot < roads.size() ? roads[root->slot].track : root->name;
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return out;
}

namespace {

constexpr const char* kUsage = "input NAME NODE QUANTITY KIND [KEY = EXPR]...";

struct KindInfo {
  const char* name;
  SignalKind kind;
  std::vector<std::string> required, optional;
};

const std::vector<KindInfo>& kinds() {
  static const std::vector<KindInfo> k = {
      {"white", SignalKind::White, {"intensity"}, {"filter"}},
      {"step", SignalKind::Step, {"amplitude"}, {"at"}},
      {"bump", SignalKind::Bump, {"height", "duration"}, {"at"}},
      {"harmonic", SignalKind::Harmonic, {"amplitude", "frequency"}, {"phase"}},
      {"chirp", SignalKind::Chirp, {"amplitude", "from", "to", "duration"}, {}},
      {"table", SignalKind::Table, {}, {"column"}},
      {"same", SignalKind::Same, {}, {"delay"}},
  };
  return k;
}

/// " (did you mean 'X'?)" for the nearest candidate within two edits, else "".
std::string suggest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string best = support::nearest_name(word, candidates, 2);
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

std::string show(double d) {
  std::ostringstream o;
  o << d;
  return o.str();
}

std::string trim(const std::string& t) {
  const size_t a = t.find_first_not_of(" \t\r\f\v"), b = t.find_last_not_of(" \t\r\f\v");
  return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
}

/// The parameters' symbols by name, with `speed` (the vehicle speed).
std::map<std::string, GiNaC::symbol> symbol_table(const Network& net) {
  std::map<std::string, GiNaC::symbol> t;
  for (const Param& p : net.params) t.emplace(p.name, p.symbol);
  t.emplace("speed", net.speed);
  return t;
}

GiNaC::exmap values(const Network& net, const std::vector<double>& p, double speed) {
  GiNaC::exmap m;
  for (size_t i = 0; i < net.params.size() && i < p.size(); ++i) m[net.params[i].symbol] = GiNaC::numeric(p[i]);
  m[net.speed] = GiNaC::numeric(speed);
  return m;
}

std::vector<double> defaults_of(const Network& net) {
  std::vector<double> p;
  for (const Param& q : net.params) p.push_back(q.value);
  return p;
}

bool has_mass(const Network& net, const std::string& node) {
  if (net.find_point(node)) return true;
  return std::any_of(net.elements.begin(), net.elements.end(),
                     [&](const Element& e) { return e.kind == ElementKind::Mass && e.a == node; });
}

/// The samples of a CSV table: a header, first column `t` (s) or `x` (m), then rows of numbers.
void read_table(Input& in, const std::string& path, const SourceLoc& at) {
  std::string text;
  try {
    text = support::read_input_file(path);
  } catch (const std::exception& e) {
    throw Error(at, "cannot read the table of input '" + in.name + "': " + e.what());
  }
  std::istringstream lines(text);
  std::string line;
  std::vector<std::string> header;
  size_t col = 1;
  int row = 0;
  const auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream s(l);
    while (std::getline(s, cell, ',')) out.push_back(trim(cell));
    if (!l.empty() && l.back() == ',') out.emplace_back();
    return out;
  };
  const std::string where = "table '" + in.table_file + "'";
  while (std::getline(lines, line)) {
    ++row;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> cells = split(t);
    if (header.empty()) {
      header = cells;
      if (header[0] != "t" && header[0] != "x")
        throw Error(at,
                    where + ": the first column must be 't' (time, s) or 'x' (distance, m), found '" + header[0] + "'");
      in.in_distance = header[0] == "x";
      if (header.size() < 2) throw Error(at, where + " has no column of values (a header 't,NAME' or 'x,NAME')");
      if (!in.table_column.empty()) {
        const auto it = std::find(header.begin() + 1, header.end(), in.table_column);
        if (it == header.end())
          throw Error(at, where + " has no column '" + in.table_column + "'" +
                              suggest(in.table_column, {header.begin() + 1, header.end()}));
        col = static_cast<size_t>(it - header.begin());
      } else {
        in.table_column = header[1];
      }
      continue;
    }
    if (cells.size() != header.size())
      throw Error(at, where + ", line " + std::to_string(row) + ": " + std::to_string(cells.size()) + " values for " +
                          std::to_string(header.size()) + " columns");
    double xy[2];
    for (int k = 0; k < 2; ++k) {
      const std::string& c = cells[k == 0 ? 0 : col];
      char* end = nullptr;
      xy[k] = std::strtod(c.c_str(), &end);
      if (c.empty() || *end != '\0' || !std::isfinite(xy[k]))
        throw Error(at, where + ", line " + std::to_string(row) + ": '" + c + "' is not a finite number");
    }
    if (!in.table_x.empty() && !(xy[0] > in.table_x.back()))
      throw Error(at, where + ", line " + std::to_string(row) + ": " + header[0] + " = " + show(xy[0]) +
                          " does not increase (the previous row has " + show(in.table_x.back()) +
                          "): the first column must be strictly increasing");
    in.table_x.push_back(xy[0]);
    in.table_y.push_back(xy[1]);
  }
  if (header.empty()) throw Error(at, where + " is empty (expected a header 't,NAME' or 'x,NAME' and rows)");
  if (in.table_x.size() < 2) throw Error(at, where + " has fewer than two rows: nothing to interpolate");
}

/// Routh–Hurwitz: every root of the polynomial (ascending coefficients, leading one non-zero) in Re s < 0.
bool hurwitz(const std::vector<double>& asc) {
  const size_t n = asc.size() - 1;
  if (n == 0) return true;
  std::vector<double> a(asc.rbegin(), asc.rend());  // descending
  if (a[0] < 0)
    for (double& c : a) c = -c;
  for (double c : a)
    if (!(c > 0)) return false;
  std::vector<double> r0, r1;
  for (size_t i = 0; i <= n; i += 2) r0.push_back(a[i]);
  for (size_t i = 1; i <= n; i += 2) r1.push_back(a[i]);
  for (size_t k = 1; k <= n; ++k) {
    if (!(r1.front() > 0)) return false;
    std::vector<double> r2;
    for (size_t j = 0; j + 1 < r0.size(); ++j) {
      const double b = j + 1 < r1.size() ? r1[j + 1] : 0.0;
      r2.push_back((r1[0] * r0[j + 1] - r0[0] * b) / r1[0]);
    }
    r0 = r1;
    r1 = r2;
    if (r1.empty()) break;
  }
  return true;
}

}  // namespace

double input_key(const Network& net, const Input& in, const std::string& key, const std::vector<double>& p,
                 double speed, double fallback) {
  const auto it = in.keys.find(key);
  if (it == in.keys.end()) return fallback;
  const auto loc = in.key_locs.find(key);
  const SourceLoc at = loc == in.key_locs.end() ? in.loc : loc->second;
  GiNaC::ex v;
  try {
    v = it->second.subs(values(net, p, speed), GiNaC::subs_options::no_pattern).evalf();
  } catch (const std::exception& e) {
    throw Error(at, "cannot evaluate '" + key + "' of input '" + in.name + "': " + e.what());
  }
  if (!GiNaC::is_a<GiNaC::numeric>(v) || !GiNaC::ex_to<GiNaC::numeric>(v).is_real())
    throw Error(at, "'" + key + "' of input '" + in.name + "' is not a real number");
  const double d = GiNaC::ex_to<GiNaC::numeric>(v).to_double();
  if (!std::isfinite(d)) throw Error(at, "'" + key + "' of input '" + in.name + "' is not finite");
  return d;
}

void input_filter(const Network& net, const Input& in, const std::vector<double>& p, std::vector<double>& num,
                  std::vector<double>& den) {
  num = {1.0};
  den = {1.0};
  const auto it = in.keys.find("filter");
  if (it == in.keys.end()) return;
  detail::rational_filter(it->second, net.s, values(net, p, 20.0), in.key_locs.at("filter"),
                          "the filter of input '" + in.name + "'",
                          "white noise through it would have infinite variance; the filter must be proper",
                          "a shaping filter must be stable", num, den);
}

namespace detail {

void rational_filter(const GiNaC::ex& h, const GiNaC::symbol& s, const GiNaC::exmap& at_values, const SourceLoc& at,
                     const std::string& what, const std::string& improper_note, const std::string& unstable_note,
                     std::vector<double>& num, std::vector<double>& den) {
  ex nd;
  try {
    nd = h.subs(at_values, GiNaC::subs_options::no_pattern).normal().numer_denom();
  } catch (const std::exception&) {
    throw Error(at, what + " has a denominator that is identically zero");
  }
  const ex n = nd.op(0).expand(), d = nd.op(1).expand();
  if (!n.is_polynomial(s) || !d.is_polynomial(s)) throw Error(at, what + " is not rational in s");
  const int dn = n.degree(s), dd = d.degree(s);
  if (n.is_zero()) throw Error(at, what + " is identically zero");
  if (dn > dd)
    throw Error(at, what + " is improper: the numerator has degree " + std::to_string(dn) + " in s, the denominator " +
                        std::to_string(dd) + " (" + improper_note + ")");
  const auto coeffs = [&](const ex& e, int deg) {
    std::vector<double> c(static_cast<size_t>(deg) + 1);
    for (int i = 0; i <= deg; ++i) {
      const ex v = e.coeff(s, i).evalf();
      if (!GiNaC::is_a<GiNaC::numeric>(v) || !GiNaC::ex_to<GiNaC::numeric>(v).is_real())
        throw Error(at, what + " has a coefficient that is not a real number at these parameters");
      c[static_cast<size_t>(i)] = GiNaC::ex_to<GiNaC::numeric>(v).to_double();
    }
    return c;
  };
  num = coeffs(n, dn);
  den = coeffs(d, dd);
  const double lead = den.back();
  if (!(std::fabs(lead) > 0)) throw Error(at, what + " has a zero leading coefficient");
  for (double& c : num) c /= lead;
  for (double& c : den) c /= lead;
  if (!hurwitz(den)) {
    std::string poly;
    for (size_t i = den.size(); i-- > 0;)
      poly += (poly.empty() ? "" : " + ") + show(den[i]) + (i == 0 ? "" : i == 1 ? "*s" : "*s^" + std::to_string(i));
    throw Error(at,
                what + " is unstable: its denominator " + poly + " has a root with Re s >= 0 (" + unstable_note + ")");
  }
}

}  // namespace detail

bool inputs_depend_on(const Network& net, const std::vector<std::string>& names) {
  for (const Input& in : net.inputs)
    for (const auto& [k, e] : in.keys)
      for (const Param& p : net.params)
        if (std::find(names.begin(), names.end(), p.name) != names.end() && e.has(p.symbol)) return true;
  return false;
}

namespace detail {

void shorthand_inputs(Network& net) {
  for (size_t i = 0; i < net.roads.size(); ++i) {
    const RoadInput& r = net.roads[i];
    Input in;
    in.name = r.node;
    in.node = r.node;
    in.quantity = InputQuantity::Disp;
    in.kind = SignalKind::Road;
    if (r.delay) in.keys["delay"] = *r.delay, in.key_locs["delay"] = r.delay_loc;
    in.slot = i;
    in.shorthand = true;
    in.stochastic = true;
    in.loc = in.node_loc = in.kind_loc = r.loc;
    net.inputs.push_back(std::move(in));
  }
  for (size_t k = 0; k < net.forces.size(); ++k) {
    const ForceInput& f = net.forces[k];
    Input in;
    in.name = f.name;
    in.node = f.node;
    in.quantity = InputQuantity::Force;
    in.kind = SignalKind::White;
    in.keys["intensity"] = f.intensity;
    in.key_locs["intensity"] = f.intensity_loc;
    in.slot = k;
    in.shorthand = true;
    in.stochastic = true;
    in.loc = f.loc;
    in.node_loc = in.kind_loc = f.node_loc;
    net.inputs.push_back(std::move(in));
  }
}

void read_input_statement(Network& net, const std::string& text, int column, const std::string& file, int line,
                          const std::string& base_dir) {
  LineCursor cur(file, line, std::string(static_cast<size_t>(std::max(column, 1) - 1), ' ') + text);
  const auto need = [&](const char* what) {
    const Piece p = cur.word();
    if (p.text.empty()) cur.fail(p.column, std::string("'input' is missing ") + what + " (expected '" + kUsage + "')");
    return p;
  };
  const Piece name = need("NAME");
  if (!valid_name(name.text))
    cur.fail(name.column,
             "invalid name '" + name.text + "' (names are letters, digits and '_', not starting with a digit)");
  if (const Input* other = net.find_input(name.text))
    cur.fail(name.column, "duplicate input '" + name.text + "' (" +
                              (other->shorthand ? std::string("a 'road' or 'force' statement at line ")
                                                : std::string("an 'input' at line ")) +
                              std::to_string(other->loc.line) + " has that name)");
  const Piece node = need("NODE");
  const Piece qty = need("QUANTITY");
  const Piece kind = need("KIND");
  Input in;
  in.name = name.text;
  in.node = node.text;
  in.loc = cur.loc(name.column);
  in.node_loc = cur.loc(node.column);
  in.kind_loc = cur.loc(kind.column);
  static const std::vector<std::string> quantities{"disp", "vel", "acc", "force"};
  const auto q = std::find(quantities.begin(), quantities.end(), qty.text);
  if (q == quantities.end())
    cur.fail(qty.column,
             "unknown quantity '" + qty.text + "' (expected disp, vel, acc or force)" + suggest(qty.text, quantities));
  in.quantity = static_cast<InputQuantity>(q - quantities.begin());
  const KindInfo* info = nullptr;
  std::vector<std::string> kind_names;
  for (const KindInfo& k : kinds()) {
    kind_names.emplace_back(k.name);
    if (kind.text == k.name) info = &k;
  }
  if (!info)
    cur.fail(kind.column, "unknown input kind '" + kind.text +
                              "' (expected white, step, bump, harmonic, chirp, table or same)" +
                              suggest(kind.text, kind_names));
  in.kind = info->kind;
  // Where the node is.
  if (node.text == "ground") cur.fail(node.column, "an input cannot drive 'ground' (ground is fixed)");
  if (!net.has_node(node.text)) {
    std::vector<std::string> nodes = net.nodes;
    cur.fail(node.column, "unknown node '" + node.text + "' in 'input' (nodes are introduced by elements)" +
                              suggest(node.text, nodes));
  }
  if (in.quantity == InputQuantity::Force) {
    if (!has_mass(net, node.text))
      cur.fail(node.column, "input '" + in.name + "' is a force on node '" + node.text +
                                "', which has no mass: a force needs inertia where it acts (put it on a node "
                                "with a mass, or prescribe the node's motion: disp, vel or acc)");
  } else if (has_mass(net, node.text)) {
    cur.fail(node.column, "input '" + in.name + "' prescribes the " + qty.text + " of node '" + node.text +
                              "', which carries mass: a prescribed motion needs a massless node (apply a force "
                              "instead, or drive the node the mass stands on)");
  }
  Piece operand;
  if (in.kind == SignalKind::Table || in.kind == SignalKind::Same) {
    operand = cur.word();
    if (operand.text.empty() || operand.text.find('=') != std::string::npos)
      cur.fail(operand.column,
               std::string("'") + info->name + "' needs " +
                   (in.kind == SignalKind::Table ? "its FILE ('table FILE')" : "the input it repeats ('same OTHER')"));
  }
  // The keys.
  const Piece rest = cur.rest();
  const std::string use = std::string("input NAME NODE QUANTITY ") + info->name +
                          (in.kind == SignalKind::Table  ? " FILE"
                           : in.kind == SignalKind::Same ? " OTHER"
                                                         : "") +
                          [&] {
                            std::string k;
                            for (const std::string& r : info->required) k += " " + r + " = EXPR";
                            for (const std::string& o : info->optional) k += " [" + o + " = EXPR]";
                            return k;
                          }();
  const std::map<std::string, GiNaC::symbol> table = symbol_table(net);
  const std::vector<double> p0 = defaults_of(net);
  if (!rest.text.empty()) {
    for (const KeyedExpr& k : split_keyed(rest.text, rest.column, cur.loc(rest.column), use)) {
      const bool known = std::find(info->required.begin(), info->required.end(), k.key) != info->required.end() ||
                         std::find(info->optional.begin(), info->optional.end(), k.key) != info->optional.end();
      if (!known) {
        std::vector<std::string> keys = info->required;
        keys.insert(keys.end(), info->optional.begin(), info->optional.end());
        cur.fail(k.key_column, "unexpected '" + k.key + " =' for a '" + info->name + "' input (expected '" + use +
                                   "')" + suggest(k.key, keys));
      }
      if (in.keys.count(k.key) || (k.key == "column" && !in.table_column.empty()))
        cur.fail(k.key_column, "'" + k.key + " =' is given twice");
      if (trim(k.value).empty())
        cur.fail(k.value_column, "'" + k.key + " =' is missing its EXPR (expected '" + use + "')");
      in.key_locs[k.key] = cur.loc(k.value_column);
      if (k.key == "column") {
        in.table_column = trim(k.value);
        continue;
      }
      ExprEnv env;
      env.context = k.key == "filter" ? ExprContext::Admittance : ExprContext::Coefficient;
      env.file = file;
      env.line = line;
      env.column = k.value_column;
      env.params = &table;
      env.x = &net.x;
      env.v = &net.v;
      env.s = &net.s;
      in.keys[k.key] = parse_expression(k.value, env);
    }
  }
  for (const std::string& r : info->required)
    if (!in.keys.count(r))
      cur.fail(rest.column + static_cast<int>(rest.text.size()),
               "input '" + in.name + "' is missing '" + r + " = EXPR' (expected '" + use + "')");
  // Values at the defaults (and speed 20 m/s): the checks a user wants before any run.
  for (const auto& [k, e] : in.keys) {
    if (k == "filter") continue;
    const double v = input_key(net, in, k, p0, 20.0, 0.0);
    const SourceLoc& at = in.key_locs.at(k);
    const bool positive = k == "intensity" || k == "duration" || k == "frequency" || k == "from" || k == "to";
    const bool non_negative = k == "at" || k == "delay";
    if ((positive && !(v > 0)) || (non_negative && v < 0))
      throw Error(at, "'" + k + "' of input '" + in.name + "' is " + show(v) +
                          " at the parameters' defaults (and speed 20 m/s); it must be " +
                          (positive ? "positive" : "non-negative"));
  }
  if (in.kind == SignalKind::White) {
    std::vector<double> num, den;
    input_filter(net, in, p0, num, den);
  }
  if (in.kind == SignalKind::Table) {
    in.table_file = operand.text;
    std::filesystem::path path(operand.text);
    if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
    read_table(in, path.string(), cur.loc(operand.column));
  }
  if (in.kind == SignalKind::Same) in.same = operand.text;
  in.stochastic = in.kind == SignalKind::White;
  net.inputs.push_back(std::move(in));
}

void resolve_inputs(Network& net) {
  // One motion quantity per node; the roads are the driven nodes' slots.
  std::map<std::string, const Input*> motion;
  for (const Input& in : net.inputs) {
    if (in.quantity == InputQuantity::Force) continue;
    const auto [it, fresh] = motion.emplace(in.node, &in);
    if (!fresh && it->second->quantity != in.quantity)
      throw Error(in.node_loc, "input '" + in.name + "' prescribes the " + input_quantity_name(in.quantity) +
                                   " of node '" + in.node + "', whose " + input_quantity_name(it->second->quantity) +
                                   " " +
                                   (it->second->shorthand ? "a 'road' statement" : "input '" + it->second->name + "'") +
                                   " (line " + std::to_string(it->second->loc.line) +
                                   ") prescribes: the inputs of one node must be of one quantity (the same quantity "
                                   "adds up)");
  }
  for (Input& in : net.inputs) {
    if (in.shorthand) continue;
    if (in.quantity == InputQuantity::Force) {
      if (net.is_road_node(in.node))
        throw Error(in.node_loc, "a force cannot act on the road node '" + in.node + "' (its motion is prescribed)");
      const auto f =
          std::find_if(net.forces.begin(), net.forces.end(), [&](const ForceInput& x) { return x.name == in.name; });
      if (f != net.forces.end()) {
        in.slot = static_cast<size_t>(f - net.forces.begin());
        continue;
      }
      ForceInput fi;
      fi.name = in.name;
      fi.node = in.node;
      fi.intensity = 0;  // the signal carries it (the table's force_intensities are the shorthands')
      fi.loc = in.loc;
      fi.node_loc = fi.intensity_loc = in.node_loc;
      in.slot = net.forces.size();
      net.forces.push_back(std::move(fi));
    } else {
      const auto r =
          std::find_if(net.roads.begin(), net.roads.end(), [&](const RoadInput& x) { return x.node == in.node; });
      if (r != net.roads.end()) {
        in.slot = static_cast<size_t>(r - net.roads.begin());
        continue;
      }
      RoadInput ri;
      ri.node = in.node;
      ri.track = kDefaultTrack;
      ri.loc = in.node_loc;
      in.slot = net.roads.size();
      net.roads.push_back(std::move(ri));
    }
  }
  if (net.road_node.empty() && !net.roads.empty()) net.road_node = net.roads[0].node, net.road_loc = net.roads[0].loc;
  // `same OTHER`: an existing input, no cycle; it is stochastic when what it repeats is.
  std::vector<std::string> names;
  for (const Input& in : net.inputs) names.push_back(in.name);
  for (Input& in : net.inputs) {
    if (in.kind != SignalKind::Same) continue;
    const Input* cur = &in;
    std::set<std::string> seen{in.name};
    while (cur->kind == SignalKind::Same) {
      const Input* next = net.find_input(cur->same);
      if (!next)
        throw Error(cur->kind_loc, "input '" + cur->name + "' repeats '" + cur->same + "', which is no input" +
                                       suggest(cur->same, names));
      if (!seen.insert(next->name).second)
        throw Error(in.kind_loc, "input '" + in.name + "' is part of a cycle of 'same' inputs (through '" + next->name +
                                     "'): one of them must have a signal of its own");
      cur = next;
    }
    in.stochastic = cur->stochastic;
  }
}

}  // namespace detail

void add_inputs(Network& net, const std::vector<std::string>& statements) {
  for (size_t i = 0; i < statements.size(); ++i) {
    const std::string& text = statements[i];
    detail::read_input_statement(net, text, 1, "--input", static_cast<int>(i) + 1, "");
    const Input added = net.inputs.back();
    if (added.quantity != InputQuantity::Force)
      net.inputs.erase(std::remove_if(net.inputs.begin(), net.inputs.end(),
                                      [&](const Input& in) {
                                        return in.shorthand && in.kind == SignalKind::Road && in.node == added.node;
                                      }),
                       net.inputs.end());
    net.sources.push_back(SourceText{"--input", text});
  }
  detail::resolve_inputs(net);
}

}  // namespace isd::synth
