// synth/src/derive.cpp — equations of motion, linearisation, transfer functions and admittances.
// docs/derivation.md explains the method; the comments here say why each step is done as it is.
#include "isd/synth/derive.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace isd::synth {
namespace {

using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::exmap;
using GiNaC::is_a;
using GiNaC::matrix;
using GiNaC::symbol;

enum class NodeClass { Ground, Road, Inertial, FirstOrder, SpringOnly };

std::string str(const ex& e) {
  std::ostringstream o;
  o << e;
  return o.str();
}

/// True when `e` contains none of the symbols in `syms`.
bool free_of(const ex& e, const std::vector<symbol>& syms) {
  return std::none_of(syms.begin(), syms.end(), [&](const symbol& s) { return e.has(s); });
}

/// Solve the square linear system Jac·z = rhs for z (Jac is ∂residual/∂z, rhs = −residual(z = 0)).
std::vector<ex> solve_linear(const matrix& jac, const std::vector<ex>& rhs, const std::vector<symbol>& unknowns) {
  const unsigned n = static_cast<unsigned>(unknowns.size());
  matrix vars(n, 1), b(n, 1);
  for (unsigned i = 0; i < n; ++i) {
    vars(i, 0) = unknowns[i];
    b(i, 0) = rhs[i];
  }
  const matrix z = jac.solve(vars, b);
  std::vector<ex> out(n);
  for (unsigned i = 0; i < n; ++i) out[i] = z(i, 0).normal();
  return out;
}

class Deriver {
 public:
  explicit Deriver(const Network& net) : net_(net) {}

  DerivedModel run() {
    m_.name = net_.name;
    m_.file = net_.file;
    for (const Param& p : net_.params) {
      m_.param_names.push_back(p.name);
      m_.params.push_back(p.symbol);
      m_.param_default.push_back(p.value);
      m_.param_lo.push_back(p.lo ? *p.lo : std::numeric_limits<double>::quiet_NaN());
      m_.param_hi.push_back(p.hi ? *p.hi : std::numeric_limits<double>::quiet_NaN());
    }
    q_ = m_.inputs[0];
    qd_ = m_.inputs[1];
    qdd_ = m_.inputs[2];
    nodes();
    check_floating();
    classify();
    choose_states();
    solve_spring_only();
    solve_first_order();
    solve_inertial();
    state_equations();
    outputs();
    check_symbols();
    linearise();
    transfer_functions();
    return std::move(m_);
  }

 private:
  // ---- nodes and their classes -------------------------------------------------------------
  void nodes() {
    for (const std::string& n : net_.nodes) {
      const size_t i = names_.size();
      index_[n] = i;
      names_.push_back(n);
      X_.emplace_back("X_" + n);
      V_.emplace_back("V_" + n);
      A_.emplace_back("A_" + n);
    }
    const size_t n = names_.size();
    mass_.assign(n, 0);
    has_mass_.assign(n, false);
    inerter_.assign(n, false);
    damper_.assign(n, false);
    spring_.assign(n, false);
    first_element_.assign(n, nullptr);
    for (const Element& e : net_.elements) {
      for (const std::string* end : {&e.a, &e.b}) {
        if (end->empty()) continue;
        const size_t i = index_.at(*end);
        if (!first_element_[i]) first_element_[i] = &e;
        switch (e.kind) {
          case ElementKind::Mass: mass_[i] += e.law, has_mass_[i] = true; break;
          case ElementKind::Spring: spring_[i] = true; break;
          case ElementKind::Damper: damper_[i] = true; break;
          case ElementKind::Inerter: inerter_[i] = true; break;
        }
      }
    }
  }

  SourceLoc node_loc(size_t i) const { return first_element_[i] ? first_element_[i]->loc : net_.loc; }

  bool fixed(size_t i) const { return names_[i] == "ground" || names_[i] == net_.road_node; }

  void check_floating() {
    std::vector<bool> reached(names_.size(), false);
    std::deque<size_t> todo;
    for (size_t i = 0; i < names_.size(); ++i)
      if (fixed(i)) reached[i] = true, todo.push_back(i);
    while (!todo.empty()) {
      const size_t i = todo.front();
      todo.pop_front();
      for (const Element& e : net_.elements) {
        if (e.kind == ElementKind::Mass) continue;
        const size_t a = index_.at(e.a), b = index_.at(e.b);
        for (auto [from, to] : {std::pair{a, b}, std::pair{b, a}})
          if (from == i && !reached[to]) reached[to] = true, todo.push_back(to);
      }
    }
    for (size_t i = 0; i < names_.size(); ++i)
      if (!reached[i])
        throw Error(node_loc(i), "node '" + names_[i] +
                                     "' is floating: no path through springs, dampers or inerters to ground or the road");
  }

