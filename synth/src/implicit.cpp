// The numbers behind the M-form route's stand-ins (isd/synth/implicit.h, docs/derivation.md).
#include "isd/synth/implicit.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>

namespace isd::synth {
namespace {

using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::is_a;
using GiNaC::numeric;

/// Gauss–Jordan elimination with partial pivoting of the k×k row-major `a` (destroyed) into `inv`,
/// with det. T is GiNaC::numeric (exact rationals) or double. Returns false when a pivot is exactly
/// zero (a singular matrix: det = 0, inv untouched).
template <class T, class Abs>
bool invert(std::vector<T> a, size_t k, std::vector<T>& inv, T& det, Abs abs_of) {
  inv.assign(k * k, T(0));
  for (size_t i = 0; i < k; ++i) inv[i * k + i] = T(1);
  det = T(1);
  for (size_t c = 0; c < k; ++c) {
    size_t piv = c;
    for (size_t r = c + 1; r < k; ++r)
      if (abs_of(a[piv * k + c]) < abs_of(a[r * k + c])) piv = r;
    if (a[piv * k + c] == T(0)) {
      det = T(0);
      return false;
    }
    if (piv != c) {
      for (size_t j = 0; j < k; ++j)
        std::swap(a[c * k + j], a[piv * k + j]), std::swap(inv[c * k + j], inv[piv * k + j]);
      det = -det;
    }
    const T p = a[c * k + c];
    det = det * p;
    for (size_t j = 0; j < k; ++j) a[c * k + j] = a[c * k + j] / p, inv[c * k + j] = inv[c * k + j] / p;
    for (size_t r = 0; r < k; ++r) {
      if (r == c || a[r * k + c] == T(0)) continue;
      const T f = a[r * k + c];
      for (size_t j = 0; j < k; ++j)
        a[r * k + j] = a[r * k + j] - f * a[c * k + j], inv[r * k + j] = inv[r * k + j] - f * inv[c * k + j];
    }
  }
  return true;
}

numeric number_of(const ex& e, const std::string& what) {
  const ex v = e.evalf();
  if (!is_a<numeric>(v) || !ex_to<numeric>(v).is_real())
    throw Error(SourceLoc{"implicit_values", 0, 0}, what + " is not a real number: " + canonical_string(v));
  return ex_to<numeric>(v);
}

/// The stand-ins of block b from M evaluated at `values`: exact when every entry is rational.
void block_values(const ImplicitBlock& b, const GiNaC::exmap& values, GiNaC::exmap& out) {
  const size_t k = b.M.rows();
  std::vector<ex> entries(k * k);
  bool rational = true;
  for (unsigned r = 0; r < k; ++r)
    for (unsigned c = 0; c < k; ++c) {
      entries[r * k + c] = b.M(r, c).subs(values, GiNaC::subs_options::no_pattern);
      rational = rational && is_a<numeric>(entries[r * k + c]) && ex_to<numeric>(entries[r * k + c]).is_rational();
    }
  if (rational) {
    std::vector<numeric> a(k * k), inv;
    for (size_t i = 0; i < k * k; ++i) a[i] = ex_to<numeric>(entries[i]);
    numeric det;
    const bool ok = invert(a, k, inv, det, [](const numeric& x) { return GiNaC::abs(x); });
    out[b.det] = det;
    for (unsigned r = 0; r < k; ++r)
      for (unsigned c = r; c < k; ++c) out[b.inverse(r, c)] = ok ? inv[r * k + c] : numeric(0);
    return;
  }
  std::vector<double> a(k * k), inv;
  for (size_t i = 0; i < k * k; ++i) a[i] = number_of(entries[i], "an entry of the inertance matrix").to_double();
  double det = 0;
  const bool ok = invert(a, k, inv, det, [](double x) { return std::fabs(x); });
  out[b.det] = numeric(det);
  // W of a singular block is 0 (GiNaC has no NaN): its condition det = 0 refuses the design.
  for (unsigned r = 0; r < k; ++r)
    for (unsigned c = r; c < k; ++c) {
      // The symmetric mean: the elimination's rounding makes inv(r, c) and inv(c, r) differ slightly.
      const double w = ok ? 0.5 * (inv[r * k + c] + inv[c * k + r]) : 0.0;
      out[b.inverse(r, c)] = numeric(w);
    }
}

double value_at(const ex& e, const GiNaC::exmap& values, const std::string& what) {
  return number_of(e.subs(values, GiNaC::subs_options::no_pattern), what).to_double();
}

GiNaC::exmap parameter_values(const DerivedModel& m, const std::vector<double>& p) {
  if (p.size() != m.params.size())
    throw Error(SourceLoc{"numeric_linearisation", 0, 0},
                "expected " + std::to_string(m.params.size()) + " parameter values, got " + std::to_string(p.size()));
  GiNaC::exmap values;
  for (size_t i = 0; i < p.size(); ++i) values[m.params[i]] = numeric(p[i]);
  return values;
}

}  // namespace

GiNaC::exmap implicit_values(const DerivedModel& m, const GiNaC::exmap& values) {
  GiNaC::exmap out = values;
  for (const ImplicitBlock& b : m.implicit_blocks) block_values(b, values, out);
  return out;
}

NumericLinearisation numeric_linearisation(const DerivedModel& m, const std::vector<double>& p) {
  const GiNaC::exmap values = implicit_values(m, parameter_values(m, p));
  for (const ImplicitBlock& b : m.implicit_blocks)
    if (ex_to<numeric>(values.at(b.det)).is_zero())
      throw Error(SourceLoc{"numeric_linearisation", 0, 0}, "the inertance matrix of the coupled block '" +
                                                                b.nodes.front() + "' … '" + b.nodes.back() +
                                                                "' is singular at these parameter values");
  NumericLinearisation out;
  out.n = m.A.rows();
  out.nu = m.B.cols();
  out.ny = m.C.rows();
  auto fill = [&](const GiNaC::matrix& X, std::vector<double>& v, const char* name) {
    v.assign(X.rows() * X.cols(), 0.0);
    for (unsigned r = 0; r < X.rows(); ++r)
      for (unsigned c = 0; c < X.cols(); ++c)
        if (!X(r, c).is_zero()) v[r * X.cols() + c] = value_at(X(r, c), values, std::string("an entry of ") + name);
  };
  fill(m.A, out.A, "A");
  fill(m.B, out.B, "B");
  fill(m.C, out.C, "C");
  fill(m.D, out.D, "D");
  return out;
}

int condition_failed(const DerivedModel& m, const std::vector<double>& p) {
  const GiNaC::exmap values = implicit_values(m, parameter_values(m, p));
  for (size_t k = 0; k < m.conditions.size(); ++k) {
    const double v = value_at(m.conditions[k].expr, values, "a condition");
    if (!(std::isfinite(v) && v != 0.0)) return static_cast<int>(k);
  }
  return -1;
}

ParameterDerivative::ParameterDerivative(const DerivedModel& m) : m_(m) {
  if (m.implicit_blocks.empty()) return;
  for (size_t b = 0; b < m.implicit_blocks.size(); ++b) {
    const GiNaC::matrix& W = m.implicit_blocks[b].inverse;
    for (unsigned r = 0; r < W.rows(); ++r)
      for (unsigned c = r; c < W.cols(); ++c) stand_in_.emplace(W(r, c), StandIn{b, r, c});
  }
  dM_.resize(m.params.size());
  for (size_t k = 0; k < m.params.size(); ++k) {
    dM_[k].resize(m.implicit_blocks.size());
    for (size_t b = 0; b < m.implicit_blocks.size(); ++b) {
      const GiNaC::matrix& M = m.implicit_blocks[b].M;
      for (unsigned r = 0; r < M.rows(); ++r)
        for (unsigned c = 0; c < M.cols(); ++c) {
          const ex d = M(r, c).diff(m.params[k]).normal();
          if (!d.is_zero()) dM_[k][b].push_back({r, c, d});
        }
    }
  }
}

GiNaC::ex ParameterDerivative::operator()(const GiNaC::ex& e, size_t k) const {
  ex d = e.diff(m_.params[k]);
  if (stand_in_.empty()) return d;
  std::set<ex, GiNaC::ex_is_less> present;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (is_a<GiNaC::symbol>(*it) && stand_in_.count(*it)) present.insert(*it);
  for (const ex& w : present) {
    const StandIn& s = stand_in_.at(w);
    const std::vector<Entry>& dM = dM_[k][s.block];
    if (dM.empty()) continue;
    const GiNaC::matrix& W = m_.implicit_blocks[s.block].inverse;
    ex dw = 0;  // (−W ∂M/∂p W)_(row, col)
    for (const Entry& en : dM) dw -= W(s.row, en.row) * en.value * W(en.col, s.col);
    d += e.diff(ex_to<GiNaC::symbol>(w)) * dw;
  }
  return d;
}

}  // namespace isd::synth
