// synth/src/linearise.cpp — the linearisation of a derived model at x = 0, u = 0 (A, B, C, D, the
// road orders, whether it is nonlinear) and its transfer functions from the road displacement.
#include "derive_internal.hpp"
#include "nonsmooth.h"

#include <algorithm>
#include <map>
#include <set>
#include <vector>

namespace isd::synth::detail {
namespace {

using GiNaC::ex;
using GiNaC::exmap;
using GiNaC::matrix;
using GiNaC::symbol;

// The highest road derivative e uses, over every road (force inputs are not road derivatives).
int input_order_of(const DerivedModel& m, const ex& e) {
  const size_t roads = std::max<size_t>(m.n_roads(), 1);
  int order = -1;
  for (size_t r = 0; r < roads; ++r)
    for (int k = 2; k > order; --k)
      if (e.has(m.inputs[3 * r + static_cast<size_t>(k)])) order = k;
  return order;
}

/// Whether e calls a non-smooth function (nonsmooth.h) of a state.
bool nonsmooth_in_states(const DerivedModel& m, const ex& e) {
  const ex patterns[] = {isd_abs(GiNaC::wild()), isd_sign(GiNaC::wild()), isd_min(GiNaC::wild(0), GiNaC::wild(1)),
                         isd_max(GiNaC::wild(0), GiNaC::wild(1))};
  for (const ex& pattern : patterns) {
    GiNaC::exset found;
    if (e.find(pattern, found))
      for (const ex& call : found)
        if (!free_of(call, m.states)) return true;
  }
  return false;
}

bool nonlinear_in_states(const DerivedModel& m, const ex& e) {
  for (const symbol& s : m.states)
    if (!free_of(e.diff(s), m.states)) return true;
  return false;
}

/// GiNaC's automatic choice (minor expansion with memoised minors for these sparse polynomial
/// matrices) measured faster here than fraction-free Bareiss elimination, whose exact
/// multivariate divisions dominate.
ex polynomial_determinant(const matrix& M) { return M.determinant(); }

/// ∂e/∂v for every v of `by` that e depends on, term by term: a term of a sum is differentiated
/// only by the variables it names. The same expressions as e.diff(v) (a sum of the terms'
/// derivatives), at a cost of the terms' sizes times the few variables each names, where e.diff(v)
/// for every v costs e's size times all of them: the rows of an M-form model (a = W·r) name
/// every state of their block.
std::vector<ex> sparse_gradient(const ex& e, const std::vector<symbol>& by) {
  std::map<ex, size_t, GiNaC::ex_is_less> index;
  for (size_t i = 0; i < by.size(); ++i) index.emplace(by[i], i);
  std::vector<ex> grad(by.size(), 0);
  auto term = [&](const ex& t) {
    std::set<size_t> named;
    for (GiNaC::const_preorder_iterator it = t.preorder_begin(); it != t.preorder_end(); ++it)
      if (GiNaC::is_a<symbol>(*it)) {
        const auto found = index.find(*it);
        if (found != index.end()) named.insert(found->second);
      }
    for (size_t i : named) grad[i] += t.diff(by[i]);
  };
  if (GiNaC::is_exactly_a<GiNaC::add>(e)) {
    for (size_t i = 0; i < e.nops(); ++i) term(e.op(i));
  } else {
    term(e);
  }
  return grad;
}

}  // namespace

void linearise(DerivedModel& m) {
  if (!m.implicit_blocks.empty()) return linearise_sparse(m);
  const unsigned n = static_cast<unsigned>(m.states.size());
  const unsigned ny = static_cast<unsigned>(m.outputs.size());
  m.input_order = 0;
  for (const ex& f : m.rhs) m.input_order = std::max(m.input_order, input_order_of(m, f));
  for (const ex& h : m.outputs) m.output_input_order.push_back(input_order_of(m, h));
  m.nonlinear = std::any_of(m.rhs.begin(), m.rhs.end(), [&](const ex& e) { return nonlinear_in_states(m, e); }) ||
                std::any_of(m.outputs.begin(), m.outputs.end(), [&](const ex& e) { return nonlinear_in_states(m, e); });
  auto nonsmooth = [&](const ex& e) { return nonsmooth_in_states(m, e); };
  m.nonsmooth = m.nonlinear && (std::any_of(m.rhs.begin(), m.rhs.end(), nonsmooth) ||
                                std::any_of(m.outputs.begin(), m.outputs.end(), nonsmooth));
  exmap zero;
  for (const symbol& s : m.states) zero[s] = 0;
  for (const symbol& u : m.inputs) zero[u] = 0;
  auto jac = [&](const std::vector<ex>& f, const std::vector<symbol>& by) {
    matrix J(static_cast<unsigned>(f.size()), static_cast<unsigned>(by.size()));
    for (unsigned r = 0; r < f.size(); ++r)
      for (unsigned c = 0; c < by.size(); ++c)
        J(r, c) = cheap_normal(f[r].diff(by[c]).subs(zero, GiNaC::subs_options::no_pattern));
    return J;
  };
  const std::vector<symbol> inputs(m.inputs.begin(), m.inputs.end());
  m.A = n ? jac(m.rhs, m.states) : matrix(0, 0);
  m.B = jac(m.rhs, inputs);
  m.C = jac(m.outputs, m.states);
  m.D = jac(m.outputs, inputs);
  (void)ny;
}

// linearise() for an M-form model, by sparse_gradient(): the same A, B, C, D and flags, without
// differentiating every row of hundreds of terms by every state (docs/derivation.md, "Cost"). The
// symbolic route keeps linearise()'s own steps, so its models are as before to the byte.
void linearise_sparse(DerivedModel& m) {
  m.input_order = 0;
  for (const ex& f : m.rhs) m.input_order = std::max(m.input_order, input_order_of(m, f));
  for (const ex& h : m.outputs) m.output_input_order.push_back(input_order_of(m, h));
  exmap zero;
  for (const symbol& s : m.states) zero[s] = 0;
  for (const symbol& u : m.inputs) zero[u] = 0;
  const std::vector<symbol> inputs(m.inputs.begin(), m.inputs.end());
  bool nonlinear = false;
  const std::set<ex, GiNaC::ex_is_less> states(m.states.begin(), m.states.end());
  auto names_a_state = [&](const ex& e) {
    for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
      if (GiNaC::is_a<symbol>(*it) && states.count(*it)) return true;
    return false;
  };
  auto jac = [&](const std::vector<ex>& f, const std::vector<symbol>& by, bool check) {
    matrix J(static_cast<unsigned>(f.size()), static_cast<unsigned>(by.size()));
    for (unsigned r = 0; r < f.size(); ++r) {
      const std::vector<ex> g = sparse_gradient(f[r], by);
      for (unsigned c = 0; c < by.size(); ++c) {
        if (g[c].is_zero()) continue;
        if (check && !nonlinear && names_a_state(g[c])) nonlinear = true;
        J(r, c) = cheap_normal(g[c].subs(zero, GiNaC::subs_options::no_pattern));
      }
    }
    return J;
  };
  m.A = jac(m.rhs, m.states, true);
  m.B = jac(m.rhs, inputs, false);
  m.C = jac(m.outputs, m.states, true);
  m.D = jac(m.outputs, inputs, false);
  m.nonlinear = nonlinear;
  auto nonsmooth = [&](const ex& e) { return nonsmooth_in_states(m, e); };
  m.nonsmooth = m.nonlinear && (std::any_of(m.rhs.begin(), m.rhs.end(), nonsmooth) ||
                                std::any_of(m.outputs.begin(), m.outputs.end(), nonsmooth));
}

// H(s) = C (sI − A)⁻¹ (B0 + B1 s + B2 s²) + D0 + D1 s + D2 s², since Q̇ = sQ and Q̈ = s²Q.
void transfer_functions(DerivedModel& m) {
  const unsigned n = static_cast<unsigned>(m.states.size());
  const ex& s = m.s;
  // With M = sI − A (each row of [M | B(s)] first multiplied by the lcm of its denominators, so
  // every determinant below is of a polynomial matrix) the bordered determinant gives
  //   c M⁻¹ b = −det [[M, b], [c, 0]] / det M,
  // one determinant per output instead of a rational solve: GiNaC's matrix::solve on the rational
  // sI − A spends minutes in polynomial gcds already for the 4-state parallel ISD.
  // GiNaC::lcm takes polynomials only: functions of parameters (sqrt(c)) stand in as symbols.
  GiNaC::exmap opaque;
  auto denom = [&opaque](const ex& e) { return e.to_rational(opaque).denom(); };
  matrix M(n, n);
  std::vector<ex> bs(n);
  for (unsigned r = 0; r < n; ++r) {
    for (unsigned c = 0; c < n; ++c) M(r, c) = ((r == c ? s : ex(0)) - m.A(r, c)).normal();
    bs[r] = (m.B(r, 0) + m.B(r, 1) * s + m.B(r, 2) * s * s).normal();
    ex l = denom(bs[r]);
    for (unsigned c = 0; c < n; ++c) l = GiNaC::lcm(l, denom(M(r, c)));
    l = l.subs(opaque);
    for (unsigned c = 0; c < n; ++c) M(r, c) = (M(r, c) * l).normal();
    bs[r] = (bs[r] * l).normal();
  }
  const ex den = n > 0 ? polynomial_determinant(M) : ex(1);
  for (unsigned k = 0; k < m.outputs.size(); ++k) {
    ex h = m.D(k, 0) + m.D(k, 1) * s + m.D(k, 2) * s * s;
    bool any = false;
    for (unsigned c = 0; c < n; ++c) any = any || !m.C(k, c).is_zero();
    if (any) {
      matrix bordered(n + 1, n + 1);
      for (unsigned r = 0; r < n; ++r) {
        for (unsigned c = 0; c < n; ++c) bordered(r, c) = M(r, c);
        bordered(r, n) = bs[r];
      }
      // The output row is scaled like the others, so the bordered matrix is polynomial too.
      ex lc = 1;
      for (unsigned c = 0; c < n; ++c) lc = GiNaC::lcm(lc, denom(m.C(k, c).normal()));
      lc = lc.subs(opaque);
      for (unsigned c = 0; c < n; ++c) bordered(n, c) = (m.C(k, c) * lc).normal();
      h -= polynomial_determinant(bordered) / (den * lc);
    }
    m.transfer_functions.push_back(h.normal());
  }
}

}  // namespace isd::synth::detail
