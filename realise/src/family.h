// family.h — internal to isd_realise: a structure's admittance as a map from its element values to
// the normalised coefficients of Y, and the numerical fit of element values to given coefficients.
// Shared by the de-duplication (families.cpp) and the realisation by structure (realise.cpp).
#pragma once

#include "isd/realise/structures.h"

#include <ginac/ginac.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace isd::realise::family_fit {

/// A polynomial in the element values: Σ c·Π p_i^e_i, evaluated at log p (so p stays positive).
struct Poly {
  struct Term {
    double c;
    std::vector<int> e;
  };
  std::vector<Term> terms;

  template <typename T>
  T operator()(const T* logp) const {
    T sum = T(0);
    for (const Term& t : terms) {
      T log_term = T(0);
      for (size_t i = 0; i < t.e.size(); ++i)
        if (t.e[i]) log_term += double(t.e[i]) * logp[i];
      sum += t.c * exp(log_term);
    }
    return sum;
  }
};

/// A structure's admittance as the normalised coefficient map p ↦ (c_j(p)/c_ref(p))_j over its support.
struct Family {
  std::string signature;    ///< degrees and support: equal families have equal signatures
  std::vector<Poly> coeff;  ///< the support's coefficients, numerator's (ascending) then denominator's
  size_t ref = 0;           ///< the denominator's leading coefficient, the normaliser
  size_t params = 0;

  std::vector<double> normalised(const std::vector<double>& logp) const {
    std::vector<double> out(coeff.size());
    const double r = coeff[ref](logp.data());
    for (size_t j = 0; j < coeff.size(); ++j) out[j] = coeff[j](logp.data()) / r;
    return out;
  }
};

/// The signature of an admittance N/D in s: "dn/dd:" then per coefficient (ascending) '0' or the
/// tag ('n' numerator, 'd' denominator), '|' after each polynomial.
std::string support_signature(const GiNaC::ex& num, const GiNaC::ex& den, const GiNaC::symbol& s);

Family family_of(const Structure& s);

/// Fits f's log-values to the target normalised coefficients from `starts` seeded starts (log p
/// uniform in [−3, 3], offset by `centre` when given one per parameter); returns the smallest final
/// Ceres cost ½Σ(c_j/c_ref/t_j − 1)² and leaves the best log-values in `best`. Stops at the first
/// start whose cost is below `good_enough`.
double fit_family(const Family& f, const std::vector<double>& target, std::mt19937_64& rng, int starts,
                  std::vector<double>& best, double good_enough = 1e-18);

}  // namespace isd::realise::family_fit