  void classify() {
    cls_.resize(names_.size());
    for (size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == "ground") cls_[i] = NodeClass::Ground;
      else if (names_[i] == net_.road_node) cls_[i] = NodeClass::Road;
      else if (has_mass_[i] || inerter_[i]) cls_[i] = NodeClass::Inertial;
      else if (damper_[i]) cls_[i] = NodeClass::FirstOrder;
      else cls_[i] = NodeClass::SpringOnly;  // floating check: a free node touches some element
    }
  }

  // A displacement is a state only where a spring reads it; otherwise it is cyclic (PITFALLS.md).
  void choose_states() {
    x_state_.assign(names_.size(), -1);
    v_state_.assign(names_.size(), -1);
    for (size_t i = 0; i < names_.size(); ++i) {
      const bool dynamic = cls_[i] == NodeClass::Inertial || cls_[i] == NodeClass::FirstOrder;
      if (dynamic && spring_[i]) {
        x_state_[i] = static_cast<int>(m_.states.size());
        m_.state_names.push_back("x_" + names_[i]);
        m_.states.emplace_back("x_" + names_[i]);
      }
      if (cls_[i] == NodeClass::Inertial) {
        v_state_[i] = static_cast<int>(m_.states.size());
        m_.state_names.push_back("v_" + names_[i]);
        m_.states.emplace_back("v_" + names_[i]);
      }
    }
    for (size_t i = 0; i < names_.size(); ++i) {
      if (cls_[i] == NodeClass::Ground) disp_[X_[i]] = 0, vel_[V_[i]] = 0, acc_[A_[i]] = 0;
      if (cls_[i] == NodeClass::Road) disp_[X_[i]] = q_, vel_[V_[i]] = qd_, acc_[A_[i]] = qdd_;
      if (x_state_[i] >= 0) disp_[X_[i]] = m_.states[static_cast<size_t>(x_state_[i])];
      if (v_state_[i] >= 0) vel_[V_[i]] = m_.states[static_cast<size_t>(v_state_[i])];
    }
  }

  // Force of element e on node i (−F on A, +F on B), in the node placeholders X_, V_, A_.
  ex force_on(const Element& e, size_t i) const {
    const size_t a = index_.at(e.a), b = index_.at(e.b);
    ex f;
    switch (e.kind) {
      case ElementKind::Spring: f = e.law.subs(net_.x == X_[a] - X_[b]); break;
      case ElementKind::Damper: f = e.law.subs(net_.v == V_[a] - V_[b]); break;
      case ElementKind::Inerter: f = e.law * (A_[a] - A_[b]); break;
      case ElementKind::Mass: return 0;
    }
    return i == a ? -f : (i == b ? f : ex(0));
  }

  bool law_is_linear(const Element& e) const {
    const symbol& var = e.kind == ElementKind::Spring ? net_.x : net_.v;
    return e.law.diff(var, 2).normal().is_zero();
  }

  std::vector<size_t> nodes_of(NodeClass c) const {
    std::vector<size_t> out;
    for (size_t i = 0; i < names_.size(); ++i)
      if (cls_[i] == c) out.push_back(i);
    return out;
  }

  /// Jacobian and right-hand side of residual(z) = 0, linear in z.
  void linear_system(const std::vector<ex>& residual, const std::vector<symbol>& z, matrix& jac, std::vector<ex>& rhs) {
    const unsigned n = static_cast<unsigned>(z.size());
    jac = matrix(n, n);
    rhs.assign(n, 0);
    exmap zero;
    for (const symbol& s : z) zero[s] = 0;
    for (unsigned r = 0; r < n; ++r) {
      const ex e = residual[r].expand();
      for (unsigned c = 0; c < n; ++c) jac(r, c) = e.diff(z[c]).normal();
      rhs[r] = -e.subs(zero);
    }
  }

