// synth/src/derive_outputs.cpp — the Deriver's last steps (deriver.h): every output as an expression
// in states, inputs and parameters — a node's displacement, velocity or acceleration (d/dt along the
// state equations where a node has no state of its own), an element's, lever's or admittance
// element's force — and the check that nothing else is left in them. docs/derivation.md explains
// the method.
#include "deriver.h"

#include "bodies.h"

#include <algorithm>
#include <set>
#include <string>

namespace isd::synth::detail {

// ---- outputs ------------------------------------------------------------------------------
/// d/dt of a tidy g(x, q, q̇, F) along the state equations; throws a message if g depends on q̈.
/// A spring force changes as dF/dt = K·(v_A − v_B), K its tangent stiffness.
ex Deriver::ddt(const ex& g, const SourceLoc& loc, const std::string& what) const {
  ex d = 0;
  for (size_t r = 0; r * 3 < m_.inputs.size() && r < std::max<size_t>(net_.roads.size(), 1); ++r) {
    const symbol &q = m_.inputs[3 * r], &qd = m_.inputs[3 * r + 1], &qdd = m_.inputs[3 * r + 2];
    if (g.has(qdd)) throw Error(loc, what + " would need the third derivative of the road profile");
    d += g.diff(q) * qd + g.diff(qd) * qdd;
  }
  for (const symbol& f : force_sym_)
    if (g.has(f)) throw Error(loc, what + " would need the derivative of a white-noise force input");
  for (size_t k = 0; k < m_.states.size(); ++k) d += g.diff(m_.states[k]) * rhs_atoms_[k];
  for (size_t k = 0; k < net_.elements.size(); ++k) {
    const Element& e = net_.elements[k];
    if (!force_[k] || !is_a<symbol>(*force_[k]) || !g.has(*force_[k])) continue;
    // Only spring forces reach here: velocities of massless nodes read springs, not dampers.
    if (e.kind != ElementKind::Spring || g.diff(ex_to<symbol>(*force_[k])).has(*force_[k]))
      throw Error(loc, "internal error: " + what + " differentiates the force of '" + e.name + "'");
    d += g.diff(ex_to<symbol>(*force_[k])) * tangent_.at(k) * relative(k, vel_);
  }
  for (const auto& [k, K] : tangent_)
    if (g.has(K))
      throw Error(loc, "internal error: " + what + " differentiates the stiffness of '" + net_.elements[k].name + "'");
  return tidy(d);
}

// A node a lever ties to others reads the weighted motion of the independent nodes.
ex Deriver::disp_of(size_t i, const SourceLoc& loc) const {
  if (dependent(i)) return weigh(coords_.weights[i], [&](size_t j) { return disp_of(j, loc); });
  if (!disp_[i])
    throw Error(loc, "disp(" + names_[i] + ") is undefined: no spring depends on the position of " +
                         detail::describe_node(net_, names_[i]) +
                         ", so its displacement is a cyclic coordinate and not part of the model");
  return *disp_[i];
}

ex Deriver::vel_of(size_t i, const SourceLoc& loc) const {
  if (dependent(i)) return weigh(coords_.weights[i], [&](size_t j) { return vel_of(j, loc); });
  if (vel_[i]) return *vel_[i];
  return ddt(disp_of(i, loc), loc, "vel(" + names_[i] + ")");  // spring-only node
}

ex Deriver::acc_of(size_t i, const SourceLoc& loc) const {
  if (dependent(i)) return weigh(coords_.weights[i], [&](size_t j) { return acc_of(j, loc); });
  if (acc_[i]) return *acc_[i];  // inertial, ground, road
  return ddt(vel_of(i, loc), loc, "acc(" + names_[i] + ")");
}

ex Deriver::node_value(ObservableKind k, const std::string& node, const SourceLoc& loc) const {
  if (node == "ground" && !index_.count(node)) return 0;  // named in an output but by no element
  const size_t i = index_.at(node);
  switch (k) {
    case ObservableKind::Disp:
      return disp_of(i, loc);
    case ObservableKind::Vel:
      return vel_of(i, loc);
    default:
      return acc_of(i, loc);
  }
}

/// ---- admittance hook 4: Σ of the generalised internal forces −w·F_sp (F_sp = z₁, w the weight of
/// the element's deflection on independent node i): a known term of i's balance, whatever its class.
ex Deriver::internal_force(size_t i) const {
  ex f = 0;
  for (size_t k = 0; k < internal_.size(); ++k) {
    if (internal_[k].empty()) continue;
    for (const auto& [j, w] : adm_ends_[k])
      if (j == i) f -= w * internal_[k][0];
  }
  return f;
}

/// ---- admittance hook 6: force(NAME) of an admittance element is the sum of its parts' forces.
ex Deriver::admittance_force(const detail::AdmittanceRealisation& r, const SourceLoc& loc) const {
  ex f = 0;
  for (size_t p : r.parts) f += force_of(net_.elements[p], loc);
  const size_t k = static_cast<size_t>(&r - adm_.elements().data());
  if (!internal_[k].empty()) f += internal_[k][0];
  return f;
}

ex Deriver::force_of(const Element& e, const SourceLoc& loc) const {
  if (e.kind == ElementKind::Mass) return e.law * acc_of(index_.at(e.a), loc);
  if (e.kind == ElementKind::Inerter) return e.law * (acc_of(index_.at(e.a), loc) - acc_of(index_.at(e.b), loc));
  const size_t k = static_cast<size_t>(&e - net_.elements.data());
  return *force_[k];
}

/// force(LEVER) is F_CD, the force of the load on its C–D side in the element convention (the
/// lever acts on C as +F_CD, on D as −F_CD, on A as −n·F_CD, on B as +n·F_CD). It is read from the
/// balance of the lever's dependent node, m·a = (the lever's force) + Σ (element forces).
ex Deriver::force_of(const Lever& lv, const SourceLoc& loc) const {
  size_t i = 0;
  while (coords_.lever_of[i] != static_cast<int>(&lv - net_.levers.data())) ++i;
  for (const Lever& other : net_.levers)
    if (&other != &lv)
      for (const std::string* n : {&other.a, &other.b, &other.c, &other.d})
        if (*n == names_[i])
          throw Error(loc, "force(" + lv.name + ") is not available: lever '" + other.name + "' also acts on node '" +
                               names_[i] + "', which lever '" + lv.name +
                               "' makes dependent; use force() of the elements on its C–D side instead");
  ex balance = 0;  // m·a − Σ element forces on the node
  for (const Element& e : net_.elements) {
    if (e.kind == ElementKind::Mass && e.a == names_[i]) balance += e.law * acc_of(i, loc);
    if (e.kind != ElementKind::Mass && (e.a == names_[i] || e.b == names_[i]))
      balance -= signed_force(e, names_[i], force_of(e, loc));
  }
  for (size_t k = 0; k < internal_.size(); ++k) {  // admittance elements' internal forces F_sp = z₁
    const Element& e = *adm_.elements()[k].element;
    if (!internal_[k].empty() && (e.a == names_[i] || e.b == names_[i]))
      balance -= signed_force(e, names_[i], internal_[k][0]);
  }
  if (names_[i] == lv.c) return balance;
  if (names_[i] == lv.d) return -balance;
  return (names_[i] == lv.a ? -balance : balance) / lv.ratio;
}

void Deriver::outputs() {
  for (const Output& o : net_.outputs) {
    exmap sub;
    for (const auto& [sym, obs] : net_.observables) {
      if (!o.expr.has(sym)) continue;
      if (obs.kind == ObservableKind::Force) {
        if (const detail::AdmittanceRealisation* r = adm_.find(obs.target)) {
          sub[sym] = admittance_force(*r, o.loc);
          continue;
        }
        const Element* e = net_.find_element(obs.target);
        sub[sym] = e ? force_of(*e, o.loc) : force_of(*lever(obs.target), o.loc);
      } else {
        sub[sym] = node_value(obs.kind, obs.target, o.loc);
      }
    }
    m_.output_names.push_back(o.name);
    m_.outputs.push_back(present(tidy(o.expr.subs(sub, GiNaC::subs_options::no_pattern))));
  }
}

// rhs and outputs may use states, inputs and parameters only: anything else is a bug here.
void Deriver::check_symbols() const {
  std::set<ex, GiNaC::ex_is_less> allowed(m_.states.begin(), m_.states.end());
  allowed.insert(m_.inputs.begin(), m_.inputs.end());
  allowed.insert(m_.params.begin(), m_.params.end());
  for (const ImplicitBlock& b : m_.implicit_blocks)
    for (unsigned r = 0; r < b.inverse.rows(); ++r)
      for (unsigned c = 0; c < b.inverse.cols(); ++c) allowed.insert(b.inverse(r, c));
  auto check = [&](const ex& e, const std::string& where) {
    for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
      if (is_a<symbol>(*it) && !allowed.count(*it))
        throw Error(net_.loc, "internal error: " + where + " depends on '" + canonical_string(*it) + "'");
  };
  for (size_t k = 0; k < m_.rhs.size(); ++k) check(m_.rhs[k], "the equation of " + m_.state_names[k]);
  for (size_t k = 0; k < m_.outputs.size(); ++k) check(m_.outputs[k], "output " + m_.output_names[k]);
}

}  // namespace isd::synth::detail
