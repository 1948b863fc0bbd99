// distinct_by_admittance(): structures with the same admittance family are one candidate
// (isd/realise/structures.h, docs/search.md "De-duplication").
//
// Y(s; p) = N(s; p)/D(s; p) in lowest terms (GiNaC's normal form: the gcd is cancelled exactly, for
// symbolic p). Two structures have the same family when the sets { Y(·; p) : p > 0 } coincide. The
// test has two stages:
//  1. a necessary condition, exact: the same degrees of N and D and the same support (which of their
//     coefficients are non-zero polynomials in p) — a function's reduced form is unique up to a
//     common factor, so its support is a property of the function at generic p;
//     and the same dimension (the rank of the map's Jacobian at a seeded point: a family with a
//     redundant element, k ∥ k, has fewer dimensions than elements);
//  2. containment both ways, numerical: at seeded sample points of one family, the other's element
//     values are fitted (Ceres, in log p so they stay positive, several seeded starts) to the
//     normalised coefficients c_j/c_ref; the fit must reproduce them to 1e-9 relative. A family
//     reached only in a limit (an element value → 0 or ∞) is not contained: p > 0 is finite.
#include "family.h"
#include "isd/realise/structures.h"

#include <Eigen/SVD>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace isd::realise {
namespace {

using family_fit::Family;
using family_fit::family_of;
using family_fit::fit_family;

/// The family's dimension: the rank of d(normalised coefficients)/d(log p) at a seeded point, by
/// central differences (the rank gap of these polynomial maps is many orders above the 1e-6 cut).
int dimension(const Family& f, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> sample(-1.0, 1.0);
  std::vector<double> logp(f.params);
  for (double& v : logp) v = sample(rng);
  Eigen::MatrixXd jac(f.coeff.size(), f.params);
  const double h = 1e-5;
  for (size_t i = 0; i < f.params; ++i) {
    std::vector<double> up = logp, down = logp;
    up[i] += h;
    down[i] -= h;
    const std::vector<double> a = f.normalised(up), b = f.normalised(down), c = f.normalised(logp);
    for (size_t j = 0; j < f.coeff.size(); ++j)
      jac(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = (a[j] - b[j]) / (2 * h * c[j]);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac);
  svd.setThreshold(1e-6);
  return static_cast<int>(svd.rank());
}

bool fits(const Family& f, const std::vector<double>& target, std::mt19937_64& rng) {
  std::vector<double> x;
  return fit_family(f, target, rng, 8, x) < 1e-18;
}

/// Every one of `a`'s seeded sample points lies in family `b`.
bool contained(const Family& a, const Family& b, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> sample(-1.0, 1.0);
  for (int k = 0; k < 2; ++k) {
    std::vector<double> logp(a.params);
    for (double& v : logp) v = sample(rng);
    if (!fits(b, a.normalised(logp), rng)) return false;
  }
  return true;
}

}  // namespace

Distinct distinct_by_admittance(const std::vector<Structure>& candidates, std::uint64_t seed) {
  Distinct out;
  out.merged_into.resize(candidates.size());
  std::vector<Family> families;
  families.reserve(candidates.size());
  std::mt19937_64 dim_rng(seed);
  for (const Structure& s : candidates) {
    families.push_back(family_of(s));
    families.back().signature += std::to_string(dimension(families.back(), dim_rng));
  }
  std::map<std::string, std::vector<size_t>> kept_by_signature;
  for (size_t i = 0; i < candidates.size(); ++i) {
    out.merged_into[i] = i;
    std::vector<size_t>& group = kept_by_signature[families[i].signature];
    for (size_t k : group) {
      // Each pair's own stream: the outcome does not depend on which pairs were tested before.
      std::mt19937_64 rng(seed ^ (0x9E3779B97F4A7C15ULL * (i + 1)) ^ (0xC2B2AE3D27D4EB4FULL * (k + 1)));
      if (contained(families[i], families[k], rng) && contained(families[k], families[i], rng)) {
        out.merged_into[i] = k;
        break;
      }
    }
    if (out.merged_into[i] == i) {
      group.push_back(i);
      out.kept.push_back(candidates[i]);
    }
  }
  return out;
}

}  // namespace isd::realise
