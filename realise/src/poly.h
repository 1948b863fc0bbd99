// realise/src/poly.h — exact univariate polynomials over the rationals (internal to isd_realise).
//
// Positive-realness and the synthesis methods need exact polynomial arithmetic in one variable
// (Euclid, Sturm sequences, square-free parts, remainders modulo a factor). GiNaC's `ex` can do it,
// but a plain vector of GiNaC::numeric keeps every step exact, cheap and free of term-order issues.
#pragma once

#include <ginac/ginac.h>

#include <complex>
#include <string>
#include <utility>
#include <vector>

namespace isd::realise::detail {

/// c[i] is the coefficient of x^i; no trailing zeros (the zero polynomial is empty).
struct Poly {
  std::vector<GiNaC::numeric> c;

  Poly() = default;
  explicit Poly(std::vector<GiNaC::numeric> coeffs);
  static Poly constant(const GiNaC::numeric& a);
  static Poly monomial(const GiNaC::numeric& a, int degree);

  int degree() const { return static_cast<int>(c.size()) - 1; }  ///< −1 for zero
  bool is_zero() const { return c.empty(); }
  GiNaC::numeric lead() const { return c.empty() ? GiNaC::numeric(0) : c.back(); }
  GiNaC::numeric at(int i) const { return i >= 0 && i < static_cast<int>(c.size()) ? c[i] : GiNaC::numeric(0); }
  GiNaC::numeric eval(const GiNaC::numeric& x) const;
  std::complex<long double> eval(std::complex<long double> x) const;
  long double eval_ld(long double x) const;
  Poly derivative() const;
  Poly monic() const;
  /// p(−x).
  Poly reflect() const;
  GiNaC::ex to_ex(const GiNaC::symbol& x) const;
};

Poly operator+(const Poly& a, const Poly& b);
Poly operator-(const Poly& a, const Poly& b);
Poly operator*(const Poly& a, const Poly& b);
Poly operator*(const GiNaC::numeric& k, const Poly& a);
bool operator==(const Poly& a, const Poly& b);
/// Quotient and remainder: a = q·b + r, deg r < deg b. b must not be zero.
std::pair<Poly, Poly> divmod(const Poly& a, const Poly& b);
/// Monic greatest common divisor (zero when both are zero).
Poly gcd(const Poly& a, const Poly& b);
/// The inverse of a modulo m (a and m coprime): u with u·a ≡ 1 (mod m).
Poly inverse_mod(const Poly& a, const Poly& m);

/// A polynomial in x from an expression; throws std::invalid_argument when a coefficient is not a
/// rational number (`what` names the expression in the message).
Poly poly_from_ex(const GiNaC::ex& e, const GiNaC::symbol& x, const std::string& what);

/// Square-free decomposition (Yun): p = lc · Π f_i^i; result[i-1] = f_i (monic, possibly 1).
std::vector<Poly> squarefree_decomposition(const Poly& p);
/// Number of distinct real roots in (lo, hi]; `hi_inf` makes hi = +∞.
int sturm_count(const Poly& p, const GiNaC::numeric& lo, const GiNaC::numeric& hi, bool hi_inf);
/// True when p(x) ≥ 0 for every x ≥ 0 (exact).
bool nonnegative_on_halfline(const Poly& p);
/// The distinct real roots of p in (0, ∞), to about 1e-15 relative (isolated exactly by Sturm sequences).
std::vector<double> positive_roots(const Poly& p);
/// The distinct positive rational roots of p (exact).
std::vector<GiNaC::numeric> positive_rational_roots(const Poly& p);
/// All complex roots (with multiplicity), numerically (Durand–Kerner, long double). For messages.
std::vector<std::complex<long double>> complex_roots(const Poly& p);

/// A rational function N/D with coprime N, D and monic D.
struct Rational {
  Poly num, den;
  static Rational make(Poly n, Poly d);  ///< cancels the gcd, makes D monic; D must not be zero
  GiNaC::ex to_ex(const GiNaC::symbol& s) const;
  bool is_zero() const { return num.is_zero(); }
  int degree() const { return std::max(num.degree(), den.degree()); }
};
Rational operator+(const Rational& a, const Rational& b);
Rational operator-(const Rational& a, const Rational& b);
Rational reciprocal(const Rational& a);  ///< a must not be zero
Rational rational_from_ex(const GiNaC::ex& e, const GiNaC::symbol& s, const std::string& what);

/// Re Y(jω) = a(x)/b(x) with x = ω², a/b reduced and b > 0 (b the squared modulus of the
/// denominator). Defined in positive_real.cpp.
std::pair<Poly, Poly> real_part_on_axis(const Rational& y);

}  // namespace isd::realise::detail