  /// det J must not vanish identically; where it depends on parameters it becomes a condition.
  void check_det(const matrix& jac, const std::string& what, const SourceLoc& loc, const std::vector<size_t>& nodes) {
    const ex det = jac.determinant().normal();
    std::string list;
    for (size_t i : nodes) list += (list.empty() ? "'" : ", '") + names_[i] + "'";
    if (det.is_zero()) throw Error(loc, "singular " + what + " matrix: the motion of node(s) " + list + " is not determined");
    if (!is_a<GiNaC::numeric>(det)) m_.conditions.push_back({det, what + " matrix is singular (det = " + str(det) + " = 0)"});
  }

  // Massless nodes touched only by springs: their displacement from the spring balance.
  void solve_spring_only() {
    const std::vector<size_t> S = nodes_of(NodeClass::SpringOnly);
    if (S.empty()) return;
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : S) {
      z.push_back(X_[i]);
      ex r = 0;
      for (const Element& e : net_.elements) {
        if (e.kind != ElementKind::Spring || (e.a != names_[i] && e.b != names_[i])) continue;
        if (!law_is_linear(e))
          throw Error(e.loc, "spring '" + e.name + "' has a nonlinear law at the massless node '" + names_[i] +
                                 "' (its displacement would need an implicit solve; give the node a mass)");
        r += force_on(e, i);
      }
      residual.push_back(r.subs(disp_));
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    check_det(jac, "stiffness", node_loc(S[0]), S);
    const std::vector<ex> sol = solve_linear(jac, rhs, z);
    for (size_t k = 0; k < S.size(); ++k) disp_[X_[S[k]]] = sol[k];
  }

  // Massless nodes with dampers and no inerter: their velocity from the damper/spring balance.
  void solve_first_order() {
    const std::vector<size_t> F = nodes_of(NodeClass::FirstOrder);
    if (F.empty()) return;
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : F) {
      z.push_back(V_[i]);
      ex r = 0;
      for (const Element& e : net_.elements) {
        if (e.kind == ElementKind::Mass || (e.a != names_[i] && e.b != names_[i])) continue;
        if (e.kind == ElementKind::Damper && !law_is_linear(e))
          throw Error(e.loc, "damper '" + e.name + "' has a nonlinear law at the massless node '" + names_[i] +
                                 "' (its velocity would need an implicit solve; give the node a mass)");
        r += force_on(e, i);
      }
      // Known velocities in, unknown ones (other first-order nodes) stay as placeholders.
      residual.push_back(r.subs(disp_).subs(vel_));
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    check_det(jac, "damping", node_loc(F[0]), F);
    const std::vector<ex> sol = solve_linear(jac, rhs, z);
    for (size_t k = 0; k < F.size(); ++k) vel_[V_[F[k]]] = sol[k];
  }

  // Nodes with mass or an inerter: M a = r(x, v, u).
  void solve_inertial() {
    const std::vector<size_t> I = nodes_of(NodeClass::Inertial);
    if (I.empty()) return;
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : I) {
      z.push_back(A_[i]);
      ex r = mass_[i] * A_[i];
      for (const Element& e : net_.elements)
        if (e.kind != ElementKind::Mass && (e.a == names_[i] || e.b == names_[i])) r -= force_on(e, i);
      // Accelerations of ground and road are known; those of inertial nodes are the unknowns.
      exmap known_acc;
      for (const auto& [k, val] : acc_) known_acc[k] = val;
      residual.push_back(r.subs(disp_).subs(vel_).subs(known_acc));
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    check_det(jac, "inertance", net_.loc, I);
    const std::vector<ex> sol = solve_linear(jac, rhs, z);
    for (size_t k = 0; k < I.size(); ++k) acc_[A_[I[k]]] = sol[k];
  }

  void state_equations() {
    m_.rhs.assign(m_.states.size(), 0);
    for (size_t i = 0; i < names_.size(); ++i) {
      if (x_state_[i] >= 0) m_.rhs[static_cast<size_t>(x_state_[i])] = ex(V_[i]).subs(vel_);
      if (v_state_[i] >= 0) m_.rhs[static_cast<size_t>(v_state_[i])] = ex(A_[i]).subs(acc_);
    }
    for (size_t k = 0; k < m_.states.size(); ++k) state_index_[m_.states[k]] = k;
  }

  // ---- outputs ------------------------------------------------------------------------------
  /// d/dt g(x, q, q̇) along the state equations; throws a message if g depends on q̈.
  ex ddt(const ex& g, const SourceLoc& loc, const std::string& what) const {
    if (g.has(qdd_)) throw Error(loc, what + " would need the third derivative of the road profile");
    ex d = g.diff(q_) * qd_ + g.diff(qd_) * qdd_;
    for (size_t k = 0; k < m_.states.size(); ++k) d += g.diff(m_.states[k]) * m_.rhs[k];
    return d.normal();
  }

