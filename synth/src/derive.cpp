// synth/src/derive.cpp — from a network to its equations of motion: node classes, states, the
// solved balances and the outputs. The linearisation and transfer functions are linearise.cpp's,
// the port admittance admittance.cpp's.
// docs/derivation.md explains the method; the comments here say why each step is done as it is.
#include "isd/synth/derive.h"
#include "isd/synth/derive_linear.h"

#include "admittance_element.h"
#include "bodies.h"
#include "derive_internal.hpp"
#include "isd/synth/compose.h"
#include "isd/synth/progress.h"
#include "network_limits.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

namespace isd::synth {
namespace {

using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::exmap;
using GiNaC::is_a;
using GiNaC::is_exactly_a;
using GiNaC::matrix;
using GiNaC::symbol;

/// Dependent: a node a lever ties to others (levers.cpp); the other classes are those of the
/// independent nodes, the generalised coordinates.
enum class NodeClass { Ground, Road, Inertial, FirstOrder, SpringOnly, Dependent };

using detail::free_of;
using detail::Weights;

// How the element forces stay factored (docs/derivation.md, "Force placeholders"):
// every spring and damper between two nodes whose displacement (spring) or velocity (damper) is
// known in states and inputs gets a placeholder symbol F_e for its force, and every nonlinear spring
// one more, K_e, for its tangent stiffness dF/dx. The node balances are solved with those
// placeholders: all quantities are then polynomials in the *atoms* (states, q, q̇, q̈, F_e, K_e) with
// coefficients rational in the parameters, which can be expanded and collected safely (expanding
// never touches a force law) and whose coefficients alone are brought to normal form. Only at the
// end are the placeholders replaced by the laws at the deflection x_A − x_B kept as a difference,
// without expand(): the cubic spring stays eps*k3*(x_sprung - x_unsprung)^3, one term, instead of
// eight monomials that cancel when x_sprung ≈ x_unsprung.
class Deriver {
 public:
  /// `adm` holds `source` with its admittance elements realised (admittance_element.h): the
  /// Deriver works on adm.network(), in which their parts b∞, c, k are ordinary elements.
  Deriver(const Network& source, const detail::RealisedAdmittances& adm)
      : source_(source), adm_(adm), net_(adm.network()) {}

  DerivedModel run(bool with_transfer_functions) {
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
    check_symbols();
    m_.conditions.insert(m_.conditions.end(), adm_.conditions().begin(), adm_.conditions().end());
    step("the linearisation");
    detail::linearise(m_);
    step("the transfer functions");
    if (with_transfer_functions) detail::transfer_functions(m_);
    return std::move(m_);
  }

