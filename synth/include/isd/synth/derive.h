// isd/synth/derive.h — from a network to its equations of motion, linearisation and transfer functions.
//
// The method (docs/derivation.md has the whole story):
//  * Every free node n has a displacement x_n, velocity v_n and acceleration a_n. Newton at n:
//      m_n a_n = Σ (forces of the elements at n),  element force F acts on A as −F, on B as +F.
//  * Nodes with a mass or touching an inerter are *inertial*: their velocity is a state and their
//    accelerations come from the linear system M a = r, where the inertance matrix M holds the masses
//    and the inertances b. A massless node between an inerter and a damper is inertial in this sense:
//    that is how the series branch T(s) = bcs/(bs + c) becomes one first-order state.
//  * Massless nodes that touch a damper but no inerter have their velocity fixed by the algebraic
//    balance of damper and spring forces (a first-order node); massless nodes touched only by springs
//    have their displacement fixed by the spring balance and are eliminated.
//  * A displacement is a state only where some spring depends on it; otherwise it is cyclic and
//    keeping it would put an eigenvalue at 0 into the linearisation.
//  * A lever makes one of its nodes dependent, a fixed combination of the others; the classes above
//    are those of the independent nodes (generalised coordinates), each element's force reaching
//    them through the weights of its deflection (virtual work).
//  * Nonlinear force laws stay nonlinear in f and h; A, B, C, D are the Jacobians at zero deflection.
#pragma once

#include "isd/synth/network.h"

#include <ginac/ginac.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace isd::synth {

/// A parameter-only expression that must be non-zero for the model to exist (e.g. det M), with the
/// reason printed when it is zero.
struct Condition {
  GiNaC::ex expr;
  std::string reason;  ///< e.g. "inertance matrix is singular (det = b*m1*m2 = 0)", canonical text
};

/// One coupled inertance block of M a = r solved numerically, not symbolically (the M-form route,
/// docs/derivation.md "Two routes for M a = r"). The symbolic inverse of a block of k coupled nodes
/// (inerters between neighbouring masses) has exponentially many terms in k; from
/// kImplicitInertanceBlock nodes on, the derivation keeps M and r instead, and writes the block's
/// accelerations as a = W·r with W a symmetric matrix of stand-in symbols `Minv[i,j]` for the
/// entries of M⁻¹. rhs, outputs and A, B, C, D are then polynomial in W (they stay polynomial in
/// size), and whoever evaluates them numerically gets W's values from M at the parameter values
/// (isd/synth/implicit.h: implicit_values(), numeric_linearisation()).
struct ImplicitBlock {
  std::vector<std::string> nodes;  ///< the block's coordinates (nodes), in the order of M's rows
  GiNaC::matrix M;                 ///< k×k, parameters only, symmetric
  /// r(x, u, p), k entries: the generalised forces, laws realised (the same expressions as rhs uses).
  std::vector<GiNaC::ex> r;
  GiNaC::matrix inverse;  ///< k×k stand-in symbols for M⁻¹ (inverse(i,j) and inverse(j,i) the same symbol)
  GiNaC::symbol det;      ///< stands for det M in the block's condition (conditions)
};

/// Coupled inertance blocks of at least this many nodes take the M-form route (ImplicitBlock).
/// Every shipped network's blocks are smaller (the half car's, 4 nodes, is the largest), so they
/// keep the symbolic inverse and their emitted code.
constexpr size_t kImplicitInertanceBlock = 5;

struct DeriveOptions {
  /// Invert every inertance block symbolically (the exact route, exponential in a coupled block's
  /// size): for exact transfer functions of a network whose blocks would take the M-form route.
  bool symbolic_inverse = false;
  /// Coupled inertance blocks of at least this many nodes take the M-form route (tests set 2, to
  /// compare the two routes on small networks).
  size_t implicit_block = kImplicitInertanceBlock;
};

struct DerivedModel {
  std::string name;
  std::string file;

  // Parameters, in file order.
  std::vector<std::string> param_names;
  std::vector<GiNaC::symbol> params;
  std::vector<double> param_default;
  std::vector<double> param_lo, param_hi;  ///< NaN where unbounded

  // States, e.g. x_body (displacement), v_body (velocity).
  std::vector<std::string> state_names;
  std::vector<GiNaC::symbol> states;

  /// Input symbols, the ABI's u: for every road i (file order) q_i, q̇_i, q̈_i at 3i, 3i+1, 3i+2
  /// (the first road's are named q, qd, qdd, the others q_NODE, qd_NODE, qdd_NODE), then one per
  /// force input (f_NAME), in file order.
  std::vector<GiNaC::symbol> inputs{GiNaC::symbol("q"), GiNaC::symbol("qd"), GiNaC::symbol("qdd")};