  ex disp_of(size_t i, const SourceLoc& loc) const {
    auto it = disp_.find(X_[i]);
    if (it == disp_.end())
      throw Error(loc, "disp(" + names_[i] + ") is undefined: no spring depends on the position of node '" + names_[i] +
                           "', so its displacement is a cyclic coordinate and not part of the model");
    return it->second;
  }

  ex vel_of(size_t i, const SourceLoc& loc) const {
    auto it = vel_.find(V_[i]);
    if (it != vel_.end()) return it->second;
    return ddt(disp_of(i, loc), loc, "vel(" + names_[i] + ")");  // spring-only node
  }

  ex acc_of(size_t i, const SourceLoc& loc) const {
    if (cls_[i] == NodeClass::Inertial || cls_[i] == NodeClass::Ground || cls_[i] == NodeClass::Road)
      return ex(A_[i]).subs(acc_);
    return ddt(vel_of(i, loc), loc, "acc(" + names_[i] + ")");
  }

  ex node_value(ObservableKind k, const std::string& node, const SourceLoc& loc) const {
    if (node == "ground" && !index_.count(node)) return 0;  // named in an output but by no element
    const size_t i = index_.at(node);
    switch (k) {
      case ObservableKind::Disp: return disp_of(i, loc);
      case ObservableKind::Vel: return vel_of(i, loc);
      default: return acc_of(i, loc);
    }
  }

  ex force_of(const Element& e, const SourceLoc& loc) const {
    if (e.kind == ElementKind::Mass) return e.law * acc_of(index_.at(e.a), loc);
    const size_t a = index_.at(e.a), b = index_.at(e.b);
    switch (e.kind) {
      case ElementKind::Spring: return e.law.subs(net_.x == disp_of(a, loc) - disp_of(b, loc));
      case ElementKind::Damper: return e.law.subs(net_.v == vel_of(a, loc) - vel_of(b, loc));
      default: return e.law * (acc_of(a, loc) - acc_of(b, loc));
    }
  }

  void outputs() {
    for (const Output& o : net_.outputs) {
      exmap sub;
      for (const auto& [sym, obs] : net_.observables) {
        if (!o.expr.has(sym)) continue;
        if (obs.kind == ObservableKind::Force) {
          const Element* e = net_.find_element(obs.target);
          sub[sym] = force_of(*e, o.loc);
        } else {
          sub[sym] = node_value(obs.kind, obs.target, o.loc);
        }
      }
      m_.output_names.push_back(o.name);
      m_.outputs.push_back(o.expr.subs(sub).normal());
    }
  }

  // rhs and outputs may use states, inputs and parameters only: anything else is a bug here.
  void check_symbols() const {
    std::set<ex, GiNaC::ex_is_less> allowed(m_.states.begin(), m_.states.end());
    allowed.insert(m_.inputs.begin(), m_.inputs.end());
    allowed.insert(m_.params.begin(), m_.params.end());
    auto check = [&](const ex& e, const std::string& where) {
      for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
        if (is_a<symbol>(*it) && !allowed.count(*it))
          throw Error(net_.loc, "internal error: " + where + " depends on '" + str(*it) + "'");
    };
    for (size_t k = 0; k < m_.rhs.size(); ++k) check(m_.rhs[k], "the equation of " + m_.state_names[k]);
    for (size_t k = 0; k < m_.outputs.size(); ++k) check(m_.outputs[k], "output " + m_.output_names[k]);
  }

  // ---- linearisation and transfer functions -------------------------------------------------
  int input_order_of(const ex& e) const {
    if (e.has(qdd_)) return 2;
    if (e.has(qd_)) return 1;
    if (e.has(q_)) return 0;
    return -1;
  }

  bool nonlinear_in_states(const ex& e) const {
    for (const symbol& s : m_.states)
      if (!free_of(e.diff(s), m_.states)) return true;
    return false;
  }

