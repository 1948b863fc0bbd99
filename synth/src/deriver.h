// synth/src/deriver.h — the Deriver: the derivation of one network, step by step (private to synth/).
// Its steps are defined in three files, in the order run() takes them: derive.cpp (the inputs, the
// node classes, the states, the force placeholders and the tidy form of an expression),
// derive_balances.cpp (the node balances solved class by class, and the state equations) and
// derive_outputs.cpp (the outputs: node motions, element and lever forces, d/dt along the equations).
// docs/derivation.md explains the method; the comments say why each step is done as it is.
#pragma once

#include "isd/synth/derive.h"
#include "isd/synth/network.h"

#include "admittance_element.h"
#include "derive_internal.hpp"
#include "isd/synth/progress.h"

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace isd::synth::detail {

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
  Deriver(const Network& source, const detail::RealisedAdmittances& adm, const DeriveOptions& options = {})
      : source_(source), adm_(adm), net_(adm.network()), options_(options) {}
  DerivedModel run(bool with_transfer_functions);

 private:
  /// A block's inverse given in place of its symbolic one (the stand-ins of an ImplicitBlock), by
  /// the block's row indices.
  using StandIns = std::map<std::vector<unsigned>, matrix>;
  // ---- inputs (issue #16): every road's q, q̇, q̈ and every force, in file order ------------------
  void inputs();

  /// The symbols q, q̇, q̈ of the road at node `n`.
  const symbol& road_input(const std::string& n, int derivative) const {
    return m_.inputs[3 * road_index_.at(n) + static_cast<size_t>(derivative)];
  }
  void check_forces() const;
  ex input_force(size_t i) const;
  // ---- nodes and their classes -------------------------------------------------------------
  void nodes();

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
  void check_floating();
  void classify();
  void lever_conditions();

  /// A massless node touched only by inerters: nothing reads its velocity (no damper), so a state
  /// v_n would be a cyclic coordinate, an eigenvalue 0 of A. Its acceleration still joins M a = r;
  /// its velocity is algebraic, Σ b·(V_n − V_j) = 0 (the inerter balance integrated once).
  bool inerter_only(size_t i) const {
    return cls_[i] == NodeClass::Inertial && !has_mass_[i] && !spring_[i] && !damper_[i];
  }
  void choose_states();
  void check_state_count() const;
  void announce_large_model();
  void start_heartbeat(const std::string& first_step);
  void step(const std::string& what);
  void announce_slow_block(const matrix& jac, const StandIns& stand_ins);
  void force_placeholders();

  /// Whether e names no atom: one walk over e (the atoms are symbols), not one e.has() per atom.
  bool is_atom_free(const ex& e) const {
    for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
      if (is_a<symbol>(*it) && atom_set_.count(*it)) return false;
    return true;
  }
  /// e.is_polynomial(atoms_) without its cost (GiNaC tests every node against every atom in turn).
  bool polynomial_in_atoms(const ex& e) const {
    if (is_a<symbol>(e) || is_a<GiNaC::numeric>(e)) return true;
    if (is_exactly_a<GiNaC::add>(e) || is_exactly_a<GiNaC::mul>(e)) {
      for (size_t i = 0; i < e.nops(); ++i)
        if (!polynomial_in_atoms(e.op(i))) return false;
      return true;
    }
    if (is_exactly_a<GiNaC::power>(e))
      return polynomial_in_atoms(e.op(0)) &&
             (is_atom_free(e.op(0)) ? is_atom_free(e.op(1)) : e.op(1).info(GiNaC::info_flags::nonnegint));
    return is_atom_free(e);
  }
  void add_atom(const symbol& a) {
    atoms_.append(a);
    atom_set_.insert(a);
  }
  ex tidy(const ex& e) const;
  ex present(const ex& tidy_e) const;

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
  // ---- solving the node balances, class by class, and the state equations (derive_balances.cpp) ----
  void linear_system(const std::vector<ex>& residual, const std::vector<symbol>& z, matrix& jac, std::vector<ex>& rhs);
  static std::vector<std::vector<unsigned>> blocks(const matrix& jac);
  static matrix sub_matrix(const matrix& jac, const std::vector<unsigned>& idx);
  std::vector<ex> solve(const matrix& jac, const std::vector<ex>& rhs, const StandIns& stand_ins = {}) const;
  void check_det(const matrix& jac, const std::string& what, const SourceLoc& loc, const std::vector<size_t>& nodes,
                 const StandIns& stand_ins = {});
  StandIns implicit_blocks(const matrix& jac, const std::vector<ex>& rhs, const std::vector<size_t>& nodes);
  void solve_spring_only();
  void solve_first_order();
  void solve_inertial();
  void solve_inerter_only();
  void state_equations();
  // ---- outputs: node motions, element and lever forces, d/dt along the equations (derive_outputs.cpp)
  ex ddt(const ex& g, const SourceLoc& loc, const std::string& what) const;
  ex disp_of(size_t i, const SourceLoc& loc) const;
  ex vel_of(size_t i, const SourceLoc& loc) const;
  ex acc_of(size_t i, const SourceLoc& loc) const;
  ex node_value(ObservableKind k, const std::string& node, const SourceLoc& loc) const;
  ex internal_force(size_t i) const;
  ex admittance_force(const detail::AdmittanceRealisation& r, const SourceLoc& loc) const;
  ex force_of(const Element& e, const SourceLoc& loc) const;
  ex force_of(const Lever& lv, const SourceLoc& loc) const;
  void outputs();
  /// ---- weighted outputs (derive_weights.cpp): each `weight = W` realised as states after all
  /// others, driven by the output's expression; the output becomes the filter's output.
  void weights();
  void check_symbols() const;

  const Lever* lever(const std::string& name) const {
    for (const Lever& lv : net_.levers)
      if (lv.name == name) return &lv;
    throw Error(net_.loc, "internal error: no element or lever '" + name + "'");
  }

  const Network& source_;                   ///< the network as parsed (admittance elements whole)
  const detail::RealisedAdmittances& adm_;  ///< source_'s admittance elements realised
  const Network& net_;                      ///< adm_.network(): what the node classes are built from
  const DeriveOptions options_;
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
  std::set<ex, GiNaC::ex_is_less> atom_set_;      ///< the same, for lookups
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

}  // namespace isd::synth::detail
