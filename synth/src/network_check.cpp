// synth/src/network_check.cpp — the network-file reader's second pass: the expressions parsed, the
// values checked at the parameters' defaults, and the checks that need the whole file
// (network_reader.h, docs/network-format.md).
#include "network_reader.h"

#include "admittance_element.h"
#include "bodies.h"
#include "isd/synth/problem.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace isd::synth::detail {

// Checks that need the whole file: the road (or the port), masses on fixed nodes, bodies.
void FileReader::finish_structure() {
  detail::check_body_structure(net_);
  if (!net_.port_a.empty()) {
    for (const auto& [n, loc] : {std::pair{net_.port_a, port_a_loc_}, std::pair{net_.port_b, port_b_loc_}})
      if (!node_set_.count(n))
        fail(loc.line, loc.column,
             "port node '" + n + "' is not a node of the network (no element, 'use' or 'slot' names it)");
  }
  // A one-port (`port A B`) needs no road: isd derive prints its admittance, `use` puts it in a vehicle.
  if (net_.road_node.empty() && net_.port_a.empty() && net_.inputs.empty())
    fail(net_.loc.line, net_.loc.column,
         "network '" + net_.name +
             "' has no input (name the node the road drives: 'road NODE', or add an 'input', docs/inputs.md)");
  if (!net_.road_node.empty() && !node_set_.count(net_.road_node))
    fail(net_.road_loc.line, net_.road_loc.column,
         "unknown node '" + net_.road_node + "' in 'road' (nodes are introduced by elements)");
  for (const RoadInput& r : net_.roads)
    if (!node_set_.count(r.node))
      throw Error(r.loc, "unknown node '" + r.node + "' in 'road' (nodes are introduced by elements)");
  for (const ForceInput& f : net_.forces) {
    if (!node_set_.count(f.node))
      throw Error(f.node_loc, "unknown node '" + f.node + "' in 'force' (nodes are introduced by elements)");
    if (net_.is_road_node(f.node))
      throw Error(f.node_loc, "a force cannot act on the road node '" + f.node + "' (its motion is prescribed)");
  }
  for (const auto& [node, loc] : masses_at_) {  // loc: in this file, or in a part's
    if (node == "ground") throw Error(loc, "a mass cannot sit on 'ground' (ground is fixed)");
    if (net_.is_road_node(node))
      throw Error(loc, "a mass cannot sit on the road node '" + node + "' (its motion is prescribed)");
  }
}

// A coefficient (mass, k, c, b) at the parameters' defaults: masses must be positive, the others
// must not be negative; a negative stiffness, damping or inertance is not a passive element.
void FileReader::check_coefficient(const Element& e, const PendingElement& pe) {
  const int line = pe.expr.line, col = pe.expr.text.column;
  GiNaC::ex value;
  try {
    value = e.coefficient->subs(defaults_, GiNaC::subs_options::no_pattern).evalf();
  } catch (const std::exception& ex) {
    fail(line, col, "cannot evaluate the coefficient of '" + e.name + "' at the parameters' defaults: " + ex.what());
  }
  if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real())
    fail(line, col, "the coefficient of '" + e.name + "' is not a real number at the parameters' defaults");
  // Signs from the exact value: a double conversion would flush a tiny negative number to 0.
  const GiNaC::numeric n = GiNaC::ex_to<GiNaC::numeric>(value);
  if (e.kind == ElementKind::Mass) {
    if (!n.is_positive())
      fail(line, col,
           "mass '" + e.name + "' is " + show(n.to_double()) + " at the parameters' defaults; a mass must be positive");
    return;
  }
  const char* what = e.kind == ElementKind::Spring   ? "stiffness k"
                     : e.kind == ElementKind::Damper ? "damping c"
                                                     : "inertance b";
  if (n.is_negative())
    fail(line, col,
         std::string(element_kind_name(e.kind)) + " '" + e.name + "' has " + what + " = " + show(n.to_double()) +
             " at the parameters' defaults; it must not be negative");
}

// The expression's place and the symbols every expression may use; `params` is the name table.
ExprEnv FileReader::plain_env(const PendingExpr& pe, const std::map<std::string, GiNaC::symbol>& params) const {
  detail::ExprEnv env;
  env.context = pe.context;
  env.file = net_.file;
  env.line = pe.line;
  env.column = pe.text.column;
  env.params = &params;
  env.x = &net_.x;
  env.v = &net_.v;
  env.s = &net_.s;
  return env;
}