  void linearise() {
    const unsigned n = static_cast<unsigned>(m_.states.size());
    const unsigned ny = static_cast<unsigned>(m_.outputs.size());
    m_.input_order = 0;
    for (const ex& f : m_.rhs) m_.input_order = std::max(m_.input_order, input_order_of(f));
    for (const ex& h : m_.outputs) m_.output_input_order.push_back(input_order_of(h));
    m_.nonlinear = std::any_of(m_.rhs.begin(), m_.rhs.end(), [&](const ex& e) { return nonlinear_in_states(e); }) ||
                   std::any_of(m_.outputs.begin(), m_.outputs.end(), [&](const ex& e) { return nonlinear_in_states(e); });
    exmap zero;
    for (const symbol& s : m_.states) zero[s] = 0;
    for (const symbol& u : m_.inputs) zero[u] = 0;
    auto jac = [&](const std::vector<ex>& f, const std::vector<symbol>& by) {
      matrix J(static_cast<unsigned>(f.size()), static_cast<unsigned>(by.size()));
      for (unsigned r = 0; r < f.size(); ++r)
        for (unsigned c = 0; c < by.size(); ++c) J(r, c) = f[r].diff(by[c]).subs(zero).normal();
      return J;
    };
    const std::vector<symbol> inputs(m_.inputs.begin(), m_.inputs.end());
    m_.A = n ? jac(m_.rhs, m_.states) : matrix(0, 0);
    m_.B = jac(m_.rhs, inputs);
    m_.C = jac(m_.outputs, m_.states);
    m_.D = jac(m_.outputs, inputs);
    (void)ny;
  }

  // H(s) = C (sI − A)⁻¹ (B0 + B1 s + B2 s²) + D0 + D1 s + D2 s², since Q̇ = sQ and Q̈ = s²Q.
  void transfer_functions() {
    const unsigned n = static_cast<unsigned>(m_.states.size());
    const ex& s = m_.s;
    // With M = sI − A (each row of [M | B(s)] first multiplied by the lcm of its denominators, so
    // every determinant below is of a polynomial matrix) the bordered determinant gives
    //   c M⁻¹ b = −det [[M, b], [c, 0]] / det M,
    // one determinant per output instead of a rational solve: GiNaC's matrix::solve on the rational
    // sI − A spends minutes in polynomial gcds already for the 4-state parallel ISD.
    matrix M(n, n);
    std::vector<ex> bs(n);
    for (unsigned r = 0; r < n; ++r) {
      for (unsigned c = 0; c < n; ++c) M(r, c) = ((r == c ? s : ex(0)) - m_.A(r, c)).normal();
      bs[r] = (m_.B(r, 0) + m_.B(r, 1) * s + m_.B(r, 2) * s * s).normal();
      ex l = bs[r].denom();
      for (unsigned c = 0; c < n; ++c) l = GiNaC::lcm(l, M(r, c).denom());
      for (unsigned c = 0; c < n; ++c) M(r, c) = (M(r, c) * l).normal();
      bs[r] = (bs[r] * l).normal();
    }
    const ex den = n > 0 ? determinant(M) : ex(1);
    for (unsigned k = 0; k < m_.outputs.size(); ++k) {
      ex h = m_.D(k, 0) + m_.D(k, 1) * s + m_.D(k, 2) * s * s;
      bool any = false;
      for (unsigned c = 0; c < n; ++c) any = any || !m_.C(k, c).is_zero();
      if (any) {
        matrix bordered(n + 1, n + 1);
        for (unsigned r = 0; r < n; ++r) {
          for (unsigned c = 0; c < n; ++c) bordered(r, c) = M(r, c);
          bordered(r, n) = bs[r];
        }
        // The output row is scaled like the others, so the bordered matrix is polynomial too.
        ex lc = 1;
        for (unsigned c = 0; c < n; ++c) lc = GiNaC::lcm(lc, m_.C(k, c).normal().denom());
        for (unsigned c = 0; c < n; ++c) bordered(n, c) = (m_.C(k, c) * lc).normal();
        h -= determinant(bordered) / (den * lc);
      }
      m_.transfer_functions.push_back(h.normal());
    }
  }

  /// GiNaC's automatic choice (minor expansion with memoised minors for these sparse polynomial
  /// matrices) measured faster here than fraction-free Bareiss elimination, whose exact
  /// multivariate divisions dominate.
  static ex determinant(const matrix& m) { return m.determinant(); }