 private:
  // ---- inputs (issue #16): every road's q, q̇, q̈ and every force, in file order ------------------
  void inputs() {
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

  /// The symbols q, q̇, q̈ of the road at node `n`.
  const symbol& road_input(const std::string& n, int derivative) const {
    return m_.inputs[3 * road_index_.at(n) + static_cast<size_t>(derivative)];
  }

  // A white-noise force needs inertia where it acts: on a massless node it would set a velocity or
  // a displacement to white noise (no finite variance).
  void check_forces() const {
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
  ex input_force(size_t i) const {
    ex f = 0;
    for (size_t k = 0; k < net_.forces.size(); ++k)
      for (const auto& [j, w] : coords_.weights[index_.at(net_.forces[k].node)])
        if (j == i) f += w * force_sym_[k];
    return f;
  }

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

  SourceLoc node_loc(size_t i) const { return first_element_[i] ? first_element_[i]->loc : net_.loc; }

  bool fixed(size_t i) const { return names_[i] == "ground" || net_.is_road_node(names_[i]); }
  bool dependent(size_t i) const { return coords_.lever_of[i] >= 0 || coords_.point[i]; }

  /// Σ w_j·value(j) over the weights w.
  template <class F>
  static ex weigh(const Weights& w, F value) {
    ex sum = 0;
    for (const auto& [j, wj] : w) sum += wj * value(j);
    return sum;
  }

  /// The weight of element k on independent node i (0 when it does not touch i). The generalised
  /// force of an element of force F on i is −weight·F (virtual work: F acts on A as −F, on B as +F).
  ex weight(size_t k, size_t i) const {
    for (const auto& [j, w] : ends_[k])
      if (j == i) return w;
    return 0;
  }

  void check_floating() {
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
        throw Error(node_loc(i),
                    detail::describe_node(net_, names_[i]) +
                        " is floating: no path through springs, dampers or inerters to ground or the road");
  }

  void classify() {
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
  void lever_conditions() {
    for (const Lever& lv : net_.levers)
      if (!is_a<GiNaC::numeric>(lv.ratio))
        m_.conditions.push_back({lv.ratio, "lever '" + lv.name + "' has ratio " + canonical_string(lv.ratio) + " = 0"});
  }

  /// A massless node touched only by inerters: nothing reads its velocity (no damper), so a state
  /// v_n would be a cyclic coordinate, an eigenvalue 0 of A. Its acceleration still joins M a = r;
  /// its velocity is algebraic, Σ b·(V_n − V_j) = 0 (the inerter balance integrated once).
  bool inerter_only(size_t i) const {
    return cls_[i] == NodeClass::Inertial && !has_mass_[i] && !spring_[i] && !damper_[i];
  }

  // The states are known before any symbolic solve: a model over the limit is refused here, before
  // the work that grows with it (network_limits.h).
  void check_state_count() const {
    const size_t limit = detail::limits().states;
    if (m_.states.size() > limit)
      throw Error(net_.loc, "the model of '" + net_.name + "' would have " + std::to_string(m_.states.size()) +
                                " states, more than the limit of " + std::to_string(limit) +
                                "; set ISD_MAX_STATES to allow more");
  }

  // The derivation's cost grows with about the 2.4th power of the state count (a 300-mass chain,
  // 600 states, takes tens of seconds, and its emission far longer): a large model is announced, and
  // its progress shown.
  void announce_large_model() {
    if (m_.states.size() < kLargeStateCount) return;
    detail::notify("deriving '" + net_.name + "' with " + std::to_string(m_.states.size()) +
                   " states: this may take a minute or more");
    start_heartbeat("the forces");
  }

  void start_heartbeat(const std::string& first_step) {
    if (!heartbeat_)
      heartbeat_ = std::make_unique<detail::Heartbeat>("deriving '" + net_.name + "'", std::chrono::seconds(10));
    step(first_step);
  }

  void step(const std::string& what) {
    if (heartbeat_) heartbeat_->step(what);
  }

  // The symbolic inverse of a coupled inertance block (inerters between neighbouring masses) grows
  // very fast with its size: say so before it starts, and how far it is while it runs.
  void announce_slow_block(const matrix& jac) {
    size_t largest = 0;
    for (const std::vector<unsigned>& idx : blocks(jac)) largest = std::max(largest, idx.size());
    if (largest < kSlowInertanceBlock) return;
    detail::notify("deriving '" + net_.name + "' with a coupled inertance block of " + std::to_string(largest) +
                   " nodes: this may take minutes");
    start_heartbeat("the inertance block");
  }

  // A displacement is a state only where a spring reads it; otherwise it is cyclic (docs/derivation.md).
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
    for (const symbol& x : m_.states) atoms_.append(x);
    for (const symbol& u : m_.inputs) atoms_.append(u);
  }

  // Placeholders F_e (and K_e) for the springs and dampers whose deflection or relative velocity is
  // already known in states and inputs; the others (at eliminated massless nodes, linear by the
  // refusals below) get their force as a linear expression once their node is solved.
  void force_placeholders() {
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
      atoms_.append(F);
      force_[k] = F;
      // The relative displacement or velocity as a difference of two states/inputs (a weighted sum
      // behind a lever), never expanded.
      const ex rel = spring ? relative(k, disp_) : relative(k, vel_);
      realise_[F] = e.law.subs(spring ? net_.x == rel : net_.v == rel);
      if (spring) {
        const ex dF = e.law.diff(net_.x);
        if (!free_of(dF, {net_.x})) {
          const symbol K("K_" + e.name);
          atoms_.append(K);
          realise_[K] = dF.subs(net_.x == rel);
          tangent_[k] = K;
        } else {
          tangent_[k] = dF;
        }
      }
    }
  }

  bool is_atom_free(const ex& e) const {
    for (const ex& a : atoms_)
      if (e.has(a)) return false;
    return true;
  }

  /// e as Σ c_m·μ_m: μ_m monomials in the atoms, c_m in normal form (exact cancellation). Expanding
  /// is safe here because no force law has been substituted yet. Not polynomial in the atoms (an
  /// output dividing by a state, say): e expanded and unchanged otherwise.
  ex tidy(const ex& e) const {
    const ex x = e.expand();
    if (!x.is_polynomial(atoms_)) return x;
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
    ex out = 0;
    for (const auto& [mono, c] : terms) out += c.normal() * mono;
    return out;
  }

  /// The final form of a tidy expression: monomials with equal coefficients (up to sign) share that
  /// coefficient, −(F_spring + F_damper)/m1 rather than −F_spring/m1 − F_damper/m1, and the
  /// placeholders become the laws at the unexpanded deflections. The sign of each shared coefficient
  /// is chosen by its canonical text, so the result does not depend on GiNaC's term order.
  ex present(const ex& tidy_e) const {
    if (!tidy_e.is_polynomial(atoms_)) return tidy_e.subs(realise_, GiNaC::subs_options::no_pattern).normal();
    struct Group {
      ex coeff, sum;
    };
    std::vector<Group> groups;
    auto add_term = [&](const ex& t) {
      ex mono = 1, coeff = 1;
      if (is_exactly_a<GiNaC::mul>(t)) {
        for (size_t i = 0; i < t.nops(); ++i) (is_atom_free(t.op(i)) ? coeff : mono) *= t.op(i);
      } else {
        (is_atom_free(t) ? coeff : mono) = t;
      }
      if (canonical_string(coeff).rfind('-', 0) == 0) coeff = -coeff, mono = -mono;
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
    ex out = 0;
    for (const Group& g : groups) out += g.coeff * g.sum;
    return out.subs(realise_, GiNaC::subs_options::no_pattern);
  }

  static ex signed_force(const Element& e, const std::string& node, const ex& f) { return e.a == node ? -f : f; }

  /// Element k's deflection (values = disp_) or relative velocity (vel_) over independent nodes.
  ex relative(size_t k, const std::vector<std::optional<ex>>& values) const {
    return weigh(ends_[k], [&](size_t j) { return *values[j]; });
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
      rhs[r] = -e.subs(zero, GiNaC::subs_options::no_pattern);
    }
  }

  /// The connected blocks of jac (rows and columns joined by a non-zero entry), each sorted. A
  /// chain of masses each coupled only to its own massless node (series inerter–damper links) has
  /// 2×2 blocks: solving, inverting and taking determinants block by block costs the blocks' sizes,
  /// where GiNaC's elimination on the whole matrix grows far faster than its size.
  static std::vector<std::vector<unsigned>> blocks(const matrix& jac) {
    const unsigned n = jac.rows();
    std::vector<unsigned> root(n);
    for (unsigned i = 0; i < n; ++i) root[i] = i;
    std::function<unsigned(unsigned)> find = [&](unsigned i) { return root[i] == i ? i : root[i] = find(root[i]); };
    for (unsigned r = 0; r < n; ++r)
      for (unsigned c = 0; c < n; ++c)
        if (!jac(r, c).is_zero()) root[find(r)] = find(c);
    std::map<unsigned, std::vector<unsigned>> by_root;
    for (unsigned i = 0; i < n; ++i) by_root[find(i)].push_back(i);
    std::vector<std::vector<unsigned>> out;
    for (auto& [r, members] : by_root) out.push_back(std::move(members));
    std::sort(out.begin(), out.end());
    return out;
  }

  static matrix sub_matrix(const matrix& jac, const std::vector<unsigned>& idx) {
    const unsigned k = static_cast<unsigned>(idx.size());
    matrix out(k, k);
    for (unsigned r = 0; r < k; ++r)
      for (unsigned c = 0; c < k; ++c) out(r, c) = jac(idx[r], idx[c]);
    return out;
  }

  /// z = Jac⁻¹·rhs with the parameter-only inverse in normal form and each z tidy: the atoms never
  /// enter a gcd computation. Block by block (blocks()): the inverse of a block-diagonal matrix is
  /// that of its blocks, so the result is the same.
  std::vector<ex> solve(const matrix& jac, const std::vector<ex>& rhs) const {
    std::vector<ex> z(jac.rows());
    for (const std::vector<unsigned>& idx : blocks(jac)) {
      const matrix inv = sub_matrix(jac, idx).inverse();
      for (unsigned r = 0; r < idx.size(); ++r) {
        ex sum = 0;
        for (unsigned c = 0; c < idx.size(); ++c) sum += inv(r, c).normal() * rhs[idx[c]];
        z[idx[r]] = tidy(sum);
      }
    }
    return z;
  }

  /// det J must not vanish identically; where it depends on parameters it becomes a condition.
  /// det J is the product of its blocks' determinants; expanded, as the whole determinant was,
  /// unless that would multiply out many factors (a 2^n-term polynomial for n two-term blocks).
  void check_det(const matrix& jac, const std::string& what, const SourceLoc& loc, const std::vector<size_t>& nodes) {
    ex det = 1;
    size_t terms = 1;
    for (const std::vector<unsigned>& idx : blocks(jac)) {
      const ex d = sub_matrix(jac, idx).determinant().normal();
      det = det * d;
      terms *= is_exactly_a<GiNaC::add>(d) ? d.nops() : 1;
    }
    constexpr size_t kMaxExpandedTerms = 256;
    if (terms <= kMaxExpandedTerms) det = det.expand().normal();
    std::string list;
    for (size_t i : nodes) list += (list.empty() ? "'" : ", '") + names_[i] + "'";
    if (det.is_zero())
      throw Error(loc, "singular " + what + " matrix: the motion of node(s) " + list + " is not determined");
    if (!is_a<GiNaC::numeric>(det))
      m_.conditions.push_back({det, what + " matrix is singular (det = " + canonical_string(det) + " = 0)"});
  }

  // Massless nodes touched only by springs: their displacement from the spring balance.
  void solve_spring_only() {
    const std::vector<size_t> S = nodes_of(NodeClass::SpringOnly);
    if (S.empty()) return;
    // Unknown displacements are the placeholders X_, known ones their states or inputs.
    auto X = [&](size_t j) { return cls_[j] == NodeClass::SpringOnly ? ex(X_[j]) : *disp_[j]; };
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : S) {
      z.push_back(X_[i]);
      ex r = 0;
      for (size_t k = 0; k < net_.elements.size(); ++k) {
        const Element& e = net_.elements[k];
        const ex w = weight(k, i);
        if (e.kind != ElementKind::Spring || w.is_zero()) continue;
        if (!law_is_linear(e))
          throw Error(e.loc, "spring '" + e.name + "' has a nonlinear law at the massless node '" + names_[i] +
                                 "' (its displacement would need an implicit solve; give the node a mass)");
        r -= w * e.law.subs(net_.x == weigh(ends_[k], X));
      }
      residual.push_back(r + internal_force(i));
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    check_det(jac, "stiffness", node_loc(S[0]), S);
    const std::vector<ex> sol = solve(jac, rhs);
    for (size_t k = 0; k < S.size(); ++k) disp_[S[k]] = sol[k];
    for (size_t k = 0; k < net_.elements.size(); ++k) {
      const Element& e = net_.elements[k];
      if (e.kind == ElementKind::Spring && !force_[k]) force_[k] = tidy(e.law.subs(net_.x == relative(k, disp_)));
    }
  }

  // Massless nodes with dampers and no inerter: their velocity from the damper/spring balance.
  void solve_first_order() {
    const std::vector<size_t> F = nodes_of(NodeClass::FirstOrder);
    if (F.empty()) return;
    auto V = [&](size_t j) { return cls_[j] == NodeClass::FirstOrder ? ex(V_[j]) : *vel_[j]; };
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : F) {
      z.push_back(V_[i]);
      ex r = 0;
      for (size_t k = 0; k < net_.elements.size(); ++k) {
        const Element& e = net_.elements[k];
        const ex w = weight(k, i);
        if (e.kind == ElementKind::Mass || w.is_zero()) continue;
        if (e.kind == ElementKind::Damper) {
          if (!law_is_linear(e))
            throw Error(e.loc, "damper '" + e.name + "' has a nonlinear law at the massless node '" + names_[i] +
                                   "' (its velocity would need an implicit solve; give the node a mass)");
          r -= w * e.law.subs(net_.v == weigh(ends_[k], V));
        } else {
          r -= w * *force_[k];  // a spring: first-order nodes have no inerter
        }
      }
      residual.push_back(r + internal_force(i));
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    check_det(jac, "damping", node_loc(F[0]), F);
    const std::vector<ex> sol = solve(jac, rhs);
    for (size_t k = 0; k < F.size(); ++k) vel_[F[k]] = sol[k];
    for (size_t k = 0; k < net_.elements.size(); ++k) {
      const Element& e = net_.elements[k];
      if (e.kind == ElementKind::Damper && !force_[k]) force_[k] = tidy(e.law.subs(net_.v == relative(k, vel_)));
    }
  }

  // Nodes with mass or an inerter: M a = r(x, v, u).
  void solve_inertial() {
    const std::vector<size_t> I = nodes_of(NodeClass::Inertial);
    if (I.empty()) return;
    auto A = [&](size_t j) { return cls_[j] == NodeClass::Inertial ? ex(A_[j]) : *acc_[j]; };
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : I) {
      z.push_back(A_[i]);
      // Σ_masses m·w_i·(w·a) + Σ_elements w_i·F = 0: a mass on a node a lever ties to others
      // contributes m·w·wᵀ to the inertance matrix.
      ex r = 0;
      for (size_t k = 0; k < net_.elements.size(); ++k) {
        const Element& e = net_.elements[k];
        const ex w = weight(k, i);
        if (w.is_zero()) continue;
        if (e.kind == ElementKind::Mass)
          r += w * e.law * weigh(ends_[k], A);
        else
          r += w * (e.kind == ElementKind::Inerter ? e.law * weigh(ends_[k], A) : *force_[k]);
      }
      residual.push_back(r - internal_force(i) - input_force(i));
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    announce_slow_block(jac);
    check_det(jac, "inertance", net_.loc, I);
    const std::vector<ex> sol = solve(jac, rhs);
    for (size_t k = 0; k < I.size(); ++k) acc_[I[k]] = sol[k];
    solve_inerter_only();
  }

  // Velocities of the inerter-only nodes from Σ b·(V_n − V_j) = 0, solved jointly (chains of
  // inerters). Their neighbours are inertial nodes with a velocity state, other inerter-only nodes,
  // or ground and the road; nothing else reads these velocities but vel() outputs.
  void solve_inerter_only() {
    std::vector<size_t> N;
    for (size_t i = 0; i < names_.size(); ++i)
      if (inerter_only(i)) N.push_back(i);
    if (N.empty()) return;
    auto V = [&](size_t j) { return inerter_only(j) ? ex(V_[j]) : *vel_[j]; };
    std::vector<symbol> z;
    std::vector<ex> residual;
    for (size_t i : N) {
      z.push_back(V_[i]);
      ex r = 0;
      for (size_t k = 0; k < net_.elements.size(); ++k)
        if (net_.elements[k].kind == ElementKind::Inerter)
          r -= weight(k, i) * net_.elements[k].law * weigh(ends_[k], V);
      residual.push_back(r);
    }
    matrix jac;
    std::vector<ex> rhs;
    linear_system(residual, z, jac, rhs);
    check_det(jac, "inerter balance", node_loc(N[0]), N);
    const std::vector<ex> sol = solve(jac, rhs);
    for (size_t k = 0; k < N.size(); ++k) vel_[N[k]] = sol[k];
  }

  void state_equations() {
    rhs_atoms_.assign(m_.states.size(), 0);
    for (size_t i = 0; i < names_.size(); ++i) {
      if (x_state_[i] >= 0) rhs_atoms_[static_cast<size_t>(x_state_[i])] = *vel_[i];
      if (v_state_[i] >= 0) rhs_atoms_[static_cast<size_t>(v_state_[i])] = *acc_[i];
    }
    // ---- admittance hook 5: ż = A_z z + B_z·(x_A − x_B); both displacements are known (hook 1).
    for (size_t k = 0; k < internal_.size(); ++k) {
      const detail::AdmittanceRealisation& r = adm_.elements()[k];
      if (internal_[k].empty()) continue;
      const ex x = weigh(adm_ends_[k], [&](size_t j) { return *disp_[j]; });
      const std::vector<ex> z = detail::internal_state_rhs(r, internal_[k], x);
      for (size_t j = 0; j < z.size(); ++j) rhs_atoms_[internal_first_[k] + j] = tidy(z[j]);
    }
    for (const ex& f : rhs_atoms_) m_.rhs.push_back(present(f));
  }

  // ---- outputs ------------------------------------------------------------------------------
  /// d/dt of a tidy g(x, q, q̇, F) along the state equations; throws a message if g depends on q̈.
  /// A spring force changes as dF/dt = K·(v_A − v_B), K its tangent stiffness.
  ex ddt(const ex& g, const SourceLoc& loc, const std::string& what) const {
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
        throw Error(loc,
                    "internal error: " + what + " differentiates the stiffness of '" + net_.elements[k].name + "'");
    return tidy(d);
  }

  // A node a lever ties to others reads the weighted motion of the independent nodes.
  ex disp_of(size_t i, const SourceLoc& loc) const {
    if (dependent(i)) return weigh(coords_.weights[i], [&](size_t j) { return disp_of(j, loc); });
    if (!disp_[i])
      throw Error(loc, "disp(" + names_[i] + ") is undefined: no spring depends on the position of " +
                           detail::describe_node(net_, names_[i]) +
                           ", so its displacement is a cyclic coordinate and not part of the model");
    return *disp_[i];
  }

  ex vel_of(size_t i, const SourceLoc& loc) const {
    if (dependent(i)) return weigh(coords_.weights[i], [&](size_t j) { return vel_of(j, loc); });
    if (vel_[i]) return *vel_[i];
    return ddt(disp_of(i, loc), loc, "vel(" + names_[i] + ")");  // spring-only node
  }

  ex acc_of(size_t i, const SourceLoc& loc) const {
    if (dependent(i)) return weigh(coords_.weights[i], [&](size_t j) { return acc_of(j, loc); });
    if (acc_[i]) return *acc_[i];  // inertial, ground, road
    return ddt(vel_of(i, loc), loc, "acc(" + names_[i] + ")");
  }

  ex node_value(ObservableKind k, const std::string& node, const SourceLoc& loc) const {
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
  ex internal_force(size_t i) const {
    ex f = 0;
    for (size_t k = 0; k < internal_.size(); ++k) {
      if (internal_[k].empty()) continue;
      for (const auto& [j, w] : adm_ends_[k])
        if (j == i) f -= w * internal_[k][0];
    }
    return f;
  }

  /// ---- admittance hook 6: force(NAME) of an admittance element is the sum of its parts' forces.
  ex admittance_force(const detail::AdmittanceRealisation& r, const SourceLoc& loc) const {
    ex f = 0;
    for (size_t p : r.parts) f += force_of(net_.elements[p], loc);
    const size_t k = static_cast<size_t>(&r - adm_.elements().data());
    if (!internal_[k].empty()) f += internal_[k][0];
    return f;
  }

  ex force_of(const Element& e, const SourceLoc& loc) const {
    if (e.kind == ElementKind::Mass) return e.law * acc_of(index_.at(e.a), loc);
    if (e.kind == ElementKind::Inerter) return e.law * (acc_of(index_.at(e.a), loc) - acc_of(index_.at(e.b), loc));
    const size_t k = static_cast<size_t>(&e - net_.elements.data());
    return *force_[k];
  }

  /// force(LEVER) is F_CD, the force of the load on its C–D side in the element convention (the
  /// lever acts on C as +F_CD, on D as −F_CD, on A as −n·F_CD, on B as +n·F_CD). It is read from the
  /// balance of the lever's dependent node, m·a = (the lever's force) + Σ (element forces).
  ex force_of(const Lever& lv, const SourceLoc& loc) const {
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

  void outputs() {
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
  void check_symbols() const {
    std::set<ex, GiNaC::ex_is_less> allowed(m_.states.begin(), m_.states.end());
    allowed.insert(m_.inputs.begin(), m_.inputs.end());
    allowed.insert(m_.params.begin(), m_.params.end());
    auto check = [&](const ex& e, const std::string& where) {
      for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
        if (is_a<symbol>(*it) && !allowed.count(*it))
          throw Error(net_.loc, "internal error: " + where + " depends on '" + canonical_string(*it) + "'");
    };
    for (size_t k = 0; k < m_.rhs.size(); ++k) check(m_.rhs[k], "the equation of " + m_.state_names[k]);
    for (size_t k = 0; k < m_.outputs.size(); ++k) check(m_.outputs[k], "output " + m_.output_names[k]);
  }

  const Lever* lever(const std::string& name) const {
    for (const Lever& lv : net_.levers)
      if (lv.name == name) return &lv;
    throw Error(net_.loc, "internal error: no element or lever '" + name + "'");
  }

  const Network& source_;                   ///< the network as parsed (admittance elements whole)
  const detail::RealisedAdmittances& adm_;  ///< source_'s admittance elements realised
  const Network& net_;                      ///< adm_.network(): what the node classes are built from
  /// Per admittance element (adm_.elements() order), its internal state symbols (hook 3).
  std::vector<std::vector<symbol>> internal_;
  std::vector<size_t> internal_first_;  ///< per admittance element, the index of its first internal state
  /// Per admittance element, the weights of its deflection x_A − x_B on the independent nodes.
  std::vector<Weights> adm_ends_;
  DerivedModel m_;
  symbol q_, qd_, qdd_;
  std::map<std::string, size_t> road_index_;  ///< road node → its index in net_.roads
  std::vector<symbol> force_sym_;             ///< per force input, its symbol in m_.inputs
  std::map<std::string, size_t> index_;
  std::vector<std::string> names_;
  std::vector<symbol> X_, V_, A_;  ///< placeholders: displacement, velocity, acceleration per node
  detail::LeverCoordinates coords_;
  std::vector<Weights> ends_;  ///< per element: the weights of its node (mass) or of its deflection
  std::vector<bool> has_mass_, inerter_, damper_, spring_;
  std::vector<const Element*> first_element_;
  std::vector<NodeClass> cls_;
  std::vector<int> x_state_, v_state_;
  /// Per node, its displacement / velocity / acceleration as a tidy polynomial in the atoms; unset
  /// for a cyclic displacement, for the velocity of a spring-only node (computed on demand) and for
  /// the acceleration of a massless non-inertial node.
  std::vector<std::optional<ex>> disp_, vel_, acc_;
  GiNaC::lst atoms_;                              ///< states, q, qd, qdd, the F_ and K_ placeholders
  std::vector<std::optional<ex>> force_;          ///< per spring/damper: F_e, or its linear value
  std::map<size_t, ex> tangent_;                  ///< per placeholder spring: dF/dx (K_e if nonlinear)
  exmap realise_;                                 ///< F_e → law(x_A − x_B), K_e → law'(x_A − x_B)
  std::vector<ex> rhs_atoms_;                     ///< the state equations before realise_
  std::unique_ptr<detail::Heartbeat> heartbeat_;  ///< set while a slow derivation runs
  /// Coupled inertance blocks from this size on take tens of seconds or more (docs/derivation.md).
  static constexpr size_t kSlowInertanceBlock = 6;
  /// Models from this many states on take a minute or more to derive and emit.
  static constexpr size_t kLargeStateCount = 100;
};

}  // namespace

namespace {
DerivedModel derive_impl(const Network& net, bool with_transfer_functions) {
  check_slots_filled(net);  // compose.h: an empty slot, or a one-port with no vehicle around it
  check_is_vehicle(net);
  try {
    // A body's coordinates become nodes carrying its inertias (bodies.h), its points dependent nodes.
    const Network with_bodies = detail::with_body_coordinates(net);
    const detail::RealisedAdmittances adm(with_bodies);
    return Deriver(net, adm).run(with_transfer_functions);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // GiNaC's own complaints (a pole at zero deflection, say, for F = k/x): the network cannot be
    // linearised or solved as written.
    throw Error(net.loc, std::string("cannot derive the model: ") + e.what());
  }
}

}  // namespace

DerivedModel derive(const Network& net) { return derive_impl(net, true); }

DerivedModel derive_linear(const Network& net) { return derive_impl(net, false); }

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
