// synth/src/derive_weights.cpp — the Deriver's step for weighted outputs (`output NAME = EXPR
// weight = W`, docs/weightings.md). Each factor N(s)/D(s) of W (a named weighting's Hh, Hl, Ht, Hs,
// or a user's W whole) becomes n = deg D states of the model, in cascade, the first driven by the
// output's expression u; the output is the last factor's output. A factor is realised in a scaled
// controllable canonical form: with D monic, a₀ = D(0) and w ≈ a₀^(1/n) (at the defaults), the
// states ξ_k = a₀·z^(k)/w^k of z = u/D(s) obey
//   ξ̇_k = w ξ_{k+1} (k < n − 1),   ξ̇_{n−1} = (a₀/w^{n−1}) u − Σ_k a_k w^{k−n+1} ξ_k,
//   y = b_n u + Σ_k (b_k − b_n a_k) (w^k/a₀) ξ_k,
// so ξ₀ is u through a low-pass of unit DC gain and every state is of the size of u (the plain
// companion form of Hl, ω2 = 2π·100 Hz, would carry u/ω2² ≈ 2.5e-6·u and strain a solver's
// absolute tolerance). Everything else — linearisation, emission, every analysis — sees ordinary
// states.
#include "deriver.h"

#include "isd/synth/weightings.h"

#include <cmath>
#include <string>
#include <vector>

namespace isd::synth::detail {
namespace {

/// A factor N/D of a weight in lowest terms: D monic of degree n (a₀ … a_{n−1}), N = b₀ … b_n.
struct Factor {
  std::vector<ex> a, b;
  size_t order() const { return a.size(); }
};

Factor factor_of(const ex& h, const symbol& s, const Output& o, std::vector<Condition>& conditions) {
  const ex nd = h.normal().numer_denom();
  const ex num = nd.op(0).expand(), den = nd.op(1).expand();
  if (!num.is_polynomial(s) || !den.is_polynomial(s))
    throw Error(o.weight_loc, "the weight of output '" + o.name + "' is not rational in s");
  const int dn = num.degree(s), dd = den.degree(s);
  if (dn > dd)
    throw Error(o.weight_loc, "the weight of output '" + o.name + "' is improper: the numerator has degree " +
                                  std::to_string(dn) + " in s, the denominator " + std::to_string(dd));
  const ex lead = den.coeff(s, dd);
  if (!is_a<GiNaC::numeric>(lead))
    conditions.push_back({lead, "the weight of output '" + o.name +
                                    "' has a zero leading coefficient in its denominator (" + canonical_string(lead) +
                                    " = 0)"});
  Factor f;
  for (int i = 0; i < dd; ++i) f.a.push_back((den.coeff(s, i) / lead).normal());
  for (int i = 0; i <= dd; ++i) f.b.push_back((num.coeff(s, i) / lead).normal());
  return f;
}

/// An exact rational for the value of `e` at the defaults (a scaling of the states: any non-zero
/// value near the natural one does).
GiNaC::numeric scale_of(const ex& e, const exmap& defaults) {
  if (is_a<GiNaC::numeric>(e) && ex_to<GiNaC::numeric>(e).is_rational()) return ex_to<GiNaC::numeric>(e);
  return exact_rational(evaluate(e, defaults));
}

}  // namespace

void Deriver::weights() {
  const exmap defaults = net_.defaults();
  for (size_t k = 0; k < net_.outputs.size(); ++k) {
    const Output& o = net_.outputs[k];
    if (!o.weighted()) continue;
    ex u = m_.outputs[k];
    int count = 0;
    for (const ex& h : o.weight) {
      const Factor f = factor_of(h, net_.s, o, m_.conditions);
      const size_t n = f.order();
      if (n == 0) {  // a constant factor
        u = f.b[0] * u;
        continue;
      }
      const GiNaC::numeric a0 = scale_of(f.a[0], defaults);
      if (!(a0.to_double() > 0))
        throw Error(o.weight_loc, "the weight of output '" + o.name +
                                      "' is unstable: its denominator has a root with Re s >= 0 at the defaults");
      const GiNaC::numeric w = exact_rational(std::pow(a0.to_double(), 1.0 / static_cast<double>(n)));
      std::vector<symbol> xi;
      for (size_t i = 0; i < n; ++i) {
        const std::string name = "w" + std::to_string(++count) + "_" + o.name;
        m_.state_names.push_back(name);
        m_.states.emplace_back(name);
        xi.push_back(m_.states.back());
      }
      const GiNaC::numeric top = GiNaC::pow(w, GiNaC::numeric(static_cast<int>(n) - 1));
      for (size_t i = 0; i + 1 < n; ++i) m_.rhs.push_back(w * xi[i + 1]);
      ex last = a0 / top * u;
      for (size_t i = 0; i < n; ++i) last -= f.a[i] * GiNaC::pow(w, static_cast<int>(i)) / top * xi[i];
      m_.rhs.push_back(last);
      ex y = f.b[n] * u;
      for (size_t i = 0; i < n; ++i)
        y += ((f.b[i] - f.b[n] * f.a[i]) * GiNaC::pow(w, static_cast<int>(i)) / a0).normal() * xi[i];
      u = y;
    }
    m_.outputs[k] = u;
  }
}

}  // namespace isd::synth::detail
