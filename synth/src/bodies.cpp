// synth/src/bodies.cpp — rigid bodies: their coordinates, the checks of `body` and `point`, and the
// derivation's view of them (bodies.h). A body is generalised coordinates z, θ (and φ) with inertia
// diag(m, Iy, Ix); a point is a node whose displacement is z + x·θ − y·φ, made dependent exactly as
// a lever's node is, so that element forces reach the coordinates by virtual work and a mass on a
// point adds m·w·wᵀ to the inertance matrix (docs/derivation.md, "Rigid bodies").
#include "bodies.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace isd::synth {

std::string body_coordinate(const std::string& body, BodyAxis axis) {
  return body + (axis == BodyAxis::Heave ? "_heave" : axis == BodyAxis::Pitch ? "_pitch" : "_roll");
}

const Body* Network::find_body(const std::string& n) const {
  for (const Body& b : bodies)
    if (b.name == n) return &b;
  return nullptr;
}

const BodyPoint* Network::find_point(const std::string& n) const {
  for (const BodyPoint& p : points)
    if (p.node == n) return &p;
  return nullptr;
}

namespace detail {
namespace {

const char* axis_word(BodyAxis a) { return a == BodyAxis::Heave ? "heave" : a == BodyAxis::Pitch ? "pitch" : "roll"; }

std::string show(double d) {
  std::ostringstream o;
  o << d;
  return o.str();
}

/// The value of e at the defaults as a real number; throws Error at loc naming `what` otherwise.
GiNaC::numeric real_at_defaults(const GiNaC::ex& e, const GiNaC::exmap& defaults, const SourceLoc& loc,
                                const std::string& what) {
  GiNaC::ex v;
  try {
    v = e.subs(defaults, GiNaC::subs_options::no_pattern).evalf();
  } catch (const std::exception& ex) {
    throw Error(loc, "cannot evaluate " + what + " at the parameters' defaults: " + ex.what());
  }
  if (!GiNaC::is_a<GiNaC::numeric>(v) || !GiNaC::ex_to<GiNaC::numeric>(v).is_real())
    throw Error(loc, what + " is not a real number at the parameters' defaults");
  return GiNaC::ex_to<GiNaC::numeric>(v);
}

/// Where the file first names `node` as a node (an element's end, a lever's, a slot, a point).
SourceLoc where_named(const Network& net, const std::string& node) {
  for (const Element& e : net.elements) {
    if (e.a == node) return e.a_loc;
    if (e.b == node) return e.b_loc;
  }
  for (const Lever& lv : net.levers) {
    if (lv.a == node) return lv.a_loc;
    if (lv.b == node) return lv.b_loc;
    if (lv.c == node) return lv.c_loc;
    if (lv.d == node) return lv.d_loc;
  }
  for (const BodyPoint& p : net.points)
    if (p.node == node) return p.node_loc;
  for (const Slot& s : net.slots)
    if (s.a == node || s.b == node) return s.loc;
  return net.loc;
}

}  // namespace

bool body_observable_name(const std::string& function, BodyAxis& axis, ObservableKind& kind) {
  for (BodyAxis a : {BodyAxis::Heave, BodyAxis::Pitch, BodyAxis::Roll}) {
    const std::string w = axis_word(a);
    if (function.compare(0, w.size(), w) != 0) continue;
    const std::string tail = function.substr(w.size());
    if (tail.empty() || tail == "_vel" || tail == "_acc") {
      axis = a;
      kind = tail.empty() ? ObservableKind::Disp : tail == "_vel" ? ObservableKind::Vel : ObservableKind::Acc;
      return true;
    }
  }
  return false;
}

std::vector<KeyedExpr> split_keyed(const std::string& text, int column, const SourceLoc& loc,
                                   const std::string& usage) {
  auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::vector<KeyedExpr> out;
  size_t value_start = 0;
  for (size_t eq = text.find('='); eq != std::string::npos; eq = text.find('=', eq + 1)) {
    size_t end = eq;
    while (end > value_start && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
    size_t start = end;
    while (start > value_start && ident(text[start - 1])) --start;
    if (start == end)
      throw Error(SourceLoc{loc.file, loc.line, column + static_cast<int>(eq)},
                  "expected a name before '=' (expected '" + usage + "')");
    const std::string before = text.substr(value_start, start - value_start);
    if (out.empty() && before.find_first_not_of(" \t\r\f\v") != std::string::npos)
      throw Error(
          SourceLoc{loc.file, loc.line, column + static_cast<int>(before.find_first_not_of(" \t\r\f\v"))},
          "unexpected '" + before.substr(before.find_first_not_of(" \t\r\f\v")) + "' (expected '" + usage + "')");
    if (!out.empty()) out.back().value = before;
    out.push_back({text.substr(start, end - start), column + static_cast<int>(start), "", 0});
    value_start = eq + 1;
    out.back().value_column = column + static_cast<int>(value_start);
  }
  if (out.empty())
    throw Error(SourceLoc{loc.file, loc.line, column}, "expected 'NAME = EXPR' (expected '" + usage + "')");
  out.back().value = text.substr(value_start);
  // Each value without its leading and trailing white space, its column moved to its first byte.
  for (KeyedExpr& k : out) {
    const size_t first = k.value.find_first_not_of(" \t\r\f\v");
    if (first == std::string::npos) {
      k.value.clear();
      continue;
    }
    k.value_column += static_cast<int>(first);
    k.value = k.value.substr(first, k.value.find_last_not_of(" \t\r\f\v") + 1 - first);
  }
  return out;
}

void check_body_structure(const Network& net) {
  if (!net.bodies.empty() && !net.port_a.empty())
    throw Error(net.bodies.front().loc, "a one-port ('port " + net.port_a + " " + net.port_b +
                                            "') cannot have a body: a part is massless between its terminals");
  std::set<std::string> with_point;
  for (const BodyPoint& p : net.points) {
    const Body* b = net.find_body(p.body);
    if (!b)
      throw Error(p.body_loc, "unknown body '" + p.body + "' in 'point' (bodies are declared by 'body NAME ...')");
    if (p.node == "ground") throw Error(p.node_loc, "a point cannot be 'ground' (ground is fixed)");
    if (net.is_road_node(p.node))
      throw Error(p.node_loc, "a point cannot be the road node '" + p.node + "' (its motion is prescribed)");
    with_point.insert(p.body);
  }
  for (const Body& b : net.bodies) {
    if (!with_point.count(b.name))
      throw Error(b.name_loc, "body '" + b.name + "' has no point (place its nodes with 'point NODE " + b.name +
                                  " x = EXPR'); nothing would hold it");
    if (net.has_node(b.name))
      throw Error(
          where_named(net, b.name),
          "'" + b.name + "' is a body, not a node: name its points instead ('point NODE " + b.name + " x = EXPR')");
    for (BodyAxis a : {BodyAxis::Heave, BodyAxis::Pitch, BodyAxis::Roll}) {
      const std::string c = body_coordinate(b.name, a);
      if (net.has_node(c))
        throw Error(where_named(net, c), "node '" + c + "' has the name of the " + axis_word(a) +
                                             " coordinate of body '" + b.name + "' (its states are x_" + c + ", v_" +
                                             c + "); choose another node name");
    }
  }
}

void check_body_values(const Network& net, const GiNaC::exmap& defaults) {
  for (const Body& b : net.bodies) {
    const std::pair<const GiNaC::ex*, std::pair<const SourceLoc*, const char*>> inertias[] = {
        {&b.m, {&b.m_loc, "mass m"}},
        {&b.iy, {&b.iy_loc, "pitch inertia Iy"}},
        {b.ix ? &*b.ix : nullptr, {&b.ix_loc, "roll inertia Ix"}}};
    for (const auto& [e, what] : inertias) {
      if (!e) continue;
      const GiNaC::numeric n =
          real_at_defaults(*e, defaults, *what.first, std::string("the ") + what.second + " of body '" + b.name + "'");
      if (!n.is_positive())
        throw Error(*what.first, "body '" + b.name + "' has " + what.second + " = " + show(n.to_double()) +
                                     " at the parameters' defaults; it must be positive");
    }
  }
  for (const BodyPoint& p : net.points) {
    const Body* b = net.find_body(p.body);
    if (!b) continue;  // check_body_structure() names it
    real_at_defaults(p.x, defaults, p.loc, "the x of point '" + p.node + "'");
    real_at_defaults(p.y, defaults, p.loc, "the y of point '" + p.node + "'");
    // y = 0 is a point on the centre line of a body without roll; any other y (even a parameter
    // that is 0 by default: --set could change it) would need a roll coordinate.
    if (!b->ix && !p.y.is_zero())
      throw Error(p.loc, "point '" + p.node + "' has y = " + canonical_string(p.y) + " but body '" + b->name +
                             "' does not roll (give the body 'Ix = EXPR', or leave y out)");
  }
}

Network with_body_coordinates(const Network& net) {
  Network out = net;
  for (const Body& b : net.bodies) {
    const std::pair<BodyAxis, std::pair<const GiNaC::ex*, const char*>> axes[] = {
        {BodyAxis::Heave, {&b.m, "m"}},
        {BodyAxis::Pitch, {&b.iy, "Iy"}},
        {BodyAxis::Roll, {b.ix ? &*b.ix : nullptr, "Ix"}}};
    for (const auto& [axis, inertia] : axes) {
      if (!inertia.first) continue;
      Element m;
      m.name = b.name + "[" + inertia.second + "]";
      m.kind = ElementKind::Mass;
      m.a = body_coordinate(b.name, axis);
      m.law = *inertia.first;
      m.coefficient = *inertia.first;
      m.loc = m.a_loc = m.coefficient_loc = b.loc;
      out.nodes.push_back(m.a);
      out.elements.push_back(std::move(m));
    }
  }
  return out;
}

std::string describe_node(const Network& net, const std::string& node) {
  for (const Body& b : net.bodies)
    for (BodyAxis a : {BodyAxis::Heave, BodyAxis::Pitch, BodyAxis::Roll})
      if (node == body_coordinate(b.name, a)) return std::string("the ") + axis_word(a) + " of body '" + b.name + "'";
  return "node '" + node + "'";
}

std::map<size_t, Weights> point_weights(const Network& net, const std::map<std::string, size_t>& index) {
  std::map<size_t, Weights> out;
  for (const BodyPoint& p : net.points) {
    const Body* b = net.find_body(p.body);
    const auto node = index.find(p.node);
    const auto z = index.find(body_coordinate(p.body, BodyAxis::Heave));
    const auto th = index.find(body_coordinate(p.body, BodyAxis::Pitch));
    if (!b || node == index.end() || z == index.end() || th == index.end()) continue;
    Weights w{{z->second, 1}};
    if (!p.x.is_zero()) w.emplace_back(th->second, p.x);
    const auto phi = index.find(body_coordinate(p.body, BodyAxis::Roll));
    if (b->ix && phi != index.end() && !p.y.is_zero()) w.emplace_back(phi->second, -p.y);
    std::sort(w.begin(), w.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    out[node->second] = std::move(w);
  }
  return out;
}

}  // namespace detail
}  // namespace isd::synth
