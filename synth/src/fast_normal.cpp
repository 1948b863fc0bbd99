// detail::cheap_normal (derive_internal.hpp): normal() without GiNaC's gcd over every symbol where an
// expression names many symbols but its denominator only a few.
#include "derive_internal.hpp"

#include <map>

namespace isd::synth::detail {
namespace {

using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::is_a;
using GiNaC::is_exactly_a;
using GiNaC::numeric;
using GiNaC::symbol;

// Beyond this many symbols GiNaC's gcd, which takes the degree of both polynomials in every symbol
// they name, costs the square of the count (10⁴ parameters in one stiffness: minutes).
constexpr size_t kManySymbols = 32;

void symbols_of(const ex& e, GiNaC::exset& out) {
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (is_a<symbol>(*it)) out.insert(*it);
}

bool many_symbols(const ex& e, size_t limit) {
  GiNaC::exset seen;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (is_a<symbol>(*it) && seen.insert(*it).second && seen.size() > limit) return true;
  return false;
}

/// e = num/den with num and den polynomials (not expanded), den of few symbols; false otherwise
/// (a function, a float, a sum of many symbols under a negative power).
bool fraction(const ex& e, ex& num, ex& den) {
  if (is_exactly_a<numeric>(e)) {
    const numeric& n = ex_to<numeric>(e);
    if (!n.is_rational()) return false;
    num = n.numer();
    den = n.denom();
    return true;
  }
  if (is_a<symbol>(e)) {
    num = e;
    den = 1;
    return true;
  }
  if (is_exactly_a<GiNaC::add>(e) || is_exactly_a<GiNaC::mul>(e)) {
    const bool sum = is_exactly_a<GiNaC::add>(e);
    std::vector<ex> nums(e.nops()), dens(e.nops());
    for (size_t i = 0; i < e.nops(); ++i)
      if (!fraction(e.op(i), nums[i], dens[i])) return false;
    if (!sum) {
      num = 1, den = 1;
      for (size_t i = 0; i < e.nops(); ++i) num = num * nums[i], den = den * dens[i];
      return true;
    }
    den = 1;
    for (const ex& d : dens) den = GiNaC::lcm(den, d.expand());
    // One add of all terms: `+=` term by term would rebuild the sum each time (quadratic).
    GiNaC::exvector terms;
    for (size_t i = 0; i < e.nops(); ++i) {
      ex q;
      if (!GiNaC::divide(den, dens[i].expand(), q)) return false;
      terms.push_back(nums[i] * q);
    }
    num = GiNaC::add(terms);
    return true;
  }
  if (is_exactly_a<GiNaC::power>(e) && e.op(1).info(GiNaC::info_flags::integer)) {
    const int k = ex_to<numeric>(e.op(1)).to_int();
    ex n, d;
    if (!fraction(e.op(0), n, d)) return false;
    if (k < 0 && many_symbols(n, kManySymbols)) return false;
    num = GiNaC::pow(k >= 0 ? n : d, k >= 0 ? k : -k);
    den = GiNaC::pow(k >= 0 ? d : n, k >= 0 ? k : -k);
    return true;
  }
  return false;
}

}  // namespace

ex cheap_normal(const ex& e) {
  // Few symbols: GiNaC's own normal(), so that small networks keep exactly the forms they had.
  if (!many_symbols(e, kManySymbols)) return e.normal();
  ex num, den;
  if (!fraction(e, num, den)) return e.normal();
  num = num.expand();
  den = den.expand();
  if (num.is_zero()) return 0;
  if (many_symbols(den, kManySymbols)) return e.normal();
  // A common factor of num and den is free of the symbols den does not name, so it divides every
  // coefficient of num as a polynomial in those: gcd(den, those coefficients), each of few symbols.
  GiNaC::exset in_den;
  symbols_of(den, in_den);
  std::map<ex, ex, GiNaC::ex_is_less> coefficient;  // monomial in the other symbols → its coefficient
  const size_t terms = is_exactly_a<GiNaC::add>(num) ? num.nops() : 1;
  for (size_t t = 0; t < terms; ++t) {
    const ex term = terms == 1 ? num : num.op(t);
    ex mono = 1, coeff = 1;
    const size_t factors = is_exactly_a<GiNaC::mul>(term) ? term.nops() : 1;
    for (size_t i = 0; i < factors; ++i) {
      const ex f = factors == 1 ? term : term.op(i);
      const ex base = is_exactly_a<GiNaC::power>(f) ? f.op(0) : f;
      (is_a<symbol>(base) && !in_den.count(base) ? mono : coeff) *= f;
    }
    coefficient[mono] += coeff;
  }
  ex g = den;
  for (const auto& [mono, c] : coefficient) {
    if (is_exactly_a<numeric>(g) && !ex_to<numeric>(g).is_integer()) break;
    g = GiNaC::gcd(g, c.expand());
    if (g.is_equal(1)) break;
  }
  if (g.is_equal(1)) return num / den;
  // Divide coefficient by coefficient: each has few symbols, where num as a whole has many.
  GiNaC::exvector reduced;
  ex d, q;
  for (const auto& [mono, c] : coefficient) {
    if (!GiNaC::divide(c.expand(), g, q)) return e.normal();
    reduced.push_back(q * mono);
  }
  if (!GiNaC::divide(den, g, d)) return e.normal();
  return GiNaC::add(reduced) / d;
}

}  // namespace isd::synth::detail