  // ---- The inputs (issue #16). One road without delay and no force: several_inputs false, and the
  // model table is that of ABI 3 (docs/codegen.md).
  bool several_inputs = false;
  std::vector<std::string> road_nodes;  ///< per road
  std::vector<int> road_track;          ///< per road, an index into track_names
  std::vector<std::string> track_names;
  std::vector<GiNaC::ex> road_delay;  ///< per road, seconds, in the parameters and `speed`
  std::vector<std::string> force_names, force_nodes;
  std::vector<GiNaC::ex> force_intensity;  ///< per force, N²·s, in the parameters
  GiNaC::symbol speed{"speed"};            ///< the vehicle speed in road_delay (Network::speed)
  size_t n_roads() const { return road_nodes.size(); }
  /// Laplace variable of the transfer functions and admittances.
  GiNaC::symbol s{"s"};

  /// dx/dt = rhs(x, u; p), one expression per state.
  std::vector<GiNaC::ex> rhs;

  std::vector<std::string> output_names;
  std::vector<GiNaC::ex> outputs;  ///< y = h(x, u; p)

  int input_order = 0;                  ///< highest road derivative f uses (0, 1, 2)
  std::vector<int> output_input_order;  ///< per output, highest road derivative h uses (-1 none)
  bool nonlinear = false;
  /// f or h calls abs, sign, min or max of the state (a kink or a jump somewhere): the smooth
  /// quadrature of the equivalent linearisation does not apply (docs/analysis.md).
  bool nonsmooth = false;

  /// Linearisation at x = 0, u = 0.
  GiNaC::matrix A, B, C, D;
  /// H_k(s) = Y_k(s)/Q(s) for every output, rational in s and the parameter symbols, normal form.
  /// With several roads: from the first road's displacement alone (the others held at zero).
  std::vector<GiNaC::ex> transfer_functions;

  /// Conditions checked for every parameter set before analysis.
  std::vector<Condition> conditions;

  /// The inertance blocks solved numerically (empty on the symbolic route). Their stand-in symbols
  /// (inverse, det) appear in rhs, outputs, A … D and conditions besides the parameters, states and
  /// inputs; isd/synth/implicit.h evaluates them.
  std::vector<ImplicitBlock> implicit_blocks;
};

/// Derive the model. Throws Error (with the location of the offending element or output) when the
/// network cannot be turned into an ODE: a floating node, a singular inertance matrix, an output
/// that is undefined (the displacement of a node no spring restrains, the road acceleration's
/// derivative, …), a nonlinear law at a massless node that would make an implicit equation.
DerivedModel derive(const Network& net);
/// The same with options (the M-form threshold: DeriveOptions::symbolic_inverse). A model with
/// implicit blocks gets no symbolic transfer functions (they would be of W): derive with
/// symbolic_inverse for exact ones, or form them from numbers (add_transfer_functions after
/// substituting implicit_values()).
DerivedModel derive(const Network& net, const DeriveOptions& options);

/// Port admittance Y(s) = F/V between nodes a and b of the element network with the masses removed
/// and every other node free (linearised laws: spring k/s, damper c, inerter b s).
/// Throws Error when a or b is not a node, or the port is open (no element path between them).
GiNaC::ex admittance(const Network& net, const std::string& a, const std::string& b, const GiNaC::symbol& s);

/// Substitute parameter values into an expression of the model and evaluate it to a double.
double evaluate(const GiNaC::ex& e, const GiNaC::exmap& values);

/// The text of `e` independent of GiNaC's term order (which follows symbol creation order and hash
/// values): the operands of + and × sorted by their printed text, a product's number first and its
/// negative powers as one denominator, every sum that stands as a factor, a denominator or the base
/// of an integer power oriented so that its first term is positive (the sign moved outward), so
/// (a − b)/(c − d) and (b − a)/(d − c) print alike. E.g. `b*m1*m2`, `-(c*(v1 - v2) + k1*(x1 - x2))/m1`.
std::string canonical_string(const GiNaC::ex& e);

/// `e` rebuilt in a form that depends only on its value, not on GiNaC's term order: GiNaC orders
/// sums and products by hashes seeded from addresses in its library, which change from run to run
/// under address-space randomisation, and with the order changes the form normal() gives a fraction
/// (which term leads, which side carries the sign, what stays factored), and so the rounding of a
/// program compiled from it. For a rational function of `vars` with rational coefficients: the
/// reduced fraction N/D, both expanded, their coefficients coprime integers and D's first monomial
/// (exponents compared in descending lexicographic order, in the order of `vars`) positive.
/// Compiled with a canonical operand order (compile_problem_expr), it evaluates to the same doubles
/// in every run. Anything else (other symbols, functions, irrational numbers, N or D with more than
/// max_terms terms) is returned unchanged.
GiNaC::ex canonical_rational(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& vars, size_t max_terms = 400);
/// The N and D of canonical_rational, or nothing where it would return `e` unchanged.
std::optional<std::pair<GiNaC::ex, GiNaC::ex>> canonical_fraction(const GiNaC::ex& e,
                                                                  const std::vector<GiNaC::symbol>& vars,
                                                                  size_t max_terms = 400);

}  // namespace isd::synth