GiNaC::ex FileReader::parse(const PendingExpr& pe) {
  detail::ExprEnv env = plain_env(pe, param_table_);
  env.is_node = [this](const std::string& n) { return n == "ground" || node_set_.count(n) > 0; };
  env.is_element = [this](const std::string& n) { return element_line_.count(n) > 0 && !body_axes_.count(n); };
  env.node_names = [this] {
    std::vector<std::string> names(node_set_.begin(), node_set_.end());
    names.push_back("ground");
    return names;
  };
  env.element_names = [this] {
    std::vector<std::string> names;
    for (const auto& [name, line] : element_line_)
      if (!body_axes_.count(name)) names.push_back(name);
    return names;
  };
  env.body_axes = [this](const std::string& n) {
    const auto it = body_axes_.find(n);
    return it == body_axes_.end() ? 0 : it->second;
  };
  env.observables = &net_.observables;
  return detail::parse_expression(pe.text.text, env);
}

void FileReader::take_unit(PendingExpr& pe) const {
  size_t offset = 0;
  try {
    pe.unit = detail::split_unit(pe.text.text, offset);
  } catch (const detail::UnitError& e) {
    fail(pe.line, pe.text.column + static_cast<int>(e.offset), e.what());
  }
  if (pe.unit) pe.unit_column = pe.text.column + static_cast<int>(offset);
}

GiNaC::ex FileReader::parse_with_unit(const PendingExpr& pe) {
  const GiNaC::ex e = parse(pe);
  return pe.unit ? e * GiNaC::pow(GiNaC::numeric(10), pe.unit->decade) : e;
}

void FileReader::check_dimension(const PendingExpr& pe, const GiNaC::ex& value, const detail::Dimension& want,
                                 const std::string& what) {
  if (pe.unit) {
    if (pe.unit->dim != want)
      fail(pe.line, pe.unit_column,
           "'" + pe.unit->text + "' is " + detail::dimension_name(pe.unit->dim) + ", but " + what + " is in " +
               detail::dimension_name(want));
    return;
  }
  // A bare parameter given with a unit: its unit must fit too.
  if (!GiNaC::is_a<GiNaC::symbol>(value)) return;
  const auto it = param_dims_.find(GiNaC::ex_to<GiNaC::symbol>(value).get_name());
  if (it == param_dims_.end() || it->second.first == want) return;
  fail(pe.line, pe.text.column,
       "parameter '" + it->first + "' is " + detail::dimension_name(it->second.first) + " (line " +
           std::to_string(it->second.second.line) + "), but " + what + " is in " + detail::dimension_name(want));
}

double FileReader::number(const PendingExpr& pe) {
  const GiNaC::ex e = parse_with_unit(pe).evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(e) || !GiNaC::ex_to<GiNaC::numeric>(e).is_real())
    fail(pe.line, pe.text.column, "not a real number");
  const double d = GiNaC::ex_to<GiNaC::numeric>(e).to_double();
  if (!std::isfinite(d)) fail(pe.line, pe.text.column, "number out of range");
  // A parameter's value becomes a double and, in Network::defaults(), a GiNaC number again. CLN
  // flushes subnormal doubles to 0 one way and refuses them ("floating point underflow") the
  // other, so values below the smallest normal double are refused here, by name.
  if (!e.is_zero() && !(std::fabs(d) >= std::numeric_limits<double>::min()))
    fail(pe.line, pe.text.column,
         "number too small for a parameter value (non-zero values must be at least 2.2250738585072014e-308 in "
         "magnitude)");
  return d;
}

