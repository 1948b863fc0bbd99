// synth/src/derive.cpp — from a network to its equations of motion (docs/derivation.md). This
// file holds the entry points and the first steps of the Deriver (deriver.h): the inputs, the node
// classes, the choice of states, the force placeholders and the tidy form of an expression. The
// balances are solved in derive_balances.cpp, the outputs made in derive_outputs.cpp; the
// linearisation and transfer functions are linearise.cpp's, the port admittance admittance.cpp's.
// The comments here say why each step is done as it is.
#include "isd/synth/derive.h"
#include "isd/synth/derive_linear.h"

#include "admittance_element.h"
#include "bodies.h"
#include "derive_internal.hpp"
#include "deriver.h"
#include "isd/synth/compose.h"
#include "isd/synth/progress.h"
#include "network_limits.h"

#include <algorithm>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>

namespace isd::synth {
namespace detail {
DerivedModel Deriver::run(bool with_transfer_functions) {
  m_.name = net_.name;
  m_.file = net_.file;
  for (const Param& p : net_.params) {
    m_.param_names.push_back(p.name);
    m_.params.push_back(p.symbol);
    m_.param_default.push_back(p.value);
    m_.param_lo.push_back(p.lo ? *p.lo : std::numeric_limits<double>::quiet_NaN());
    m_.param_hi.push_back(p.hi ? *p.hi : std::numeric_limits<double>::quiet_NaN());
  }
  inputs();
  nodes();
  check_floating();
  check_determinacy(source_);  // determinacy.cpp: dangling massless nodes, zero inertance at the defaults
  classify();
  lever_conditions();
  check_forces();
  choose_states();
  check_state_count();
  announce_large_model();
  force_placeholders();
  solve_spring_only();
  step("the first-order nodes");
  solve_first_order();
  step("the inertial nodes");
  solve_inertial();
  step("the state equations");
  state_equations();
  outputs();
  weights();
  check_symbols();
  m_.conditions.insert(m_.conditions.end(), adm_.conditions().begin(), adm_.conditions().end());
  step("the linearisation");
  detail::linearise(m_);
  step("the transfer functions");
  // Transfer functions of W would be neither exact formulas nor cheap (docs/derivation.md).
  if (with_transfer_functions && m_.implicit_blocks.empty()) detail::transfer_functions(m_);
  return std::move(m_);
}

// The states are known before any symbolic solve: a model over the limit is refused here, before
// the work that grows with it (network_limits.h).
void Deriver::check_state_count() const {
  const size_t limit = detail::limits().states;
  if (m_.states.size() > limit)
    throw Error(net_.loc, "the model of '" + net_.name + "' would have " + std::to_string(m_.states.size()) +
                              " states, more than the limit of " + std::to_string(limit) +
                              "; set ISD_MAX_STATES to allow more");
}

// The derivation's cost grows with about the 2.4th power of the state count (a 300-mass chain,
// 600 states, takes tens of seconds, and its emission far longer): a large model is announced, and
// its progress shown.
void Deriver::announce_large_model() {
  if (m_.states.size() < kLargeStateCount) return;
  detail::notify("deriving '" + net_.name + "' with " + std::to_string(m_.states.size()) +
                 " states: this may take a minute or more");
  start_heartbeat("the forces");
}

void Deriver::start_heartbeat(const std::string& first_step) {
  if (!heartbeat_)
    heartbeat_ = std::make_unique<detail::Heartbeat>("deriving '" + net_.name + "'", std::chrono::seconds(10));
  step(first_step);
}

void Deriver::step(const std::string& what) {
  if (heartbeat_) heartbeat_->step(what);
}

// The symbolic inverse of a coupled inertance block (inerters between neighbouring masses) grows
// very fast with its size: say so before it starts, and how far it is while it runs.
void Deriver::announce_slow_block(const matrix& jac, const StandIns& stand_ins) {
  size_t largest = 0;
  for (const std::vector<unsigned>& idx : blocks(jac))
    if (!stand_ins.count(idx)) largest = std::max(largest, idx.size());
  if (largest < kSlowInertanceBlock) return;
  detail::notify("deriving '" + net_.name + "' with a coupled inertance block of " + std::to_string(largest) +
                 " nodes: this may take minutes");
  start_heartbeat("the inertance block");
}

// ---- inputs (issue #16): every road's q, q̇, q̈ and every force, in file order ------------------
void Deriver::inputs() {
  m_.several_inputs = net_.several_inputs();
  m_.inputs.clear();
  const std::vector<std::string> tracks = net_.tracks();
  m_.track_names = tracks;
  for (size_t i = 0; i < net_.roads.size(); ++i) {
    const RoadInput& r = net_.roads[i];
    const std::string tag = i == 0 ? "" : "_" + r.node;
    m_.inputs.emplace_back("q" + tag);
    m_.inputs.emplace_back("qd" + tag);
    m_.inputs.emplace_back("qdd" + tag);
    road_index_[r.node] = i;
    m_.road_nodes.push_back(r.node);
    m_.road_track.push_back(static_cast<int>(std::find(tracks.begin(), tracks.end(), r.track) - tracks.begin()));
    m_.road_delay.push_back(r.delay ? r.delay->subs(net_.speed == m_.speed) : ex(0));
  }
  if (net_.roads.empty()) {  // a port network: the inputs of one (absent) road, as before
    m_.inputs = {symbol("q"), symbol("qd"), symbol("qdd")};
  }
  for (const ForceInput& f : net_.forces) {
    m_.inputs.emplace_back("f_" + f.name);
    force_sym_.push_back(m_.inputs.back());
    m_.force_names.push_back(f.name);
    m_.force_nodes.push_back(f.node);
    m_.force_intensity.push_back(f.intensity);
  }
  q_ = m_.inputs[0];
  qd_ = m_.inputs[1];
  qdd_ = m_.inputs[2];
}

// A white-noise force needs inertia where it acts: on a massless node it would set a velocity or
// a displacement to white noise (no finite variance).
void Deriver::check_forces() const {
  for (const ForceInput& f : net_.forces) {
    const size_t n = index_.at(f.node);
    for (const auto& [j, w] : coords_.weights[n])
      if (cls_[j] != NodeClass::Inertial || inerter_only(j))
        throw Error(f.node_loc, "force '" + f.name + "' acts on node '" + f.node +
                                    "', which has no mass: a white-noise force there has no finite response; put "
                                    "it on a node with a mass");
  }
}

/// The generalised input forces on independent node i: Σ_f w_i·F_f over the forces' weights.
ex Deriver::input_force(size_t i) const {
  ex f = 0;
  for (size_t k = 0; k < net_.forces.size(); ++k)
    for (const auto& [j, w] : coords_.weights[index_.at(net_.forces[k].node)])
      if (j == i) f += w * force_sym_[k];
  return f;
}

// ---- nodes and their classes -------------------------------------------------------------
void Deriver::nodes() {
  for (const std::string& n : net_.nodes) {
    const size_t i = names_.size();
    index_[n] = i;
    names_.push_back(n);
    X_.emplace_back("X_" + n);
    V_.emplace_back("V_" + n);
    A_.emplace_back("A_" + n);
  }
  const size_t n = names_.size();
  std::set<std::string> keep{"ground", net_.road_node, net_.port_a, net_.port_b};
  for (const RoadInput& r : net_.roads) keep.insert(r.node);
  coords_ = detail::lever_coordinates(net_, names_, keep);
  has_mass_.assign(n, false);
  inerter_.assign(n, false);
  damper_.assign(n, false);
  spring_.assign(n, false);
  first_element_.assign(n, nullptr);
  // An element touches the independent nodes its end(s) have weight on: a mass those of its node,
  // the others those of their deflection x_A − x_B.
  for (const Element& e : net_.elements) {
    ends_.push_back(e.kind == ElementKind::Mass
                        ? coords_.weights[index_.at(e.a)]
                        : detail::difference(coords_.weights[index_.at(e.a)], coords_.weights[index_.at(e.b)]));
    for (const auto& [i, w] : ends_.back()) {
      if (!first_element_[i]) first_element_[i] = &e;
      switch (e.kind) {
        case ElementKind::Mass:
          has_mass_[i] = true;
          break;
        case ElementKind::Spring:
          spring_[i] = true;
          break;
        case ElementKind::Damper:
          damper_[i] = true;
          break;
        case ElementKind::Inerter:
          inerter_[i] = true;
          break;
        case ElementKind::Admittance:  // RealisedAdmittances replaced them by their parts
          throw Error(e.loc, "internal error: admittance element '" + e.name + "' was not realised");
      }
    }
  }
  // ---- admittance hook 1: internal states are driven by the deflection, so an admittance
  // element with internal states reads its nodes' displacements like a spring does.
  // Through a lever, "its nodes" are the independent nodes its deflection has weight on.
  for (const detail::AdmittanceRealisation& r : adm_.elements()) {
    adm_ends_.push_back(
        detail::difference(coords_.weights[index_.at(r.element->a)], coords_.weights[index_.at(r.element->b)]));
    if (r.order() == 0) continue;
    for (const auto& [i, w] : adm_ends_.back()) {
      spring_[i] = true;
      if (!first_element_[i]) first_element_[i] = r.element;
    }
  }
}

void Deriver::check_floating() {
  std::vector<bool> reached(names_.size(), false);
  std::deque<size_t> todo;
  for (size_t i = 0; i < names_.size(); ++i)
    if (fixed(i)) reached[i] = true, todo.push_back(i);
  while (!todo.empty()) {
    const size_t i = todo.front();
    todo.pop_front();
    for (size_t k = 0; k < net_.elements.size(); ++k) {
      if (net_.elements[k].kind == ElementKind::Mass || weight(k, i).is_zero()) continue;
      for (const auto& [to, w] : ends_[k])
        if (!reached[to]) reached[to] = true, todo.push_back(to);
    }
    for (const Weights& ends : adm_ends_) {  // admittance hook 2: its internal states link too
      bool touches_i = false;
      for (const auto& [j, w] : ends) touches_i = touches_i || j == i;
      if (touches_i)
        for (const auto& [to, w] : ends)
          if (!reached[to]) reached[to] = true, todo.push_back(to);
    }
  }
  for (size_t i = 0; i < names_.size(); ++i)
    if (!reached[i] && !dependent(i))
      throw Error(node_loc(i), detail::describe_node(net_, names_[i]) +
                                   " is floating: no path through springs, dampers or inerters to ground or the road");
}

void Deriver::classify() {
  cls_.resize(names_.size());
  for (size_t i = 0; i < names_.size(); ++i) {
    if (dependent(i))
      cls_[i] = NodeClass::Dependent;
    else if (names_[i] == "ground")
      cls_[i] = NodeClass::Ground;
    else if (net_.is_road_node(names_[i]))
      cls_[i] = NodeClass::Road;
    else if (has_mass_[i] || inerter_[i])
      cls_[i] = NodeClass::Inertial;
    else if (damper_[i])
      cls_[i] = NodeClass::FirstOrder;
    else
      cls_[i] = NodeClass::SpringOnly;  // floating check: a free node touches some element
  }
}

// A lever of ratio 0 is none (it would lock C to D and leave A–B free); the parser refuses a zero
// default, --set must not reach one either.
void Deriver::lever_conditions() {
  for (const Lever& lv : net_.levers)
    if (!is_a<GiNaC::numeric>(lv.ratio))
      m_.conditions.push_back({lv.ratio, "lever '" + lv.name + "' has ratio " + canonical_string(lv.ratio) + " = 0"});
}

// A displacement is a state only where a spring reads it; otherwise it is cyclic (docs/derivation.md).
void Deriver::choose_states() {
  x_state_.assign(names_.size(), -1);
  v_state_.assign(names_.size(), -1);
  for (size_t i = 0; i < names_.size(); ++i) {
    const bool dynamic = cls_[i] == NodeClass::Inertial || cls_[i] == NodeClass::FirstOrder;
    if (dynamic && spring_[i]) {
      x_state_[i] = static_cast<int>(m_.states.size());
      m_.state_names.push_back("x_" + names_[i]);
      m_.states.emplace_back("x_" + names_[i]);
    }
    if (cls_[i] == NodeClass::Inertial && !inerter_only(i)) {
      v_state_[i] = static_cast<int>(m_.states.size());
      m_.state_names.push_back("v_" + names_[i]);
      m_.states.emplace_back("v_" + names_[i]);
    }
  }
  // ---- admittance hook 3: the internal states, after the node states, in file order.
  for (const detail::AdmittanceRealisation& r : adm_.elements()) {
    internal_.emplace_back();
    internal_first_.push_back(m_.states.size());
    for (const std::string& name : r.state_names) {
      m_.state_names.push_back(name);
      m_.states.emplace_back(name);
      internal_.back().push_back(m_.states.back());
    }
  }
  disp_.assign(names_.size(), std::nullopt);
  vel_.assign(names_.size(), std::nullopt);
  acc_.assign(names_.size(), std::nullopt);
  for (size_t i = 0; i < names_.size(); ++i) {
    if (cls_[i] == NodeClass::Ground) disp_[i] = 0, vel_[i] = 0, acc_[i] = 0;
    if (cls_[i] == NodeClass::Road)
      disp_[i] = road_input(names_[i], 0), vel_[i] = road_input(names_[i], 1), acc_[i] = road_input(names_[i], 2);
    if (x_state_[i] >= 0) disp_[i] = m_.states[static_cast<size_t>(x_state_[i])];
    if (v_state_[i] >= 0) vel_[i] = m_.states[static_cast<size_t>(v_state_[i])];
  }
  for (const symbol& x : m_.states) add_atom(x);
  for (const symbol& u : m_.inputs) add_atom(u);
}

// Placeholders F_e (and K_e) for the springs and dampers whose deflection or relative velocity is
// already known in states and inputs; the others (at eliminated massless nodes, linear by the
// refusals below) get their force as a linear expression once their node is solved.
void Deriver::force_placeholders() {
  const size_t ne = net_.elements.size();
  force_.assign(ne, std::nullopt);
  for (size_t k = 0; k < ne; ++k) {
    const Element& e = net_.elements[k];
    if (e.kind != ElementKind::Spring && e.kind != ElementKind::Damper) continue;
    const bool spring = e.kind == ElementKind::Spring;
    const NodeClass eliminated = spring ? NodeClass::SpringOnly : NodeClass::FirstOrder;
    if (std::any_of(ends_[k].begin(), ends_[k].end(), [&](const auto& jw) { return cls_[jw.first] == eliminated; }))
      continue;
    const symbol F("F_" + e.name);
    add_atom(F);
    force_[k] = F;
    // The relative displacement or velocity as a difference of two states/inputs (a weighted sum
    // behind a lever), never expanded.
    const ex rel = spring ? relative(k, disp_) : relative(k, vel_);
    realise_[F] = e.law.subs(spring ? net_.x == rel : net_.v == rel);
    if (spring) {
      const ex dF = e.law.diff(net_.x);
      if (!free_of(dF, {net_.x})) {
        const symbol K("K_" + e.name);
        add_atom(K);
        realise_[K] = dF.subs(net_.x == rel);
        tangent_[k] = K;
      } else {
        tangent_[k] = dF;
      }
    }
  }
}

/// e as Σ c_m·μ_m: μ_m monomials in the atoms, c_m in normal form (exact cancellation). Expanding
/// is safe here because no force law has been substituted yet. Not polynomial in the atoms (an
/// output dividing by a state, say): e expanded and unchanged otherwise.
ex Deriver::tidy(const ex& e) const {
  const ex x = e.expand();
  if (!polynomial_in_atoms(x)) return x;
  std::map<ex, ex, GiNaC::ex_is_less> terms;
  auto add_term = [&](const ex& t) {
    ex mono = 1, coeff = 1;
    if (is_exactly_a<GiNaC::mul>(t)) {
      for (size_t i = 0; i < t.nops(); ++i) (is_atom_free(t.op(i)) ? coeff : mono) *= t.op(i);
    } else {
      (is_atom_free(t) ? coeff : mono) = t;
    }
    terms[mono] += coeff;
  };
  if (is_exactly_a<GiNaC::add>(x)) {
    for (size_t i = 0; i < x.nops(); ++i) add_term(x.op(i));
  } else {
    add_term(x);
  }
  if (!m_.implicit_blocks.empty()) {
    // Hundreds of terms in an M-form row: one sum built at once, not one copy per added term.
    GiNaC::exvector parts;
    for (const auto& [mono, c] : terms) parts.push_back(c.normal() * mono);
    return GiNaC::add(parts);
  }
  ex out = 0;
  for (const auto& [mono, c] : terms) out += c.normal() * mono;
  return out;
}

/// The final form of a tidy expression: monomials with equal coefficients (up to sign) share that
/// coefficient, −(F_spring + F_damper)/m1 rather than −F_spring/m1 − F_damper/m1, and the
/// placeholders become the laws at the unexpanded deflections. The sign of each shared coefficient
/// is chosen by its canonical text, so the result does not depend on GiNaC's term order.
ex Deriver::present(const ex& tidy_e) const {
  if (!polynomial_in_atoms(tidy_e)) return tidy_e.subs(realise_, GiNaC::subs_options::no_pattern).normal();
  struct Group {
    ex coeff, sum;
  };
  std::vector<Group> groups;
  std::map<std::string, size_t> by_text;
  auto add_term = [&](const ex& t) {
    ex mono = 1, coeff = 1;
    if (is_exactly_a<GiNaC::mul>(t)) {
      for (size_t i = 0; i < t.nops(); ++i) (is_atom_free(t.op(i)) ? coeff : mono) *= t.op(i);
    } else {
      (is_atom_free(t) ? coeff : mono) = t;
    }
    std::string key = canonical_string(coeff);
    if (key.rfind('-', 0) == 0) coeff = -coeff, mono = -mono, key = canonical_string(coeff);
    // An M-form model has rows of hundreds of terms (a = W·r): equal coefficients are found by
    // their canonical text (they are in normal form), not by a normal() of every pair.
    if (!m_.implicit_blocks.empty()) {
      const auto [it, fresh] = by_text.try_emplace(key, groups.size());
      if (fresh)
        groups.push_back({coeff, mono});
      else
        groups[it->second].sum += mono;
      return;
    }
    for (Group& g : groups)
      if ((g.coeff - coeff).normal().is_zero()) {
        g.sum += mono;
        return;
      }
    groups.push_back({coeff, mono});
  };
  if (is_exactly_a<GiNaC::add>(tidy_e)) {
    for (size_t i = 0; i < tidy_e.nops(); ++i) add_term(tidy_e.op(i));
  } else {
    add_term(tidy_e);
  }
  if (!m_.implicit_blocks.empty()) {
    GiNaC::exvector parts;
    for (const Group& g : groups) parts.push_back(g.coeff * g.sum);
    return ex(GiNaC::add(parts)).subs(realise_, GiNaC::subs_options::no_pattern);
  }
  ex out = 0;
  for (const Group& g : groups) out += g.coeff * g.sum;
  return out.subs(realise_, GiNaC::subs_options::no_pattern);
}

}  // namespace detail

namespace {

using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::is_a;

DerivedModel derive_impl(const Network& net, bool with_transfer_functions, const DeriveOptions& options) {
  check_slots_filled(net);  // compose.h: an empty slot, or a one-port with no vehicle around it
  check_is_vehicle(net);
  try {
    // A body's coordinates become nodes carrying its inertias (bodies.h), its points dependent nodes.
    const Network with_bodies = detail::with_body_coordinates(net);
    const detail::RealisedAdmittances adm(with_bodies);
    return detail::Deriver(net, adm, options).run(with_transfer_functions);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // GiNaC's own complaints (a pole at zero deflection, say, for F = k/x): the network cannot be
    // linearised or solved as written.
    throw Error(net.loc, std::string("cannot derive the model: ") + e.what());
  }
}

}  // namespace

DerivedModel derive(const Network& net) { return derive_impl(net, true, {}); }

DerivedModel derive(const Network& net, const DeriveOptions& options) { return derive_impl(net, true, options); }

DerivedModel derive_linear(const Network& net) { return derive_impl(net, false, {}); }

DerivedModel derive_linear(const Network& net, const DeriveOptions& options) {
  return derive_impl(net, false, options);
}

void add_transfer_functions(DerivedModel& m) {
  m.transfer_functions.clear();
  detail::transfer_functions(m);
}

double evaluate(const GiNaC::ex& e, const GiNaC::exmap& values) {
  const ex v = e.subs(values).evalf();
  if (!is_a<GiNaC::numeric>(v))
    throw Error(SourceLoc{"evaluate", 0, 0}, "the expression is not a number: " + canonical_string(v));
  const GiNaC::numeric& n = ex_to<GiNaC::numeric>(v);
  if (!n.is_real()) throw Error(SourceLoc{"evaluate", 0, 0}, "the expression is not real: " + canonical_string(v));
  return n.to_double();
}

}  // namespace isd::synth