  const Network& net_;
  DerivedModel m_;
  symbol q_, qd_, qdd_;
  std::map<std::string, size_t> index_;
  std::vector<std::string> names_;
  std::vector<symbol> X_, V_, A_;  ///< placeholders: displacement, velocity, acceleration per node
  std::vector<ex> mass_;
  std::vector<bool> has_mass_, inerter_, damper_, spring_;
  std::vector<const Element*> first_element_;
  std::vector<NodeClass> cls_;
  std::vector<int> x_state_, v_state_;
  exmap disp_, vel_, acc_;  ///< placeholder → its value in states, inputs, parameters
  std::map<ex, size_t, GiNaC::ex_is_less> state_index_;
};

}  // namespace

DerivedModel derive(const Network& net) {
  try {
    return Deriver(net).run();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // GiNaC's own complaints (a pole at zero deflection, say, for F = k/x): the network cannot be
    // linearised or solved as written.
    throw Error(net.loc, std::string("cannot derive the model: ") + e.what());
  }
}

GiNaC::ex admittance(const Network& net, const std::string& a, const std::string& b, const GiNaC::symbol& s) {
  const SourceLoc where{net.file, 0, 0};
  for (const std::string* n : {&a, &b})
    if (!net.has_node(*n)) throw Error(where, "admittance: '" + *n + "' is not a node of network '" + net.name + "'");
  if (a == b) throw Error(where, "admittance: the two port nodes must differ (both are '" + a + "')");
  // The component of a, through elements other than masses (masses are removed).
  std::map<std::string, size_t> idx;
  std::vector<std::string> comp{a};
  idx[a] = 0;
  for (size_t k = 0; k < comp.size(); ++k)
    for (const Element& e : net.elements) {
      if (e.kind == ElementKind::Mass) continue;
      for (auto [from, to] : {std::pair{&e.a, &e.b}, std::pair{&e.b, &e.a}})
        if (*from == comp[k] && !idx.count(*to)) idx[*to] = comp.size(), comp.push_back(*to);
    }
  if (!idx.count(b))
    throw Error(where, "admittance: no element path between '" + a + "' and '" + b + "' (the port is open)");
  try {
    // Nodal admittance matrix, ordered a, b, internal nodes.
    std::vector<std::string> order{a, b};
    for (const std::string& n : comp)
      if (n != a && n != b) order.push_back(n);
    std::map<std::string, unsigned> pos;
    for (unsigned i = 0; i < order.size(); ++i) pos[order[i]] = i;
    const unsigned N = static_cast<unsigned>(order.size());
    matrix Y(N, N);
    for (const Element& e : net.elements) {
      if (e.kind == ElementKind::Mass || !idx.count(e.a)) continue;
      ex y;
      if (e.kind == ElementKind::Spring) y = e.law.diff(net.x).subs(net.x == 0) / s;
      else if (e.kind == ElementKind::Damper) y = e.law.diff(net.v).subs(net.v == 0);
      else y = e.law * s;
      const unsigned i = pos.at(e.a), j = pos.at(e.b);
      Y(i, i) += y;
      Y(j, j) += y;
      Y(i, j) -= y;
      Y(j, i) -= y;
    }
    // Kron reduction onto {a, b}: Y_aa − Y_ai Y_ii⁻¹ Y_ia (the internal nodes carry no external force).
    ex result = Y(0, 0);
    const unsigned ni = N - 2;
    if (ni > 0) {
      matrix Yii(ni, ni), Yia(ni, 1), vars(ni, 1);
      for (unsigned r = 0; r < ni; ++r) {
        for (unsigned c = 0; c < ni; ++c) Yii(r, c) = Y(r + 2, c + 2);
        Yia(r, 0) = Y(r + 2, 0);
        vars(r, 0) = symbol();
      }
      if (Yii.determinant().normal().is_zero())
        throw Error(where, "admittance: the internal nodes between '" + a + "' and '" + b + "' are not determined");
      const matrix Z = Yii.solve(vars, Yia);
      for (unsigned r = 0; r < ni; ++r) result -= Y(0, r + 2) * Z(r, 0);
    }
    return result.normal();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(where, std::string("admittance: ") + e.what());
  }
}

double evaluate(const GiNaC::ex& e, const GiNaC::exmap& values) {
  const ex v = e.subs(values).evalf();
  if (!is_a<GiNaC::numeric>(v)) throw Error(SourceLoc{"evaluate", 0, 0}, "the expression is not a number: " + str(v));
  const GiNaC::numeric& n = ex_to<GiNaC::numeric>(v);
  if (!n.is_real()) throw Error(SourceLoc{"evaluate", 0, 0}, "the expression is not real: " + str(v));
  return n.to_double();
}

}  // namespace isd::synth