void FileReader::second_pass() {
  for (const Param& p : net_.params) param_table_.emplace(p.name, p.symbol);
  for (const PendingParam& pp : pending_params_) {
    Param& p = net_.params[pp.index];
    p.value = number(pp.value);
    // Value and bounds in one dimension, when they carry units (a bare number is SI).
    const PendingExpr* first = nullptr;
    for (const PendingExpr* e : {&pp.value, pp.lo ? &*pp.lo : nullptr, pp.hi ? &*pp.hi : nullptr}) {
      if (e == nullptr || !e->unit) continue;
      if (first && first->unit->dim != e->unit->dim)
        fail(e->line, e->unit_column,
             "'" + e->unit->text + "' is " + detail::dimension_name(e->unit->dim) + ", but '" + p.name +
                 "' was given in '" + first->unit->text + "', " + detail::dimension_name(first->unit->dim));
      if (!first) first = e;
    }
    if (first) param_dims_[p.name] = {first->unit->dim, SourceLoc{net_.file, first->line, first->unit_column}};
    if (pp.lo) {
      const double lo = number(*pp.lo);
      const double hi = number(*pp.hi);
      if (lo > hi)
        fail(pp.lo->line, pp.lo->text.column,
             "lower bound " + show(lo) + " of '" + p.name + "' is above its upper bound " + show(hi));
      if (p.value < lo || p.value > hi)
        fail(pp.value.line, pp.value.text.column,
             "default " + show(p.value) + " of '" + p.name + "' is outside its bounds [" + show(lo) + ", " + show(hi) +
                 "]");
      p.lo = lo;
      p.hi = hi;
    }
  }
  for (const Param& p : net_.params) defaults_[p.symbol] = GiNaC::numeric(p.value);
  for (const PendingElement& pe : pending_elements_) {
    Element& e = net_.elements[pe.index];
    const GiNaC::ex raw = parse(pe.expr);
    const GiNaC::ex value = pe.expr.unit ? raw * GiNaC::pow(GiNaC::numeric(10), pe.expr.unit->decade) : raw;
    if (e.kind != ElementKind::Admittance && !pe.law) {
      const detail::Dimension want = e.kind == ElementKind::Spring   ? detail::kStiffness
                                     : e.kind == ElementKind::Damper ? detail::kDamping
                                                                     : detail::kMass;
      const std::string what = e.kind == ElementKind::Mass     ? "the mass of '" + e.name + "'"
                               : e.kind == ElementKind::Spring ? "the stiffness k of spring '" + e.name + "'"
                               : e.kind == ElementKind::Damper ? "the damping c of damper '" + e.name + "'"
                                                               : "the inertance b of inerter '" + e.name + "'";
      check_dimension(pe.expr, raw, want, what);
    }
    if (e.kind == ElementKind::Admittance) {
      // Y(s) itself is the law; its realisation is derive()'s (admittance_element.cpp).
      e.law = value;
      e.coefficient_loc = SourceLoc{net_.file, pe.expr.line, pe.expr.text.column};
      detail::check_admittance_law(e.name, e.law, net_.s, e.coefficient_loc);
    } else if (pe.law) {
      e.law = value;
    } else {
      e.coefficient = value;
      e.coefficient_loc = SourceLoc{net_.file, pe.expr.line, pe.expr.text.column};
      e.law = e.kind == ElementKind::Spring ? value * net_.x : e.kind == ElementKind::Damper ? value * net_.v : value;
      check_coefficient(e, pe);
    }
  }
  for (const PendingLever& pl : pending_levers_) check_ratio(net_.levers[pl.index], pl);
  for (const PendingBody& pb : pending_bodies_) {
    Body& b = net_.bodies[pb.index];
    b.m = parse(pb.m);
    b.m_loc = SourceLoc{net_.file, pb.m.line, pb.m.text.column};
    b.iy = parse(pb.iy);
    b.iy_loc = SourceLoc{net_.file, pb.iy.line, pb.iy.text.column};
    if (pb.ix) b.ix = parse(*pb.ix), b.ix_loc = SourceLoc{net_.file, pb.ix->line, pb.ix->text.column};
  }
  for (const PendingPoint& pp : pending_points_) {
    BodyPoint& p = net_.points[pp.index];
    p.x = parse(pp.x);
    p.y = pp.y ? parse(*pp.y) : GiNaC::ex(0);
  }
  detail::check_body_values(net_, defaults_);
  for (const auto& [k, pe] : pending_delays_) delay(net_.roads[k], pe);
  for (const auto& [k, pe] : pending_intensities_) intensity(net_.forces[k], pe);
  for (const PendingOutput& po : pending_outputs_) {
    net_.outputs[po.index].expr = parse(po.expr);
    if (po.weight) weight(net_.outputs[po.index], *po.weight);
  }
  for (const PendingProblem& pp : pending_problem_)
    detail::parse_problem_statement(net_, pp.keyword, pp.text.text, pp.line, pp.text.column, param_table_);
}

