// synth/src/derive_balances.cpp — the Deriver's middle steps (deriver.h): the node balances solved
// class by class (spring-only, first-order, inertial and inerter-only nodes), each as a linear system
// split into its connected blocks with its determinant checked, and the state equations assembled
// from them. docs/derivation.md explains the method.
#include "deriver.h"

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace isd::synth::detail {

/// Jacobian and right-hand side of residual(z) = 0, linear in z.
void Deriver::linear_system(const std::vector<ex>& residual, const std::vector<symbol>& z, matrix& jac,
                            std::vector<ex>& rhs) {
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
std::vector<std::vector<unsigned>> Deriver::blocks(const matrix& jac) {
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

matrix Deriver::sub_matrix(const matrix& jac, const std::vector<unsigned>& idx) {
  const unsigned k = static_cast<unsigned>(idx.size());
  matrix out(k, k);
  for (unsigned r = 0; r < k; ++r)
    for (unsigned c = 0; c < k; ++c) out(r, c) = jac(idx[r], idx[c]);
  return out;
}

/// z = Jac⁻¹·rhs with the parameter-only inverse in normal form and each z tidy: the atoms never
/// enter a gcd computation. Block by block (blocks()): the inverse of a block-diagonal matrix is
/// that of its blocks, so the result is the same.
std::vector<ex> Deriver::solve(const matrix& jac, const std::vector<ex>& rhs, const StandIns& stand_ins) const {
  std::vector<ex> z(jac.rows());
  for (const std::vector<unsigned>& idx : blocks(jac)) {
    const auto stand_in = stand_ins.find(idx);
    const matrix inv = stand_in != stand_ins.end() ? stand_in->second : sub_matrix(jac, idx).inverse();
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
void Deriver::check_det(const matrix& jac, const std::string& what, const SourceLoc& loc,
                        const std::vector<size_t>& nodes, const StandIns& stand_ins) {
  ex det = 1;
  size_t terms = 1;
  for (const std::vector<unsigned>& idx : blocks(jac)) {
    if (stand_ins.count(idx)) continue;  // its own condition (implicit_blocks())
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
void Deriver::solve_spring_only() {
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
void Deriver::solve_first_order() {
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
void Deriver::solve_inertial() {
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
  const StandIns stand_ins = implicit_blocks(jac, rhs, I);
  announce_slow_block(jac, stand_ins);
  check_det(jac, "inertance", net_.loc, I, stand_ins);
  const std::vector<ex> sol = solve(jac, rhs, stand_ins);
  for (size_t k = 0; k < I.size(); ++k) acc_[I[k]] = sol[k];
  solve_inerter_only();
}

// The M-form route (docs/derivation.md, "Two routes for M a = r"): a coupled block of
// kImplicitInertanceBlock nodes or more is not inverted. Its inverse is a symmetric matrix of
// stand-in symbols W (one per pair of nodes), so that a = W·r is as long as the block is wide, and
// M, r and W are kept in the model for those who evaluate it (isd/synth/implicit.h). A symbolic
// det M would have as many terms as the inverse; the condition is on a stand-in for it, evaluated
// numerically like W.
Deriver::StandIns Deriver::implicit_blocks(const matrix& jac, const std::vector<ex>& rhs,
                                           const std::vector<size_t>& nodes) {
  StandIns out;
  if (options_.symbolic_inverse) return out;
  for (const std::vector<unsigned>& idx : blocks(jac)) {
    const unsigned k = static_cast<unsigned>(idx.size());
    if (k < std::max<size_t>(options_.implicit_block, 1)) continue;
    ImplicitBlock b;
    b.M = sub_matrix(jac, idx);
    // A block of numbers inverts exactly and cheaply: it keeps the symbolic route.
    bool numeric = true;
    for (unsigned r = 0; r < k && numeric; ++r)
      for (unsigned c = 0; c < k && numeric; ++c) numeric = is_a<GiNaC::numeric>(b.M(r, c));
    if (numeric) continue;
    for (unsigned r = 0; r < k; ++r)
      for (unsigned c = 0; c < r; ++c)
        if (!(b.M(r, c) - b.M(c, r)).normal().is_zero())
          throw Error(net_.loc, "internal error: the inertance matrix is not symmetric");
    for (unsigned r = 0; r < k; ++r) b.nodes.push_back(names_[nodes[idx[r]]]);
    b.inverse = matrix(k, k);
    for (unsigned r = 0; r < k; ++r)
      for (unsigned c = r; c < k; ++c) {
        const symbol w("Minv[" + b.nodes[r] + "," + b.nodes[c] + "]");
        b.inverse(r, c) = w;
        b.inverse(c, r) = w;
      }
    for (unsigned r = 0; r < k; ++r) b.r.push_back(present(tidy(rhs[idx[r]])));
    b.det = symbol("det(M[" + b.nodes.front() + ".." + b.nodes.back() + "])");
    std::string list;
    for (const std::string& n : b.nodes) list += (list.empty() ? "'" : ", '") + n + "'";
    m_.conditions.push_back({b.det, "inertance matrix is singular (det of the coupled block of nodes " + list +
                                        " = 0, evaluated numerically)"});
    out[idx] = b.inverse;
    m_.implicit_blocks.push_back(std::move(b));
  }
  return out;
}

// Velocities of the inerter-only nodes from Σ b·(V_n − V_j) = 0, solved jointly (chains of
// inerters). Their neighbours are inertial nodes with a velocity state, other inerter-only nodes,
// or ground and the road; nothing else reads these velocities but vel() outputs.
void Deriver::solve_inerter_only() {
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
      if (net_.elements[k].kind == ElementKind::Inerter) r -= weight(k, i) * net_.elements[k].law * weigh(ends_[k], V);
    residual.push_back(r);
  }
  matrix jac;
  std::vector<ex> rhs;
  linear_system(residual, z, jac, rhs);
  check_det(jac, "inerter balance", node_loc(N[0]), N);
  const std::vector<ex> sol = solve(jac, rhs);
  for (size_t k = 0; k < N.size(); ++k) vel_[N[k]] = sol[k];
}

void Deriver::state_equations() {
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

}  // namespace isd::synth::detail
