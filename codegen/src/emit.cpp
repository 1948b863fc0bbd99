// The emitter: DerivedModel → NAME.h / NAME.cpp implementing the isd_model ABI (see isd/codegen/emit.h).
#include "isd/codegen/emit.h"

#include "isd/codegen/expr.h"

#include <cctype>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace isd::codegen {

std::uint64_t fnv1a64(std::string_view text, std::uint64_t h) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<size_t>(i)] = digits[v & 0xf];
  return s;
}

namespace {

using namespace GiNaC;
using isd::synth::DerivedModel;

constexpr const char* kHashPlaceholder = "@@ISD_SOURCE_HASH@@";
// Distributing a product over sums multiplies term counts; beyond this the factor stays whole.
constexpr size_t kMaxDistributedTerms = 256;

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string basename_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string soa(const std::string& array, size_t k) {
  return array + "[" + (k == 0 ? std::string("i") : std::to_string(k) + " * count + i") + "]";
}

class Emitter {
 public:
  explicit Emitter(const DerivedModel& dm) : dm_(dm) {
    for (const auto& s : dm.states) vars_.push_back(s);
    for (const auto& s : dm.inputs) vars_.push_back(s);
    for (size_t i = 0; i < dm.params.size(); ++i) pbind_[dm.params[i]] = "p[" + std::to_string(i) + "]";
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

  /// e rewritten as Σ cache_m · μ_m(x, u): no parameter left outside the cache.
  ex hoist(const ex& e) {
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

  const Bindings& params() const { return pbind_; }
  const Bindings& hot() const { return hot_; }
  const Bindings& batch() const { return batch_; }
  const std::vector<ex>& cache_exprs() const { return cache_expr_; }

 private:
  using Terms = std::vector<std::pair<ex, ex>>;  // (parameter-only coefficient, monomial in x, u)

  bool has_param(const ex& e) const {
    for (const auto& kv : pbind_)
      if (e.has(kv.first)) return true;
    return false;
  }

  bool param_only(const ex& e) const {
    for (const auto& v : vars_)
      if (e.has(v)) return false;
    return true;
  }

  struct HoistArgs : map_function {
    Emitter* self;
    explicit HoistArgs(Emitter* s) : self(s) {}
    ex operator()(const ex& e) override { return self->hoist(e); }
  };

  Terms terms(const ex& e) {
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
    throw std::invalid_argument("codegen: cannot translate the expression kind '" + std::string(GiNaC::ex_to<GiNaC::basic>(e).class_name()) + "'");
  }

  // (index of the cache entry holding ±coef, whether it holds −coef); a new entry when none does.
  std::pair<size_t, bool> cache_index(const ex& coef) {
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

  // The operands of a sum or product in canonical order, not GiNaC's (which varies from run to
  // run): nested hoists create cache entries as they go, so the order they are met in is the
  // order of the cache.
  std::vector<ex> ordered_ops(const ex& e) const {
    std::vector<std::pair<std::string, ex>> keyed;
    for (size_t i = 0; i < e.nops(); ++i) keyed.emplace_back(canonical_key(e.op(i), keyb_), e.op(i));
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<ex> out;
    for (auto& k : keyed) out.push_back(k.second);
    return out;
  }

  const DerivedModel& dm_;
  std::vector<ex> vars_;
  Bindings pbind_, hot_, batch_;
  Bindings keyb_;  // parameters, states and inputs: for ordering expressions canonically
  std::vector<symbol> cache_sym_;
  std::vector<ex> cache_expr_;
  std::map<std::string, int> cache_index_;
};

void check_model(const DerivedModel& dm) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("codegen: model '" + dm.name + "': " + what);
  };
  if (!is_identifier(dm.name)) fail("the name is not an identifier [A-Za-z_][A-Za-z0-9_]*");
  const size_t np = dm.params.size(), ns = dm.states.size(), ny = dm.outputs.size();
  if (dm.param_names.size() != np || dm.param_default.size() != np || dm.param_lo.size() != np ||
      dm.param_hi.size() != np)
    fail("parameter names, symbols, defaults and bounds differ in length");
  if (dm.state_names.size() != ns || dm.rhs.size() != ns) fail("state names, symbols and rhs differ in length");
  if (dm.output_names.size() != ny || dm.output_input_order.size() != ny)
    fail("output names, expressions and input orders differ in length");
  if (ns == 0) fail("the model has no states");
  for (double v : dm.param_default)
    if (!std::isfinite(v)) fail("a parameter default is not finite");
}

struct Function {
  std::string signature;
  std::vector<std::string> args;  // cast to void: not every function uses every argument
  std::string body;
  bool batch = false;
};

std::string render(const Function& f) {
  std::string s = f.signature + " {\n";
  for (const auto& a : f.args) s += "  (void)" + a + ";\n";
  if (f.batch) {
    s += "  for (size_t i = 0; i < count; ++i) {\n" + f.body + "  }\n";
  } else {
    s += f.body;
  }
  return s + "}\n";
}

template <class Join>
std::string list(size_t n, Join item) {
  std::string s;
  for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + item(i);
  return s;
}

/// The fused road kernels (isd_model::simulate_road / simulate_road_batch): the whole RK4 loop of
/// the augmented system with the rhs and output blocks printed inline, so that nothing is called
/// through a pointer on the hot path. The arithmetic is that of the generic simulator, statement
/// for statement (sim/src/road_step.hpp, sim/src/analysis.cpp), so the two agree to rounding.
struct KernelInputs {
  const DerivedModel* dm;
  const Bindings* hot;    // cache → cache[k]
  const std::vector<ex>* f;
  const std::vector<ex>* h;
  size_t n_hot_cache;     // f and h read cache entries 0 … n_hot_cache − 1 only (hoisted first)
};

std::string road_kernels(const KernelInputs& in) {
  const DerivedModel& dm = *in.dm;
  const size_t ns = dm.states.size(), ny = dm.outputs.size();
  const std::string NS = std::to_string(ns), NY = std::to_string(ny);
  // Bindings for one stage: states → `xs[j]`, inputs → `us[k]`, cache as in `base`.
  auto bind = [&](const Bindings& base, const std::string& xs, const std::string& us) {
    Bindings b = base;
    for (size_t j = 0; j < ns; ++j) b[dm.states[j]] = xs + "[" + std::to_string(j) + "]";
    for (size_t k = 0; k < dm.inputs.size(); ++k) b[dm.inputs[k]] = us + "[" + std::to_string(k) + "]";
    return b;
  };
  // The scalar kernel is one dependency chain (latency-bound): balanced sums.
  auto assign = [&](const Bindings& b, const std::string& lhs, const std::vector<ex>& exprs, const std::string& ind) {
    Block blk(b, "t", true);
    for (size_t i = 0; i < exprs.size(); ++i) blk.assign(lhs + "[" + std::to_string(i) + "]", exprs[i]);
    return blk.code(ind);
  };
  auto loop = [&](const std::string& ind, const std::string& body) {
    return ind + "for (int j = 0; j < " + NS + "; ++j) " + body + "\n";
  };
  // The road stages of one step, exactly road_rk4(): u1…u4 = (q, q̇, 0) at the four stages.
  // The road's stages of one step, exactly road_rk4(): q and q̇ at the four RK4 stages, and q_next.
  // Shared by both kernels (the batch kernel computes them once per step for all members).
  auto road_stages = [&](const std::string& ind, const std::string& w_k) {
    return ind + "const double gw = g * " + w_k + ";\n" +
           ind + "const double q1 = q, qd1 = -a * q1 + gw;\n" +
           ind + "const double q2 = q + h2 * qd1, qd2 = -a * q2 + gw;\n" +
           ind + "const double q3 = q + h2 * qd2, qd3 = -a * q3 + gw;\n" +
           ind + "const double q4 = q + h * qd3, qd4 = -a * q4 + gw;\n" +
           ind + "const double q_next = q + h6 * (qd1 + 2.0 * qd2 + 2.0 * qd3 + qd4);\n";
  };
  // The scalar kernel's stage inputs u1…u4 = (q, q̇, 0).
  auto road = [&](const std::string& ind) {
    return road_stages(ind, "w[step]") +
           ind + "const double u1[3] = {q1, qd1, 0.0}, u2[3] = {q2, qd2, 0.0}, u3[3] = {q3, qd3, 0.0}, u4[3] = {q4, qd4, 0.0};\n" +
           ind + "(void)u1, (void)u2, (void)u3, (void)u4;\n";
  };
  // The four stages and the update of the member state `xv` (local array).
  auto stages = [&](const Bindings& base, const std::string& xv, const std::string& ind) {
    const std::string in2 = ind + "  ";
    std::string s;
    s += ind + "double k1[" + NS + "], k2[" + NS + "], k3[" + NS + "], k4[" + NS + "], xt[" + NS + "];\n";
    s += ind + "{\n" + assign(bind(base, xv, "u1"), "k1", *in.f, in2) + ind + "}\n";
    s += loop(ind, "xt[j] = " + xv + "[j] + h2 * k1[j];");
    s += ind + "{\n" + assign(bind(base, "xt", "u2"), "k2", *in.f, in2) + ind + "}\n";
    s += loop(ind, "xt[j] = " + xv + "[j] + h2 * k2[j];");
    s += ind + "{\n" + assign(bind(base, "xt", "u3"), "k3", *in.f, in2) + ind + "}\n";
    s += loop(ind, "xt[j] = " + xv + "[j] + h * k3[j];");
    s += ind + "{\n" + assign(bind(base, "xt", "u4"), "k4", *in.f, in2) + ind + "}\n";
    return s;
  };

  std::string s;
  // ---- scalar ----
  s += "template <bool Record>\n"
       "inline size_t simulate_road_t(const double* __restrict cache, double* __restrict z, const double* __restrict w,\n"
       "                              size_t steps, double dt, double a, double g, double blowup,\n"
       "                              double* __restrict sum_y, double* __restrict sum_y2) {\n"
       "  const double h = dt, h2 = 0.5 * h, h6 = h / 6.0;\n"
       "  double x[" + NS + "];\n" + loop("  ", "x[j] = z[j];") +
       "  double q = z[" + NS + "];\n";
  if (ny > 0)
    s += "  double sy[" + NY + "] = {}, sy2[" + NY + "] = {};\n"
         "  if (Record)\n    for (int o = 0; o < " + NY + "; ++o) sy[o] = sum_y[o], sy2[o] = sum_y2[o];\n";
  else
    s += "  (void)sum_y, (void)sum_y2;\n";
  s += "  size_t step = 0;\n  for (; step < steps; ++step) {\n" + road("    ");
  if (ny > 0)
    s += "    if (Record) {\n      double y[" + NY + "];\n" + assign(bind(*in.hot, "x", "u1"), "y", *in.h, "      ") +
         "      for (int o = 0; o < " + NY + "; ++o) sy[o] += y[o], sy2[o] += y[o] * y[o];\n    }\n";
  s += stages(*in.hot, "x", "    ");
  s += "    bool bad = false;\n"
       "    for (int j = 0; j < " + NS + "; ++j) {\n"
       "      x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);\n"
       "      bad |= !(std::fabs(x[j]) <= blowup);  // also catches NaN\n"
       "    }\n"
       "    q = q_next;\n"
       "    if (bad || !(std::fabs(q) <= blowup)) break;\n"
       "  }\n" + loop("  ", "z[j] = x[j];") + "  z[" + NS + "] = q;\n";
  if (ny > 0) s += "  if (Record)\n    for (int o = 0; o < " + NY + "; ++o) sum_y[o] = sy[o], sum_y2[o] = sy2[o];\n";
  s += "  return step;\n}\n\n";
  s += "size_t simulate_road(const double* cache, double* z, const double* w, size_t steps, double dt, double a, double g,\n"
       "                     double blowup, double* sum_y, double* sum_y2) {\n"
       "  if (sum_y != nullptr && sum_y2 != nullptr)\n"
       "    return simulate_road_t<true>(cache, z, w, steps, dt, a, g, blowup, sum_y, sum_y2);\n"
       "  return simulate_road_t<false>(cache, z, w, steps, dt, a, g, blowup, nullptr, nullptr);\n}\n\n";

  // ---- batch: blocks of kLanes members, each block's steps in SIMD registers ----
  // Members are independent, so a block of them is advanced step after step with its state held in
  // vector registers (GCC/Clang vector extensions: no intrinsics, any target), and the road's
  // stages, shared by all members, are computed once per chunk of steps. Every member runs the
  // same vector code, whatever its position (padding lanes are dead members), so a member's result
  // does not depend on how a population is split into calls or threads.
  const size_t nc = in.n_hot_cache;
  const std::string NC = std::to_string(nc);
  Bindings lanes_b = *in.hot;  // cache[k] → c[k] (the block's copy)
  for (auto& [sym, text] : lanes_b)
    if (text.rfind("cache[", 0) == 0) text = "c" + text.substr(5);
  // `lhs[i] = f_i` over Lanes values; a constant f_i is broadcast (a double is not a Lanes).
  auto vassign = [&](const Bindings& b, const std::string& lhs, const std::vector<ex>& exprs, const std::string& ind) {
    Block blk(b, "t", false);  // throughput-bound (the FP pipes are the limit): chained sums
    blk.set_vector_type("Lanes", "lanes");
    std::string consts;
    for (size_t i = 0; i < exprs.size(); ++i) {
      const std::string target = lhs + "[" + std::to_string(i) + "]";
      if (is_a<numeric>(exprs[i]))
        consts += ind + target + " = Lanes{} + " + format_double(ex_to<numeric>(exprs[i]).to_double()) + ";\n";
      else
        blk.assign(target, exprs[i]);
    }
    return blk.code(ind) + consts;
  };
  auto vstage = [&](const std::string& xs, const std::string& us, const std::string& ind) {
    return ind + "{\n" + vassign(bind(lanes_b, xs, us), "k", *in.f, ind + "  ") + ind + "}\n";
  };
  std::string record;
  if (ny > 0)
    record = "    if (Record) {\n      Lanes y[" + NY + "];\n" + vassign(bind(lanes_b, "x", "u1"), "y", *in.h, "      ") +
             "      for (int o = 0; o < " + NY + "; ++o) sy[o] += y[o], sy2[o] += y[o] * y[o];\n    }\n";
  const std::string steps_body = record + "    Lanes k[" + NS + "], acc[" + NS + "], xt[" + NS + "];\n" +
                                 vstage("x", "u1", "    ") +
                                 loop("    ", "acc[j] = k[j], xt[j] = x[j] + h2 * k[j];") +
                                 vstage("xt", "u2", "    ") +
                                 loop("    ", "acc[j] = acc[j] + 2.0 * k[j], xt[j] = x[j] + h2 * k[j];") +
                                 vstage("xt", "u3", "    ") +
                                 loop("    ", "acc[j] = acc[j] + 2.0 * k[j], xt[j] = x[j] + h * k[j];") +
                                 vstage("xt", "u4", "    ");
  // Lane-wise math for force laws that call functions (printed as lanes::f by the block above).
  std::string math;
  for (const char* fn : {"exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
                         "acosh", "atanh", "fabs", "sqrt"})
    if (steps_body.find("lanes::" + std::string(fn) + "(") != std::string::npos)
      math += "inline Lanes " + std::string(fn) + "(Lanes v) {\n  for (int l = 0; l < kLanes; ++l) v[l] = std::" + fn +
              "(v[l]);\n  return v;\n}\n";
  for (const char* fn : {"pow", "atan2"})
    if (steps_body.find("lanes::" + std::string(fn) + "(") != std::string::npos)
      math += "template <class A, class B>\ninline Lanes " + std::string(fn) +
              "(A a, B b) {\n  Lanes v = Lanes{} + a, e = Lanes{} + b;\n  for (int l = 0; l < kLanes; ++l) v[l] = std::" +
              fn + "(v[l], e[l]);\n  return v;\n}\n";

  s += "constexpr int kLanes = 8;      // one AVX-512 register of doubles (two AVX2, four SSE2 ones)\n"
       "constexpr size_t kChunk = 256;  // steps whose road stages are computed at a time\n"
       "typedef double Lanes __attribute__((vector_size(8 * kLanes)));\n"
       "typedef decltype(Lanes{} < Lanes{}) LaneMask;\n"
       "static_assert(sizeof(LaneMask) == sizeof(long long) * kLanes, \"a lane mask is kLanes 64-bit integers\");\n\n"
       "inline unsigned lane_bits(const LaneMask& m) {\n"
       "  // Through a plain array: GCC 12 with -fsanitize=undefined warns that subscripting the mask\n"
       "  // uses an uninitialised value (it does not).\n"
       "  long long v[kLanes];\n"
       "  std::memcpy(v, &m, sizeof v);\n"
       "  unsigned bits = 0;\n"
       "  for (int l = 0; l < kLanes; ++l) bits |= (v[l] != 0 ? 1u : 0u) << l;\n"
       "  return bits;\n}\n\n";
  // The wrappers take and return a Lanes by value, which GCC warns (at them, at every call and at
  // the end of the file) may change ABI between targets with and without AVX-512 (-Wpsabi). They
  // have internal linkage and are inlined: no call crosses a translation unit, so there is no ABI
  // to keep. The warning is off from here to the end of the file (a push/pop would not cover the
  // notes GCC emits at the end).
  if (!math.empty())
    s += "#if defined(__GNUC__) && !defined(__clang__)\n"
         "#pragma GCC diagnostic ignored \"-Wpsabi\"\n#endif\n"
         "namespace lanes {\n" + math + "}  // namespace lanes\n\n";
  s += "struct LaneBlock {  // lane l holds member i0 + l\n";
  if (nc > 0) s += "  Lanes c[" + NC + "];\n";
  s += "  Lanes x[" + NS + "];\n";
  if (ny > 0) s += "  Lanes sy[" + NY + "], sy2[" + NY + "];\n";
  s += "};\n\n";
  s += "/// Advances the block by `steps` steps; road[8 s … 8 s + 7] = (q, q̇) at the four stages of step s.\n"
       "/// Returns the lanes (bits) that left the bounds on some step. StopAtBad: stops after the first\n"
       "/// step on which a lane of `live` did. *taken: the steps done.\n"
       "template <bool Record, bool StopAtBad>\n"
       "inline unsigned block_steps(LaneBlock& b, const double* __restrict road, size_t steps, double h, double blowup,\n"
       "                            unsigned live, size_t* taken) {\n"
       "  const double h2 = 0.5 * h, h6 = h / 6.0;\n"
       "  const Lanes bound = Lanes{} + blowup;\n";
  if (nc > 0) s += "  Lanes c[" + NC + "];\n  for (int k = 0; k < " + NC + "; ++k) c[k] = b.c[k];\n";
  s += "  Lanes x[" + NS + "];\n" + loop("  ", "x[j] = b.x[j];");
  if (ny > 0)
    s += "  Lanes sy[" + NY + "], sy2[" + NY + "];\n"
         "  if (Record)\n    for (int o = 0; o < " + NY + "; ++o) sy[o] = b.sy[o], sy2[o] = b.sy2[o];\n";
  s += "  LaneMask bad = {};\n"
       "  size_t step = 0;\n"
       "  while (step < steps) {\n"
       "    const double* r = road + 8 * step;\n"
       "    const Lanes u1[3] = {Lanes{} + r[0], Lanes{} + r[1], Lanes{}}, u2[3] = {Lanes{} + r[2], Lanes{} + r[3], Lanes{}};\n"
       "    const Lanes u3[3] = {Lanes{} + r[4], Lanes{} + r[5], Lanes{}}, u4[3] = {Lanes{} + r[6], Lanes{} + r[7], Lanes{}};\n"
       "    (void)u1, (void)u2, (void)u3, (void)u4;\n" +
       steps_body +
       "    for (int j = 0; j < " + NS + "; ++j) {\n"
       "      x[j] += h6 * (acc[j] + k[j]);  // h/6 (k1 + 2 k2 + 2 k3 + k4), summed in that order\n"
       "      bad |= ~((x[j] <= bound) & (x[j] >= -bound));  // also catches NaN\n"
       "    }\n"
       "    ++step;\n"
       "    if (StopAtBad && (lane_bits(bad) & live) != 0) break;\n"
       "  }\n" + loop("  ", "b.x[j] = x[j];");
  if (ny > 0) s += "  if (Record)\n    for (int o = 0; o < " + NY + "; ++o) b.sy[o] = sy[o], b.sy2[o] = sy2[o];\n";
  s += "  *taken = step;\n  return lane_bits(bad);\n}\n\n";

  s += "template <bool Record>\n"
       "inline size_t simulate_road_batch_t(size_t count, const double* __restrict cache, double* __restrict x,\n"
       "                                    double* __restrict qp, const double* __restrict w, size_t steps, double dt,\n"
       "                                    double a, double g, double blowup, unsigned char* __restrict alive,\n"
       "                                    size_t* __restrict fail_step, double* __restrict sum_y,\n"
       "                                    double* __restrict sum_y2) {\n"
       "  const double h = dt, h2 = 0.5 * h, h6 = h / 6.0;\n"
       "  double road[8 * kChunk];\n"
       "  double q = *qp;\n"
       "  for (size_t done = 0; done < steps;) {\n"
       "    size_t len = steps - done < kChunk ? steps - done : kChunk;\n"
       "    bool road_out = false;\n"
       "    for (size_t s = 0; s < len; ++s) {  // the road's stages, as in the scalar kernel\n" +
       road_stages("      ", "w[done + s]") +
       "      double* r = road + 8 * s;\n"
       "      r[0] = q1, r[1] = qd1, r[2] = q2, r[3] = qd2, r[4] = q3, r[5] = qd3, r[6] = q4, r[7] = qd4;\n"
       "      q = q_next;\n"
       "      if (!(std::fabs(q) <= blowup)) {\n        len = s + 1;\n        road_out = true;\n        break;\n      }\n"
       "    }\n"
       "    for (size_t i0 = 0; i0 < count; i0 += kLanes) {\n"
       "      const size_t n = count - i0 < kLanes ? count - i0 : kLanes;\n"
       "      unsigned live = 0;\n"
       "      for (size_t l = 0; l < n; ++l) live |= (alive[i0 + l] != 0 ? 1u : 0u) << l;\n"
       "      if (live == 0) continue;\n"
       "      const unsigned entered = live;\n"
       "      LaneBlock b;  // dead and padding lanes are zero, so they stay finite\n"
       "      for (size_t l = 0; l < static_cast<size_t>(kLanes); ++l) {\n"
       "        const bool on = (live >> l) & 1u;\n";
  if (nc > 0) s += "        for (int k = 0; k < " + NC + "; ++k) b.c[k][l] = on ? cache[k * count + i0 + l] : 0.0;\n";
  s += "        for (int j = 0; j < " + NS + "; ++j) b.x[j][l] = on ? x[j * count + i0 + l] : 0.0;\n";
  if (ny > 0)
    s += "        for (int o = 0; o < " + NY + "; ++o) {\n"
         "          b.sy[o][l] = Record && on ? sum_y[o * count + i0 + l] : 0.0;\n"
         "          b.sy2[o][l] = Record && on ? sum_y2[o * count + i0 + l] : 0.0;\n"
         "        }\n";
  s += "      }\n"
       "      // Fast: the chunk without a check per step. A member leaving the bounds is rare; then the\n"
       "      // segment is run again, stopping at the failure, the failed lanes are set aside, and the\n"
       "      // rest go on from there.\n"
       "      Lanes failed_x[" + NS + "];\n"
       "      size_t at = 0;\n"
       "      while (at < len) {\n"
       "        const LaneBlock start = b;\n"
       "        size_t taken = 0;\n"
       "        unsigned out = block_steps<Record, false>(b, road + 8 * at, len - at, h, blowup, live, &taken) & live;\n"
       "        if (out == 0) break;\n"
       "        b = start;\n"
       "        out = block_steps<Record, true>(b, road + 8 * at, len - at, h, blowup, live, &taken) & live;\n"
       "        for (size_t l = 0; l < n; ++l)\n"
       "          if ((out >> l) & 1u) {\n"
       "            for (int j = 0; j < " + NS + "; ++j) failed_x[j][l] = b.x[j][l];\n"
       "            fail_step[i0 + l] = done + at + taken - 1;\n"
       "          }\n"
       "        live &= ~out;\n"
       "        at += taken;\n"
       "      }\n"
       "      for (size_t l = 0; l < n; ++l) {\n"
       "        if (!((entered >> l) & 1u)) continue;\n"
       "        const bool ok = (live >> l) & 1u;\n"
       "        for (int j = 0; j < " + NS + "; ++j) x[j * count + i0 + l] = ok ? b.x[j][l] : failed_x[j][l];\n"
       "        if (!ok) {\n          alive[i0 + l] = 0;\n          continue;\n        }\n";
  if (ny > 0)
    s += "        if (Record)\n"
         "          for (int o = 0; o < " + NY + "; ++o) {\n"
         "            sum_y[o * count + i0 + l] = b.sy[o][l];\n"
         "            sum_y2[o * count + i0 + l] = b.sy2[o][l];\n"
         "          }\n";
  s += "      }\n"
       "    }\n"
       "    done += len;\n"
       "    if (road_out) {\n      *qp = q;\n      return done - 1;\n    }\n"
       "  }\n"
       "  *qp = q;\n"
       "  return steps;\n}\n\n";
  s += "size_t simulate_road_batch(size_t count, const double* cache, double* x, double* q, const double* w, size_t steps,\n"
       "                           double dt, double a, double g, double blowup, unsigned char* alive, size_t* fail_step,\n"
       "                           double* sum_y, double* sum_y2) {\n"
       "  if (sum_y != nullptr && sum_y2 != nullptr)\n"
       "    return simulate_road_batch_t<true>(count, cache, x, q, w, steps, dt, a, g, blowup, alive, fail_step, sum_y,\n"
       "                                       sum_y2);\n"
       "  return simulate_road_batch_t<false>(count, cache, x, q, w, steps, dt, a, g, blowup, alive, fail_step, nullptr,\n"
       "                                      nullptr);\n"
       "}\n";
  s += "\n";
  return s;
}

/// isd_model::linear_p: ∂A/∂p_k, ∂B/∂p_k, ∂C/∂p_k, ∂D/∂p_k in the ABI's layout (parameter k's
/// matrix after parameter k−1's). Each entry is GiNaC's `diff` of the raw linearisation entry (the
/// Jacobian of f or h evaluated at x = 0, u = 0, as linear() is made) with respect to p_k. The entries
/// depend on p only, so hoisting makes each one a cache entry (equal ones, or negatives, share one):
/// the function body is loads and stores, the divisions and powers are paid once in prepare().
/// The entries are hoisted after everything else, so the cache entries of the other functions keep
/// their indices, and prepare()'s finiteness check does not look at them (a derivative may be
/// infinite where the value is finite; the covariance gradient checks what it reads).
Function linear_p_function(const DerivedModel& dm, Emitter& em) {
  exmap at_zero;
  for (const auto& s : dm.states) at_zero[s] = 0;
  for (const auto& s : dm.inputs) at_zero[s] = 0;
  auto block_of = [&](const std::vector<ex>& exprs, const auto& wrt, const char* what) {
    std::vector<ex> lin;  // the raw linearisation, row-major
    for (const auto& e : exprs)
      for (const auto& v : wrt) lin.push_back(e.diff(v).subs(at_zero));
    std::vector<ex> out;
    out.reserve(lin.size() * dm.params.size());
    for (size_t k = 0; k < dm.params.size(); ++k)
      for (size_t i = 0; i < lin.size(); ++i) {
        try {
          out.push_back(em.hoist(lin[i].diff(dm.params[k])));
        } catch (const std::exception& e) {
          throw std::invalid_argument("codegen: model '" + dm.name + "', " + what + " entry " + std::to_string(i) +
                                      " by parameter " + dm.param_names[k] + ": " + e.what());
        }
      }
    return out;
  };
  const std::vector<ex> dA = block_of(dm.rhs, dm.states, "dA");
  const std::vector<ex> dB = block_of(dm.rhs, dm.inputs, "dB");
  const std::vector<ex> dC = block_of(dm.outputs, dm.states, "dC");
  const std::vector<ex> dD = block_of(dm.outputs, dm.inputs, "dD");
  std::string body;
  for (const auto& [lhs, exprs] : {std::pair{"dA", &dA}, {"dB", &dB}, {"dC", &dC}, {"dD", &dD}}) {
    Block blk(em.hot(), "t");
    for (size_t i = 0; i < exprs->size(); ++i) blk.assign(std::string(lhs) + "[" + std::to_string(i) + "]", (*exprs)[i]);
    body += blk.code("  ");
  }
  return {"void linear_p(const double* p, const double* cache, double* dA, double* dB, double* dC, double* dD)",
          {"p", "cache", "dA", "dB", "dC", "dD"},
          body};
}

}  // namespace

EmittedCode emit_model(const DerivedModel& dm, const EmitOptions& options) {
  check_model(dm);
  const size_t np = dm.params.size(), ns = dm.states.size(), ny = dm.outputs.size();
  Emitter em(dm);

  // Hoist every hot-path expression first: that fixes the cache; the blocks are printed afterwards.
  auto wrap = [&](const char* what, size_t i, auto&& f) {
    try {
      return f();
    } catch (const std::exception& e) {
      throw std::invalid_argument("codegen: model '" + dm.name + "', " + what + " " + std::to_string(i) + ": " + e.what());
    }
  };
  std::vector<ex> f(ns), h(ny);
  for (size_t i = 0; i < ns; ++i) f[i] = wrap("rhs", i, [&] { return em.hoist(dm.rhs[i]); });
  for (size_t i = 0; i < ny; ++i) h[i] = wrap("output", i, [&] { return em.hoist(dm.outputs[i]); });
  const size_t n_hot_cache = em.cache_exprs().size();
  auto jacobian = [&](const std::vector<ex>& exprs, const auto& wrt, const char* what) {
    std::vector<ex> J;
    for (size_t i = 0; i < exprs.size(); ++i)
      for (const auto& s : wrt)
        J.push_back(wrap(what, i, [&] { return em.hoist(exprs[i].diff(s)); }));
    return J;
  };
  const std::vector<ex> fx = jacobian(dm.rhs, dm.states, "jac_x row");
  const std::vector<ex> fu = jacobian(dm.rhs, dm.inputs, "jac_u row");
  const std::vector<ex> fp = jacobian(dm.rhs, dm.params, "jac_p row");
  const std::vector<ex> hx = jacobian(dm.outputs, dm.states, "out_jac_x row");
  const std::vector<ex> hu = jacobian(dm.outputs, dm.inputs, "out_jac_u row");
  exmap at_zero;
  for (const auto& s : dm.states) at_zero[s] = 0;
  for (const auto& s : dm.inputs) at_zero[s] = 0;
  auto at0 = [&](const std::vector<ex>& J, const char* what) {
    std::vector<ex> out;
    for (size_t i = 0; i < J.size(); ++i)
      out.push_back(wrap(what, i, [&] { return em.hoist(J[i].subs(at_zero)); }));
    return out;
  };
  // The linearisation reuses the raw derivatives (not the hoisted ones) so its entries are cache
  // entries of their own, evaluated exactly at x = 0, u = 0.
  auto raw_jacobian = [&](const std::vector<ex>& exprs, const auto& wrt) {
    std::vector<ex> J;
    for (const auto& e : exprs)
      for (const auto& s : wrt) J.push_back(e.diff(s));
    return J;
  };
  const std::vector<ex> A = at0(raw_jacobian(dm.rhs, dm.states), "A entry");
  const std::vector<ex> B = at0(raw_jacobian(dm.rhs, dm.inputs), "B entry");
  const std::vector<ex> C = at0(raw_jacobian(dm.outputs, dm.states), "C entry");
  const std::vector<ex> D = at0(raw_jacobian(dm.outputs, dm.inputs), "D entry");
  const size_t n_checked_cache = em.cache_exprs().size();  // the entries prepare() checks for finiteness
  const Function lin_p = linear_p_function(dm, em);
  const size_t n_cache = em.cache_exprs().size();

  auto block = [&](const Bindings& b, const std::string& lhs, const std::vector<ex>& exprs, const std::string& indent,
                   bool batch = false) {
    Block blk(b, "t", !batch);  // the batch loops are throughput-bound: chained sums
    for (size_t i = 0; i < exprs.size(); ++i) blk.assign(batch ? soa(lhs, i) : lhs + "[" + std::to_string(i) + "]", exprs[i]);
    return blk.code(indent);
  };

  // rhs() and outputs() compute every result before storing any: as far as the compiler knows, the
  // result array may alias x or the cache, and a store before the last load would make it read
  // them again from memory.
  auto hot_block = [&](const std::string& lhs, const std::vector<ex>& exprs) {
    Block blk(em.hot(), "t", true);
    for (size_t i = 0; i < exprs.size(); ++i) blk.assign("const double r" + std::to_string(i), exprs[i]);
    std::string s = blk.code("  ");
    for (size_t i = 0; i < exprs.size(); ++i) s += "  " + lhs + "[" + std::to_string(i) + "] = r" + std::to_string(i) + ";\n";
    return s;
  };

  // prepare(): the conditions first (nothing is computed from an inadmissible p), then the cache.
  std::string prep;
  {
    Block conds(em.params(), "s");
    for (size_t k = 0; k < dm.conditions.size(); ++k) conds.assign("const double r" + std::to_string(k), dm.conditions[k].expr);
    prep += conds.code("  ");
    for (size_t k = 0; k < dm.conditions.size(); ++k)
      prep += "  if (!(std::isfinite(r" + std::to_string(k) + ") && r" + std::to_string(k) + " != 0.0)) return " +
              std::to_string(k + 1) + ";\n";
    prep += block(em.params(), "cache", em.cache_exprs(), "  ");
    if (n_checked_cache > 0)
      prep += "  for (int k = 0; k < " + std::to_string(n_checked_cache) + "; ++k)\n    if (!std::isfinite(cache[k])) return " +
              std::to_string(dm.conditions.size() + 1) + ";\n";
    prep += "  return 0;\n";
  }
  const std::string hot_args = "const double* cache, const double* x, const double* u, ";
  const std::string jac_args = "const double* p, const double* cache, const double* x, const double* u, double* J)";
  const std::string rb = "const double* __restrict cache, const double* __restrict x, const double* __restrict u, ";
  std::vector<Function> fns = {
      {"int prepare(const double* p, double* cache)", {"p", "cache"}, prep},
      {"void rhs(" + hot_args + "double* dxdt)", {"cache", "x", "u"}, hot_block("dxdt", f)},
      {"void outputs(" + hot_args + "double* y)", {"cache", "x", "u"}, hot_block("y", h)},
      {"void jac_x(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", fx, "  ")},
      {"void jac_u(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", fu, "  ")},
      {"void jac_p(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", fp, "  ")},
      {"void out_jac_x(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hx, "  ")},
      {"void out_jac_u(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hu, "  ")},
      {"void linear(const double* p, const double* cache, double* A, double* B, double* C, double* D)",
       {"p", "cache"},
       block(em.hot(), "A", A, "  ") + block(em.hot(), "B", B, "  ") + block(em.hot(), "C", C, "  ") +
           block(em.hot(), "D", D, "  ")},
      {"void rhs_batch(size_t count, " + rb + "double* __restrict dxdt)", {"cache", "x", "u"},
       block(em.batch(), "dxdt", f, "    ", true), true},
      {"void outputs_batch(size_t count, " + rb + "double* __restrict y)", {"cache", "x", "u"},
       block(em.batch(), "y", h, "    ", true), true},
      lin_p,
  };

  std::vector<std::string> reasons;
  for (const auto& c : dm.conditions) reasons.push_back(c.reason);
  reasons.push_back("a parameter-derived coefficient is not finite (a parameter is NaN, infinite or out of range)");

  const std::string file = dm.file.empty() ? std::string("<string>") : basename_of(dm.file);
  const std::string banner = "// generated by isd-codegen from " + file + " — do not edit.\n"
                             "// Regenerate with `isd-codegen NETWORK.isd -o DIR` (for generated/: the `regenerate` target).\n";
  const std::string NAME = upper(dm.name);

  std::ostringstream hd;
  hd << "#ifndef ISD_GENERATED_" << NAME << "_H\n#define ISD_GENERATED_" << NAME << "_H\n\n"
     << "#include \"isd/model.h\"\n\n"
     << "#define ISD_" << NAME << "_N_STATES " << ns << "\n#define ISD_" << NAME << "_N_PARAMS " << np << "\n#define ISD_"
     << NAME << "_N_OUTPUTS " << ny << "\n#define ISD_" << NAME << "_N_CACHE " << n_cache << "\n\n"
     << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
     << "/* The model table of network '" << dm.name << "' (see isd/model.h). */\n"
     << "const isd_model* isd_model_" << dm.name << "(void);\n\n"
     << "#ifdef __cplusplus\n}\n#endif\n\n#endif\n";

  bool need_nan = false;
  auto bound = [&](double v) {
    if (std::isnan(v)) {
      need_nan = true;
      return std::string("kNaN");
    }
    return format_double(v);
  };
  const std::string lo = list(np, [&](size_t i) { return bound(dm.param_lo[i]); });
  const std::string hi = list(np, [&](size_t i) { return bound(dm.param_hi[i]); });

  std::ostringstream src;
  src << "#include \"" << dm.name << ".h\"\n\n#include <cmath>\n#include <cstddef>\n#include <cstring>\n#include <limits>\n\n"
      << "namespace {\n\n";
  if (need_nan) src << "constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();\n\n";
  auto names = [&](const char* var, const std::vector<std::string>& v) {
    if (v.empty()) return;
    src << "const char* const " << var << "[] = {" << list(v.size(), [&](size_t i) { return quote(v[i]); }) << "};\n";
  };
  names("kStateNames", dm.state_names);
  names("kParamNames", dm.param_names);
  names("kOutputNames", dm.output_names);
  names("kReasons", reasons);
  if (np > 0) {
    src << "const double kParamDefault[] = {" << list(np, [&](size_t i) { return format_double(dm.param_default[i]); })
        << "};\n";
    src << "const double kParamLo[] = {" << lo << "};\n";
    src << "const double kParamHi[] = {" << hi << "};\n";
  }
  if (ny > 0)
    src << "const int kOutputInputOrder[] = {"
        << list(ny, [&](size_t i) { return std::to_string(dm.output_input_order[i]); }) << "};\n";
  src << "\n";
  for (const auto& fn : fns) src << render(fn) << "\n";
  src << road_kernels({&dm, &em.hot(), &f, &h, n_hot_cache});
  auto arr = [&](bool has, const char* n) { return has ? std::string(n) : std::string("nullptr"); };
  src << "const isd_model kModel = {\n"
      << "    ISD_MODEL_ABI_VERSION,\n"
      << "    " << quote(dm.name) << ",\n"
      << "    \"" << kHashPlaceholder << "\",\n"
      << "    " << ns << ", " << np << ", " << ny << ", " << n_cache << ",  // n_states, n_params, n_outputs, n_cache\n"
      << "    kStateNames, " << arr(np > 0, "kParamNames") << ", " << arr(ny > 0, "kOutputNames") << ",\n"
      << "    " << arr(np > 0, "kParamDefault") << ", " << arr(np > 0, "kParamLo") << ", " << arr(np > 0, "kParamHi")
      << ",\n"
      << "    " << dm.input_order << ", " << arr(ny > 0, "kOutputInputOrder") << ", " << (dm.nonlinear ? 1 : 0)
      << ",  // input_order, output_input_order, is_nonlinear\n"
      << "    prepare, " << reasons.size() << ", kReasons,\n"
      << "    rhs, outputs, jac_x, jac_u, jac_p, out_jac_x, out_jac_u, linear, rhs_batch, outputs_batch,\n"
      << "    simulate_road, simulate_road_batch,\n"
      << "    linear_p};\n\n"
      << "}  // namespace\n\n"
      << "extern \"C\" const isd_model* isd_model_" << dm.name << "(void) { return &kModel; }\n";

  EmittedCode out;
  out.name = dm.name;
  out.header_file = dm.name + ".h";
  out.source_file = dm.name + ".cpp";
  out.n_cache = static_cast<int>(n_cache);
  std::string body = src.str();
  out.hash = hex64(fnv1a64(body, fnv1a64(hd.str())));
  body.replace(body.find(kHashPlaceholder), std::string(kHashPlaceholder).size(), out.hash);
  if (options.shared_object_entry)
    body += "\n// Entry point of a run-time compiled shared object (ISD_MODEL_ENTRY_SYMBOL).\n"
            "extern \"C\" const isd_model* isd_model_entry(void) { return &kModel; }\n";
  out.header = banner + hd.str();
  out.source = banner + body;
  return out;
}

}  // namespace isd::codegen