/// A value of an input's expression at the defaults (and, for a delay, at the default speed of
/// docs/road.md, 20 m/s), for the checks of delay() and intensity().
double FileReader::at_defaults(const GiNaC::ex& e, const PendingExpr& pe, const std::string& what) {
  GiNaC::ex value;
  try {
    value = e.subs(defaults_, GiNaC::subs_options::no_pattern).subs(net_.speed == 20).evalf();
  } catch (const std::exception& ex) {
    fail(pe.line, pe.text.column, "cannot evaluate " + what + " at the parameters' defaults: " + ex.what());
  }
  if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real())
    fail(pe.line, pe.text.column, what + " is not a real number at the parameters' defaults");
  return GiNaC::ex_to<GiNaC::numeric>(value).to_double();
}

// A delay may use `speed` (the vehicle speed); it must not be negative (a road cannot lead the
// profile: the front wheel is the one with delay 0).
void FileReader::delay(RoadInput& r, const PendingExpr& pe) {
  if (param_table_.count("speed"))
    fail(pe.line, pe.text.column,
         "a parameter is named 'speed', which in a road's delay is the vehicle speed; rename the parameter");
  std::map<std::string, GiNaC::symbol> table = param_table_;
  table.emplace("speed", net_.speed);
  r.delay = detail::parse_expression(pe.text.text, plain_env(pe, table));
  const double d = at_defaults(*r.delay, pe, "the delay of road '" + r.node + "'");
  if (!(d >= 0) || !std::isfinite(d))
    fail(pe.line, pe.text.column,
         "the delay of road '" + r.node + "' is " + show(d) +
             " s at the parameters' defaults and speed 20 m/s; a delay must be finite and not negative");
}

void FileReader::intensity(ForceInput& f, const PendingExpr& pe) {
  if (pe.text.text.find("speed") != std::string::npos && !param_table_.count("speed")) {
    // `speed` is the vehicle speed only in a road's delay; say so rather than "unknown name".
    for (size_t i = pe.text.text.find("speed"); i != std::string::npos; i = pe.text.text.find("speed", i + 1)) {
      const bool before =
          i == 0 || !(std::isalnum(static_cast<unsigned char>(pe.text.text[i - 1])) || pe.text.text[i - 1] == '_');
      const size_t e = i + 5;
      const bool after = e >= pe.text.text.size() ||
                         !(std::isalnum(static_cast<unsigned char>(pe.text.text[e])) || pe.text.text[e] == '_');
      if (before && after)
        fail(pe.line, pe.text.column + static_cast<int>(i),
             "'speed' (the vehicle speed) may be used only in a road's delay, not in the intensity of force '" +
                 f.name + "'");
    }
  }
  f.intensity = parse(pe);
  const double v = at_defaults(f.intensity, pe, "the intensity of force '" + f.name + "'");
  if (!(v > 0) || !std::isfinite(v))
    fail(pe.line, pe.text.column,
         "the intensity of force '" + f.name + "' is " + show(v) +
             " N²·s at the parameters' defaults; it must be positive and finite");
}

// A ratio must be a real number at the defaults and not zero: a lever of ratio 0 locks C to D and
// leaves A–B free, which is no lever. A negative ratio is a rocker whose C–D side moves against A–B.
void FileReader::check_ratio(Lever& lv, const PendingLever& pl) {
  const int line = pl.ratio.line, col = pl.ratio.text.column;
  lv.ratio = parse(pl.ratio);
  lv.ratio_loc = SourceLoc{net_.file, line, col};
  GiNaC::ex value;
  try {
    value = lv.ratio.subs(defaults_, GiNaC::subs_options::no_pattern).evalf();
  } catch (const std::exception& ex) {
    fail(line, col, "cannot evaluate the ratio of lever '" + lv.name + "' at the parameters' defaults: " + ex.what());
  }
  if (!GiNaC::is_a<GiNaC::numeric>(value) || !GiNaC::ex_to<GiNaC::numeric>(value).is_real())
    fail(line, col, "the ratio of lever '" + lv.name + "' is not a real number at the parameters' defaults");
  if (value.is_zero())
    fail(line, col,
         "lever '" + lv.name + "' has ratio 0 at the parameters' defaults; a lever's ratio must not be zero");
}

std::string FileReader::show(double d) {
  std::ostringstream o;
  o << d;
  return o.str();
}

}  // namespace isd::synth::detail
