// family.cpp — a structure's admittance family as a coefficient map, and the seeded Ceres fit of
// element values to normalised coefficients (family.h).
#include "family.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace isd::realise::family_fit {
namespace {

Poly to_poly(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& syms) {
  Poly p;
  const GiNaC::ex x = e.expand();
  auto add = [&](const GiNaC::ex& term) {
    Poly::Term t{1.0, std::vector<int>(syms.size(), 0)};
    GiNaC::ex rest = term;
    for (size_t i = 0; i < syms.size(); ++i) {
      const int d = rest.degree(syms[i]);
      t.e[i] = d;
      rest = rest.coeff(syms[i], d);
    }
    if (!GiNaC::is_a<GiNaC::numeric>(rest)) throw std::logic_error("structure admittance: not a polynomial");
    t.c = GiNaC::ex_to<GiNaC::numeric>(rest).to_double();
    p.terms.push_back(std::move(t));
  };
  if (GiNaC::is_exactly_a<GiNaC::add>(x))
    for (size_t i = 0; i < x.nops(); ++i) add(x.op(i));
  else if (!x.is_zero())
    add(x);
  // GiNaC's term order changes from run to run (hashes seeded from addresses): sorted by exponents,
  // the sum is evaluated in the same order, and rounds the same, every time.
  std::sort(p.terms.begin(), p.terms.end(), [](const Poly::Term& a, const Poly::Term& b) { return a.e > b.e; });
  return p;
}

/// Residuals of fitting family `f`'s log-values to target normalised coefficients: c_j/c_ref/t_j − 1.
struct FitCost {
  const Family* f;
  const std::vector<double>* target;
  template <typename T>
  bool operator()(T const* const* x, T* r) const {
    const T ref = f->coeff[f->ref](x[0]);
    for (size_t j = 0; j < f->coeff.size(); ++j) r[j] = f->coeff[j](x[0]) / ref / (*target)[j] - T(1);
    return true;
  }
};

}  // namespace

Family family_of(const Structure& s) {
  const GiNaC::symbol laplace("s");
  std::vector<GiNaC::symbol> syms;
  const GiNaC::ex y = structure_admittance(s, laplace, &syms);
  const GiNaC::ex nd = y.numer_denom();
  const GiNaC::ex num = nd.op(0).expand(), den = nd.op(1).expand();
  Family f;
  f.params = syms.size();
  const int dn = num.degree(laplace), dd = den.degree(laplace);
  f.signature = std::to_string(dn) + "/" + std::to_string(dd) + ":";
  for (const auto& [poly, deg, tag] : {std::tuple{num, dn, 'n'}, std::tuple{den, dd, 'd'}}) {
    for (int k = 0; k <= deg; ++k) {
      const GiNaC::ex c = poly.coeff(laplace, k);
      f.signature += c.is_zero() ? '0' : tag;
      if (c.is_zero()) continue;
      if (tag == 'd' && k == deg) f.ref = f.coeff.size();
      f.coeff.push_back(to_poly(c, syms));
    }
    f.signature += '|';
  }
  return f;
}

std::string support_signature(const GiNaC::ex& num, const GiNaC::ex& den, const GiNaC::symbol& s) {
  const int dn = num.degree(s), dd = den.degree(s);
  std::string sig = std::to_string(dn) + "/" + std::to_string(dd) + ":";
  for (const auto& [poly, deg, tag] : {std::tuple{num, dn, 'n'}, std::tuple{den, dd, 'd'}}) {
    for (int k = 0; k <= deg; ++k) sig += poly.coeff(s, k).is_zero() ? '0' : tag;
    sig += '|';
  }
  return sig;
}

double fit_family(const Family& f, const std::vector<double>& target, std::mt19937_64& rng, int starts,
                  std::vector<double>& best, double good_enough) {
  std::uniform_real_distribution<double> start(-3.0, 3.0);
  double best_cost = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < starts; ++attempt) {
    std::vector<double> x(f.params);
    for (double& v : x) v = start(rng);
    ceres::Problem problem;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<FitCost, 8>(new FitCost{&f, &target});
    cost->AddParameterBlock(static_cast<int>(f.params));
    cost->SetNumResiduals(static_cast<int>(f.coeff.size()));
    problem.AddResidualBlock(cost, nullptr, x.data());
    for (size_t i = 0; i < f.params; ++i) {  // e^±25: far beyond any real fit, and exp() stays finite
      problem.SetParameterLowerBound(x.data(), static_cast<int>(i), -25);
      problem.SetParameterUpperBound(x.data(), static_cast<int>(i), 25);
    }
    ceres::Solver::Options options;
    options.max_num_iterations = 200;
    options.function_tolerance = 1e-20;
    options.gradient_tolerance = 1e-20;
    options.parameter_tolerance = 1e-16;
    options.num_threads = 1;
    options.linear_solver_type = ceres::DENSE_QR;  // a handful of unknowns
    options.logging_type = ceres::SILENT;
    options.max_num_consecutive_invalid_steps = 50;  // a step into overflow is retried shorter
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      best = x;
    }
    // cost = ½Σr²: below 1e-18 every relative residual is below ~1e-9.
    if (best_cost < good_enough) break;
  }
  return best_cost;
}

}  // namespace isd::realise::family_fit
