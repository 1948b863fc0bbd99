// synth/src/admittance_element.cpp — admittance elements: the parse-time check of Y(s) and its
// realisation as an inerter, a damper, a spring and internal states (admittance_element.h).
#include "admittance_element.h"

#include <algorithm>
#include <tuple>
#include <utility>

namespace isd::synth::detail {
namespace {

using GiNaC::ex;
using GiNaC::symbol;

/// Numerator and denominator of e in lowest terms, expanded (normal() cancels their gcd).
std::pair<ex, ex> lowest_terms(const ex& e) {
  const ex nd = e.normal().numer_denom();
  return {nd.op(0).expand(), nd.op(1).expand()};
}

}  // namespace

void check_admittance_law(const std::string& name, const ex& y, const symbol& s, const SourceLoc& loc) {
  ex num, den;
  try {
    std::tie(num, den) = lowest_terms(y);
  } catch (const std::exception&) {
    // normal() divides by the denominator: GiNaC throws when it is identically zero.
    throw Error(loc, "the denominator of admittance '" + name + "' is identically zero");
  }
  if (num.is_zero())
    throw Error(loc, "admittance '" + name + "' is identically zero (the element carries no force; remove it)");
  const int dn = num.degree(s), dd = den.degree(s);
  if (dn > dd + 1)
    throw Error(loc, "improper admittance '" + name + "': the numerator has degree " + std::to_string(dn) +
                         " in s, the denominator " + std::to_string(dd) +
                         " (at most one more is allowed: b*s is an inerter; a higher power of s would need "
                         "derivatives of the acceleration)");
  // Positive realness is not required of Y (a non-passive law is allowed).
  // Whether Y is positive real depends on the parameter values: the command line warns when it is
  // not at the values of a run (cli/src/common.cpp, realise::check_positive_real).
}

AdmittanceRealisation realise_admittance(const Element& e, const symbol& s, std::vector<Condition>& conditions) {
  check_admittance_law(e.name, e.law, s, e.coefficient_loc);  // also for networks built in code
  AdmittanceRealisation r;
  r.element = &e;
  // G = s·Y in lowest terms: N_G/D_G, coprime as polynomials in s and the parameters, hence
  // coprime in s for generic parameter values (their gcd would be a common factor).
  const auto [ng, dg] = lowest_terms(s * e.law);
  const int n = dg.degree(s), m = ng.degree(s);
  const ex lead = dg.coeff(s, n);
  if (!GiNaC::is_a<GiNaC::numeric>(lead))
    conditions.push_back({lead, "admittance '" + e.name +
                                    "' is not realisable: the leading coefficient of the denominator of its Y(s) "
                                    "must be non-zero (" +
                                    canonical_string(lead) + " = 0)"});
  // D monic; the numerator divided by the same leading coefficient.
  std::vector<ex> a(static_cast<size_t>(n) + 1), rem(static_cast<size_t>(std::max(m, n)) + 1, ex(0));
  for (int i = 0; i <= n; ++i) a[static_cast<size_t>(i)] = (dg.coeff(s, i) / lead).normal();
  for (int i = 0; i <= m; ++i) rem[static_cast<size_t>(i)] = (ng.coeff(s, i) / lead).normal();
  // Long division by the monic D: G = q(s) + rem(s)/D(s), deg q = m − n ≤ 2 (the reader's check).
  std::vector<ex> q(3, ex(0));
  for (int k = m; k >= n; --k) {
    const ex t = rem[static_cast<size_t>(k)];
    q.at(static_cast<size_t>(k - n)) = t;
    for (int j = 0; j <= n; ++j)
      rem[static_cast<size_t>(k - n + j)] =
          (rem[static_cast<size_t>(k - n + j)] - t * a[static_cast<size_t>(j)]).normal();
  }
  r.stiffness = q[0];
  r.damping = q[1];
  r.inertance = q[2];
  r.den.assign(a.begin(), a.begin() + n);
  r.num.assign(rem.begin(), rem.begin() + n);
  for (int i = 1; i <= n; ++i) r.state_names.push_back("z" + std::to_string(i) + "_" + e.name);
  return r;
}

std::vector<ex> internal_state_rhs(const AdmittanceRealisation& r, const std::vector<symbol>& z, const ex& deflection) {
  const size_t n = r.order();
  std::vector<ex> rhs(n);
  for (size_t i = 0; i < n; ++i) {
    // Row i (0-based) of the observable canonical form: the first column carries −a, the
    // superdiagonal the chain z_{i+1} → z_i, B the numerator coefficients, highest power first.
    rhs[i] = -r.den[n - 1 - i] * z[0] + r.num[n - 1 - i] * deflection;
    if (i + 1 < n) rhs[i] += z[i + 1];
  }
  return rhs;
}

RealisedAdmittances::RealisedAdmittances(const Network& net) : network_(net) {
  network_.elements.clear();
  for (const Element& e : net.elements) {
    if (e.kind != ElementKind::Admittance) {
      network_.elements.push_back(e);
      continue;
    }
    AdmittanceRealisation r = realise_admittance(e, net.s, conditions_);
    // Each part an ordinary linear element at the admittance's nodes and statement, so that the
    // node classes follow: an inerter part makes its nodes inertial, a damper part first-order.
    const std::pair<ElementKind, const ex*> parts[] = {
        {ElementKind::Inerter, &r.inertance}, {ElementKind::Damper, &r.damping}, {ElementKind::Spring, &r.stiffness}};
    for (const auto& [kind, coefficient] : parts) {
      if (coefficient->is_zero()) continue;
      Element p = e;
      p.kind = kind;
      p.name = e.name + (kind == ElementKind::Inerter ? "[b]" : kind == ElementKind::Damper ? "[c]" : "[k]");
      p.coefficient = *coefficient;
      p.law = kind == ElementKind::Inerter  ? *coefficient
              : kind == ElementKind::Damper ? *coefficient * net.v
                                            : *coefficient * net.x;
      r.parts.push_back(network_.elements.size());
      network_.elements.push_back(std::move(p));
    }
    realised_.push_back(std::move(r));
  }
  // The realisations point at the source network's elements, which outlive this object in derive().
}

const AdmittanceRealisation* RealisedAdmittances::find(const std::string& name) const {
  for (const AdmittanceRealisation& r : realised_)
    if (r.element->name == name) return &r;
  return nullptr;
}

}  // namespace isd::synth::detail
