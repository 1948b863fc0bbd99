// Private to isd_codegen: the pieces of emit_model() that live in files of their own — the cache
// hoister (hoist.cpp), the road-kernel printer (road_kernels.cpp), linear_p (linear_p.cpp), the
// model hash (hash.cpp) — and the small text helpers they share. Not installed.
#pragma once

#include "isd/codegen/emit.h"
#include "isd/codegen/expr.h"

#include <cctype>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen::detail {

using namespace GiNaC;
using isd::synth::DerivedModel;

/// Stands for the model hash in the emitted source until the text is complete (stamp_hash).
constexpr const char* kHashPlaceholder = "@@ISD_SOURCE_HASH@@";

/// The hash of header + source (EmittedCode::hash), written over kHashPlaceholder in `source`.
std::string stamp_hash(const std::string& header, std::string& source);

inline std::string basename_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

inline std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

inline std::string soa(const std::string& array, size_t k) {
  return array + "[" + (k == 0 ? std::string("i") : std::to_string(k) + " * count + i") + "]";
}

/// Rewrites expressions as Σ cache_m · μ_m(x, u) (hoist.cpp): each parameter-only coefficient
/// becomes a cache entry (equal ones, or negatives, share one), in the order they are met, and the
/// bindings map states, inputs, parameters and cache entries to their C++ names.
class CacheHoister {
 public:
  explicit CacheHoister(const DerivedModel& dm);

  /// e rewritten as Σ cache_m · μ_m(x, u): no parameter left outside the cache.
  ex hoist(const ex& e);

  const Bindings& params() const { return pbind_; }
  const Bindings& hot() const { return hot_; }
  const Bindings& batch() const { return batch_; }
  const std::vector<ex>& cache_exprs() const { return cache_expr_; }

 private:
  using Terms = std::vector<std::pair<ex, ex>>;  // (parameter-only coefficient, monomial in x, u)

  bool has_param(const ex& e) const;
  bool param_only(const ex& e) const;

  struct HoistArgs : GiNaC::map_function {
    CacheHoister* self;
    explicit HoistArgs(CacheHoister* s) : self(s) {}
    ex operator()(const ex& e) override { return self->hoist(e); }
  };

  Terms terms(const ex& e);
  // (index of the cache entry holding ±coef, whether it holds −coef); a new entry when none does.
  std::pair<size_t, bool> cache_index(const ex& coef);
  // The operands of a sum or product in canonical order, not GiNaC's (which varies from run to
  // run): nested hoists create cache entries as they go, so the order they are met in is the
  // order of the cache.
  std::vector<ex> ordered_ops(const ex& e) const;

  std::vector<ex> vars_;
  Bindings pbind_, hot_, batch_;
  Bindings keyb_;  // parameters, states and inputs: for ordering expressions canonically
  std::vector<symbol> cache_sym_;
  std::vector<ex> cache_expr_;
  std::map<std::string, int> cache_index_;
};

struct Function {
  std::string signature;
  std::vector<std::string> args;  // cast to void: not every function uses every argument
  std::string body;
  bool batch = false;
};

inline std::string render(const Function& f) {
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

/// The fused road kernels (road_kernels.cpp) (isd_model::simulate_road / simulate_road_batch): the whole RK4 loop of
/// the augmented system with the rhs and output blocks printed inline, so that nothing is called
/// through a pointer on the hot path. The arithmetic is that of the generic simulator, statement
/// for statement (sim/src/road_step.hpp, sim/src/simulation.cpp), so the two agree to rounding.
struct KernelInputs {
  const DerivedModel* dm;
  const Bindings* hot;  // cache → cache[k]
  const std::vector<ex>* f;
  const std::vector<ex>* h;
  size_t n_hot_cache;  // f and h read cache entries 0 … n_hot_cache − 1 only (hoisted first)
};

std::string road_kernels(const KernelInputs& in);

/// isd_model::linear_p (linear_p.cpp): ∂A/∂p_k, ∂B/∂p_k, ∂C/∂p_k, ∂D/∂p_k in the ABI's layout (parameter k's
/// matrix after parameter k−1's). Each entry is GiNaC's `diff` of the raw linearisation entry (the
/// Jacobian of f or h evaluated at x = 0, u = 0, as linear() is made) with respect to p_k. The entries
/// depend on p only, so hoisting makes each one a cache entry (equal ones, or negatives, share one):
/// the function body is loads and stores, the divisions and powers are paid once in prepare().
/// The entries are hoisted after everything else, so the cache entries of the other functions keep
/// their indices, and prepare()'s finiteness check does not look at them (a derivative may be
/// infinite where the value is finite; the covariance gradient checks what it reads).
Function linear_p_function(const DerivedModel& dm, CacheHoister& em);

/// Whether the table gets linear_p. Always on the symbolic route. With implicit blocks its
/// entries are dense (every ∂A/∂p_k reaches the whole block through W), states² × parameters
/// cache entries of products of W: beyond kMaxImplicitLinearP of them (a 20-storey building has
/// 128 000) the code would be megabytes, and the table says nullptr instead (the analyses that
/// need it refuse the gradient with a reason, isd/model.h).
constexpr size_t kMaxImplicitLinearP = 20000;
inline bool emits_linear_p(const DerivedModel& dm) {
  if (dm.implicit_blocks.empty()) return true;
  const size_t n = dm.states.size(), nu = dm.inputs.size(), ny = dm.outputs.size();
  return (n * n + n * nu + ny * n + ny * nu) * dm.params.size() <= kMaxImplicitLinearP;
}

/// The C names of the M-form stand-ins (implicit.cpp): every W = M⁻¹ entry and det M of
/// dm.implicit_blocks as `w[k]`, a local array of prepare(), numbered block by block (W's upper
/// triangle row by row, then det). Added to the parameter bindings, so the hoister treats them
/// as parameters: they end up in cache entries only.
void bind_implicit(const DerivedModel& dm, Bindings& params);

/// The opening of prepare() for a model with implicit blocks (nothing otherwise): `double w[N]`
/// filled with W = M(p)⁻¹ and det M of every block, by an LDLᵀ factorisation of M (symmetric
/// positive definite for a physical network: no pivoting) written as loops over a fixed-size
/// array, so the code is O(k²) long (M's entries) whatever the elimination costs.
std::string implicit_prepare(const DerivedModel& dm, const Bindings& params);

}  // namespace isd::codegen::detail
