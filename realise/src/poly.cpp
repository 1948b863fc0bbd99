// realise/src/poly.cpp — exact univariate polynomials over the rationals (see poly.h).
#include "poly.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace isd::realise::detail {

using GiNaC::numeric;

namespace {
void trim(std::vector<numeric>& c) {
  while (!c.empty() && c.back().is_zero()) c.pop_back();
}
int sign(const numeric& a) { return a.is_zero() ? 0 : (a > 0 ? 1 : -1); }
}  // namespace

Poly::Poly(std::vector<numeric> coeffs) : c(std::move(coeffs)) { trim(c); }
Poly Poly::constant(const numeric& a) { return Poly({a}); }
Poly Poly::monomial(const numeric& a, int degree) {
  std::vector<numeric> c(static_cast<size_t>(degree) + 1, numeric(0));
  c.back() = a;
  return Poly(std::move(c));
}

numeric Poly::eval(const numeric& x) const {
  numeric r = 0;
  for (size_t i = c.size(); i-- > 0;) r = r * x + c[i];
  return r;
}
std::complex<long double> Poly::eval(std::complex<long double> x) const {
  std::complex<long double> r = 0;
  for (size_t i = c.size(); i-- > 0;) r = r * x + static_cast<long double>(c[i].to_double());
  return r;
}
long double Poly::eval_ld(long double x) const {
  long double r = 0;
  for (size_t i = c.size(); i-- > 0;) r = r * x + static_cast<long double>(c[i].to_double());
  return r;
}
Poly Poly::derivative() const {
  std::vector<numeric> d;
  for (size_t i = 1; i < c.size(); ++i) d.push_back(c[i] * numeric(static_cast<int>(i)));
  return Poly(std::move(d));
}
Poly Poly::monic() const { return is_zero() ? *this : numeric(1) / lead() * *this; }
Poly Poly::reflect() const {
  Poly r = *this;
  for (size_t i = 1; i < r.c.size(); i += 2) r.c[i] = -r.c[i];
  return r;
}
GiNaC::ex Poly::to_ex(const GiNaC::symbol& x) const {
  GiNaC::ex e = 0;
  for (size_t i = 0; i < c.size(); ++i) e += c[i] * GiNaC::pow(x, static_cast<int>(i));
  return e;
}

Poly operator+(const Poly& a, const Poly& b) {
  std::vector<numeric> c(std::max(a.c.size(), b.c.size()), numeric(0));
  for (size_t i = 0; i < c.size(); ++i) c[i] = a.at(static_cast<int>(i)) + b.at(static_cast<int>(i));
  return Poly(std::move(c));
}
Poly operator-(const Poly& a, const Poly& b) { return a + numeric(-1) * b; }
Poly operator*(const numeric& k, const Poly& a) {
  std::vector<numeric> c = a.c;
  for (auto& x : c) x *= k;
  return Poly(std::move(c));
}
Poly operator*(const Poly& a, const Poly& b) {
  if (a.is_zero() || b.is_zero()) return Poly();
  std::vector<numeric> c(a.c.size() + b.c.size() - 1, numeric(0));
  for (size_t i = 0; i < a.c.size(); ++i)
    for (size_t j = 0; j < b.c.size(); ++j) c[i + j] += a.c[i] * b.c[j];
  return Poly(std::move(c));
}
bool operator==(const Poly& a, const Poly& b) { return (a - b).is_zero(); }

std::pair<Poly, Poly> divmod(const Poly& a, const Poly& b) {
  if (b.is_zero()) throw std::domain_error("polynomial division by zero");
  Poly r = a;
  std::vector<numeric> q(a.degree() >= b.degree() ? static_cast<size_t>(a.degree() - b.degree()) + 1 : 0, numeric(0));
  while (!r.is_zero() && r.degree() >= b.degree()) {
    const int k = r.degree() - b.degree();
    const numeric f = r.lead() / b.lead();
    q[static_cast<size_t>(k)] = f;
    r = r - Poly::monomial(f, k) * b;
  }
  return {Poly(std::move(q)), r};
}

Poly gcd(const Poly& a, const Poly& b) {
  Poly x = a, y = b;
  while (!y.is_zero()) {
    Poly r = divmod(x, y).second;
    x = std::move(y);
    y = std::move(r);
  }
  return x.monic();
}

