// The cache hoister: every parameter-only coefficient of an expression becomes one cache entry
// that prepare() computes once per parameter set (isd/codegen/emit.h, docs/codegen.md).
#include "emit_internal.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen::detail {

namespace {
// Distributing a product over sums multiplies term counts; beyond this the factor stays whole.
constexpr size_t kMaxDistributedTerms = 256;
}  // namespace

CacheHoister::CacheHoister(const DerivedModel& dm) {
  for (const auto& s : dm.states) vars_.push_back(s);
  for (const auto& s : dm.inputs) vars_.push_back(s);
  for (size_t i = 0; i < dm.params.size(); ++i) pbind_[dm.params[i]] = "p[" + std::to_string(i) + "]";
  bind_implicit(dm, pbind_);
  for (size_t j = 0; j < dm.states.size(); ++j) {
    hot_[dm.states[j]] = "x[" + std::to_string(j) + "]";
    batch_[dm.states[j]] = soa("x", j);
  }
  for (size_t k = 0; k < dm.inputs.size(); ++k) {
    hot_[dm.inputs[k]] = "u[" + std::to_string(k) + "]";
    batch_[dm.inputs[k]] = soa("u", k);
  }
  keyb_ = pbind_;
  keyb_.insert(hot_.begin(), hot_.end());
}

ex CacheHoister::hoist(const ex& e) {
  std::map<std::string, std::pair<ex, ex>> groups;  // key of μ → (μ, Σ coefficients)
  for (auto& [coef, mono] : terms(e)) {
    // Group by the unsigned monomial, so that the sign GiNaC happened to give a power of a sum
    // goes into the coefficient, never into which cache entry is made.
    const auto [key, negative] = canonical_signed_key(mono, hot_);
    auto [it, inserted] = groups.try_emplace(key, negative ? ex(-mono) : mono, 0);
    (void)inserted;
    it->second.second += negative ? ex(-coef) : coef;
  }
  // Monomials whose coefficients are one cache entry (or its negative) are summed first and
  // multiplied once: c·x0 − c·x2 becomes c·(x0 − x2), one load and one product instead of two
  // of each (the batch kernels are throughput-bound), and the difference is shared by CSE.
  ex out = 0;
  std::map<size_t, ex> by_entry;  // cache index → Σ ±μ, ordered by index (deterministic)
  for (auto& kv : groups) {
    const ex& mono = kv.second.first;
    const ex& coef = kv.second.second;
    if (coef.is_zero() || coef.expand().is_zero()) continue;
    if (is_exactly_a<numeric>(coef)) {
      out += coef * mono;
      continue;
    }
    const auto [k, negative] = cache_index(coef);
    by_entry[k] += negative ? ex(-mono) : mono;
  }
  for (const auto& [k, sum] : by_entry) out += cache_sym_[k] * sum;
  return out;
}

bool CacheHoister::has_param(const ex& e) const {
  // One walk over e with a lookup per symbol: e.has(p) for every parameter would cost
  // (parameters × size of e), minutes for a stiffness that sums 10⁴ parameters.
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<GiNaC::symbol>(*it) && pbind_.count(*it)) return true;
  return false;
}

bool CacheHoister::param_only(const ex& e) const {
  for (const auto& v : vars_)
    if (e.has(v)) return false;
  return true;
}

CacheHoister::Terms CacheHoister::terms(const ex& e) {
  if (param_only(e)) return {{e, 1}};
  if (is_exactly_a<symbol>(e)) return {{1, e}};
  // A sum of states and inputs alone (x1 − x2, a spring's extension) stays whole, as the force
  // law wrote it: k1·(x1 − x2)/m2 − k2·(x2 − q)/m2 then keeps one product per force instead of
  // merging the two forces' x2 terms into −(k1 + k2)/m2 · x2 (one product more), and the
  // difference is shared with the other equations by CSE.
  if (is_exactly_a<add>(e) && !has_param(e)) return {{1, e}};
  if (is_exactly_a<add>(e)) {
    Terms out;
    for (const ex& op : ordered_ops(e)) {
      Terms t = terms(op);
      out.insert(out.end(), t.begin(), t.end());
    }
    return out;
  }
  if (is_exactly_a<mul>(e)) {
    // (param-only) × (one sum of forces), e.g. −(c·(v_mid − v2) + k1·(x1 − x2))/m1: the sum is
    // hoisted on its own and scaled once, as the physics writes it (forces, then ÷ mass),
    // rather than distributed into a coefficient per force and equation. Equal force sums in
    // several equations are then one temporary.
    {
      ex scale = 1, sum;
      bool one_sum = true;
      for (size_t i = 0; i < e.nops() && one_sum; ++i) {
        if (param_only(e.op(i)))
          scale *= e.op(i);
        else if (is_exactly_a<add>(e.op(i)) && sum.is_zero())
          sum = e.op(i);
        else
          one_sum = false;
      }
      if (one_sum && !sum.is_zero() && has_param(sum)) {
        // GiNaC may hold −(a + b) as (−a − b) in one run and not the next: orient the sum first,
        // or the signs of the cache entries it creates would vary.
        if (canonical_signed_key(sum, keyb_).second) sum = -sum, scale = -scale;
        return {{scale, hoist(sum)}};
      }
    }
    Terms acc{{1, 1}};
    for (const ex& op : ordered_ops(e)) {
      Terms f = terms(op);
      if (acc.size() * f.size() > kMaxDistributedTerms) f = {{1, hoist(op)}};
      Terms next;
      next.reserve(acc.size() * f.size());
      for (const auto& a : acc)
        for (const auto& b : f) next.emplace_back(a.first * b.first, a.second * b.second);
      acc = std::move(next);
    }
    return acc;
  }
  if (is_exactly_a<power>(e) || is_a<function>(e)) {
    // A power of a sum or a function stays whole (expanding (x1-x2)^3 would cost more than it
    // saves); its operands are hoisted in turn.
    HoistArgs h(this);
    return {{1, e.map(h)}};
  }
  throw std::invalid_argument("codegen: cannot translate the expression kind '" +
                              std::string(GiNaC::ex_to<GiNaC::basic>(e).class_name()) + "'");
}

std::pair<size_t, bool> CacheHoister::cache_index(const ex& coef) {
  const std::string key = canonical_key(coef, pbind_);
  if (auto it = cache_index_.find(key); it != cache_index_.end()) return {static_cast<size_t>(it->second), false};
  if (auto it = cache_index_.find(canonical_key(-coef, pbind_)); it != cache_index_.end())
    return {static_cast<size_t>(it->second), true};
  const size_t k = cache_sym_.size();
  symbol s("isd_cache_" + std::to_string(k));
  cache_sym_.push_back(s);
  cache_expr_.push_back(coef);
  cache_index_.emplace(key, static_cast<int>(k));
  hot_[s] = "cache[" + std::to_string(k) + "]";
  batch_[s] = soa("cache", k);
  return {k, false};
}

std::vector<ex> CacheHoister::ordered_ops(const ex& e) const {
  std::vector<std::pair<std::string, ex>> keyed;
  for (size_t i = 0; i < e.nops(); ++i) keyed.emplace_back(canonical_key(e.op(i), keyb_), e.op(i));
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ex> out;
  for (auto& k : keyed) out.push_back(k.second);
  return out;
}

}  // namespace isd::codegen::detail