Poly inverse_mod(const Poly& a, const Poly& m) {
  // Extended Euclid: keep u with u·a ≡ r (mod m).
  Poly r0 = m, r1 = divmod(a, m).second, u0, u1 = Poly::constant(1);
  while (!r1.is_zero()) {
    auto [q, r] = divmod(r0, r1);
    Poly u = u0 - q * u1;
    r0 = std::move(r1), r1 = std::move(r);
    u0 = std::move(u1), u1 = std::move(u);
  }
  if (r0.degree() != 0) throw std::domain_error("inverse_mod: not coprime");
  return divmod(numeric(1) / r0.lead() * u0, m).second;
}

Poly poly_from_ex(const GiNaC::ex& e, const GiNaC::symbol& x, const std::string& what) {
  const GiNaC::ex p = e.expand();
  if (!p.is_polynomial(x)) throw std::invalid_argument(what + " is not a rational function of " + x.get_name());
  const int deg = p.degree(x);
  std::vector<numeric> c;
  for (int i = 0; i <= std::max(deg, 0); ++i) {
    const GiNaC::ex k = p.coeff(x, i);
    if (!GiNaC::is_a<numeric>(k) || !GiNaC::ex_to<numeric>(k).is_rational())
      throw std::invalid_argument(what + ": the coefficient of " + x.get_name() + "^" + std::to_string(i) +
                                  " is not a number (give every parameter a value with --set)");
    c.push_back(GiNaC::ex_to<numeric>(k));
  }
  return Poly(std::move(c));
}

std::vector<Poly> squarefree_decomposition(const Poly& p) {
  std::vector<Poly> out;
  if (p.degree() <= 0) return out;
  Poly a = p.monic();
  Poly b = gcd(a, a.derivative());
  Poly c = divmod(a, b).first;
  Poly d = divmod(a.derivative(), b).first - c.derivative();
  while (c.degree() > 0) {
    Poly f = gcd(c, d);
    out.push_back(f);
    c = divmod(c, f).first;
    d = divmod(d, f).first - c.derivative();
  }
  while (!out.empty() && out.back().degree() == 0) out.pop_back();
  return out;
}

namespace {
std::vector<Poly> sturm_sequence(const Poly& p) {
  std::vector<Poly> seq{p, p.derivative()};
  while (!seq.back().is_zero()) {
    Poly r = divmod(seq[seq.size() - 2], seq.back()).second;
    seq.push_back(numeric(-1) * r);
  }
  seq.pop_back();
  return seq;
}
int sign_changes(const std::vector<int>& s) {
  int n = 0, last = 0;
  for (int v : s)
    if (v != 0) {
      if (last != 0 && v != last) ++n;
      last = v;
    }
  return n;
}
int changes_at(const std::vector<Poly>& seq, const numeric& x) {
  std::vector<int> s;
  for (const Poly& q : seq) s.push_back(sign(q.eval(x)));
  return sign_changes(s);
}
int changes_at_inf(const std::vector<Poly>& seq) {
  std::vector<int> s;
  for (const Poly& q : seq) s.push_back(sign(q.lead()));
  return sign_changes(s);
}
}  // namespace

int sturm_count(const Poly& p, const numeric& lo, const numeric& hi, bool hi_inf) {
  if (p.degree() <= 0) return 0;
  // Sturm's theorem counts distinct roots for any p; use the square-free part for clarity.
  const Poly q = divmod(p, gcd(p, p.derivative())).first;
  const auto seq = sturm_sequence(q);
  return changes_at(seq, lo) - (hi_inf ? changes_at_inf(seq) : changes_at(seq, hi));
}

bool nonnegative_on_halfline(const Poly& p) {
  if (p.is_zero()) return true;
  if (p.lead() < 0) return false;
  // p ≥ 0 on [0, ∞) with a positive leading coefficient ⇔ no root of odd multiplicity in (0, ∞).
  const auto parts = squarefree_decomposition(p);
  Poly odd = Poly::constant(1);
  for (size_t i = 0; i < parts.size(); i += 2) odd = odd * parts[i];
  return sturm_count(odd, 0, 0, true) == 0;
}

std::vector<double> positive_roots(const Poly& p) {
  std::vector<double> roots;
  if (p.degree() <= 0) return roots;
  const Poly q = divmod(p, gcd(p, p.derivative())).first;
  numeric bound = 1;  // Cauchy's bound
  for (int i = 0; i < q.degree(); ++i) bound = std::max(bound, numeric(1) + GiNaC::abs(q.at(i) / q.lead()));
  struct Interval {
    numeric lo, hi;
  };
  std::vector<Interval> work{{0, bound}};
  while (!work.empty()) {
    Interval iv = work.back();
    work.pop_back();
    const int n = sturm_count(q, iv.lo, iv.hi, false);
    if (n == 0) continue;
    const double width = (iv.hi - iv.lo).to_double(), mid_d = ((iv.lo + iv.hi) / 2).to_double();
    if (n == 1 && width <= 1e-16 * std::max(1.0, std::abs(mid_d))) {
      roots.push_back(mid_d);
      continue;
    }
    if (n == 1) {
      // One root: bisect on the sign (q is square-free, so it changes sign there).
      numeric lo = iv.lo, hi = iv.hi;
      if (q.eval(hi).is_zero()) {
        roots.push_back(hi.to_double());
        continue;
      }
      const int shi = sign(q.eval(hi));
      for (int it = 0; it < 200 && (hi - lo).to_double() > 1e-17 * std::max(1.0, hi.to_double()); ++it) {
        const numeric mid = (lo + hi) / 2;
        const int sm = sign(q.eval(mid));
        if (sm == 0) {
          lo = hi = mid;
          break;
        }
        (sm == shi ? hi : lo) = mid;
      }
      roots.push_back(((lo + hi) / 2).to_double());
      continue;
    }
    const numeric mid = (iv.lo + iv.hi) / 2;
    work.push_back({iv.lo, mid});
    work.push_back({mid, iv.hi});
  }
  std::sort(roots.begin(), roots.end());
  return roots;
}

std::vector<numeric> positive_rational_roots(const Poly& p) {
  std::vector<numeric> out;
  if (p.degree() <= 0) return out;
  GiNaC::symbol x("x");
  const GiNaC::ex f = GiNaC::factor(p.to_ex(x));
  auto take = [&](const GiNaC::ex& g) {
    if (g.is_polynomial(x) && g.degree(x) == 1) {
      const GiNaC::ex r = -g.coeff(x, 0) / g.coeff(x, 1);
      if (GiNaC::is_a<numeric>(r) && GiNaC::ex_to<numeric>(r) > 0) out.push_back(GiNaC::ex_to<numeric>(r));
    }
  };
  auto visit = [&](const GiNaC::ex& g) {
    if (GiNaC::is_a<GiNaC::power>(g))
      take(g.op(0));
    else
      take(g);
  };
  if (GiNaC::is_a<GiNaC::mul>(f))
    for (size_t i = 0; i < f.nops(); ++i) visit(f.op(i));
  else
    visit(f);
  std::sort(out.begin(), out.end(), [](const numeric& a, const numeric& b) { return a < b; });
  return out;
}

std::vector<std::complex<long double>> complex_roots(const Poly& p) {
  using C = std::complex<long double>;
  std::vector<C> z;
  const int n = p.degree();
  if (n <= 0) return z;
  const Poly m = p.monic();
  long double radius = 1;
  for (int i = 0; i < n; ++i) radius = std::max(radius, 1 + std::abs(static_cast<long double>(m.c[i].to_double())));
  for (int i = 0; i < n; ++i) z.push_back(std::polar(radius * 0.5L, 0.4L + 6.283185307179586L * i / n));
  for (int it = 0; it < 500; ++it) {
    long double change = 0;
    for (int i = 0; i < n; ++i) {
      C den = 1;
      for (int j = 0; j < n; ++j)
        if (j != i) den *= z[i] - z[j];
      if (std::abs(den) == 0) den = 1e-30L;
      const C step = m.eval(z[i]) / den;
      z[i] -= step;
      change = std::max(change, std::abs(step));
    }
    if (change < 1e-18L) break;
  }
  return z;
}

Rational Rational::make(Poly n, Poly d) {
  if (d.is_zero()) throw std::domain_error("rational function with zero denominator");
  if (n.is_zero()) return {Poly(), Poly::constant(1)};
  const Poly g = gcd(n, d);
  n = divmod(n, g).first;
  d = divmod(d, g).first;
  const numeric l = d.lead();
  return {numeric(1) / l * n, numeric(1) / l * d};
}
GiNaC::ex Rational::to_ex(const GiNaC::symbol& s) const { return num.to_ex(s) / den.to_ex(s); }
Rational operator+(const Rational& a, const Rational& b) {
  return Rational::make(a.num * b.den + b.num * a.den, a.den * b.den);
}
Rational operator-(const Rational& a, const Rational& b) { return a + Rational{numeric(-1) * b.num, b.den}; }
Rational reciprocal(const Rational& a) { return Rational::make(a.den, a.num); }
Rational rational_from_ex(const GiNaC::ex& e, const GiNaC::symbol& s, const std::string& what) {
  const GiNaC::ex nd = e.normal().numer_denom();
  return Rational::make(poly_from_ex(nd.op(0), s, what), poly_from_ex(nd.op(1), s, what));
}

}  // namespace isd::realise::detail
