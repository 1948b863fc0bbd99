// isd/codegen/expr.h — the emitter's own expression printer: canonical order, common-subexpression
// elimination, integer powers as multiplications.
//
// GiNaC's term order depends on the order symbols were created and on hash values, so its printers
// are not reproducible. A Block converts GiNaC expressions into a hash-consed DAG whose nodes are
// identified by a canonical key (children of + and * sorted by their keys, symbols by the C text
// they are bound to), so equal subexpressions become one node whatever GiNaC's internal order.
// Nodes used more than once become `const double tK` temporaries, numbered in a deterministic
// depth-first traversal of the assignments in the order they were added.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen {

/// The C++ text each GiNaC symbol prints as (e.g. m1 → "cache[3]", x_body → "x[0]").
/// A symbol that is not bound is an error (std::invalid_argument naming it).
using Bindings = std::map<GiNaC::ex, std::string, GiNaC::ex_is_less>;

/// A double literal that reads back to exactly `v` (shortest of %.15g/%.16g/%.17g), always with a
/// '.' or an exponent so it is a double in C++. Non-finite values throw std::invalid_argument.
std::string format_double(double v);

/// A printed form of `e` that does not depend on GiNaC's term order: equal for expressions that
/// differ only in the order of the operands of + and *.
std::string canonical_key(const GiNaC::ex& e, const Bindings& bindings);

/// (key of |e|, whether e = −|e|), where the sign of a product, a quotient or an integer power of a
/// sum is taken outside and every such sum is oriented (its term of smallest key positive). The
/// same value written as −(y−x)^3 or (x−y)^3 gives the same pair.
std::pair<std::string, bool> canonical_signed_key(const GiNaC::ex& e, const Bindings& bindings);

/// A straight-line block of C++: temporaries for the shared subexpressions, then `lhs = expr;` lines.
///
/// Lowering rules: x^n (integer n ≥ 2) → products by repeated squaring (x^4 = t·t, t = x·x);
/// x^-n → 1.0 / x^n; x^(1/2) → std::sqrt; other exponents → std::pow; a product's factors with
/// negative exponents go into one denominator; a factor -1 becomes unary minus.
class Block {
 public:
  /// `balanced_sums`: print a + b + c + d as a + b + (c + d) (depth ⌈log2 n⌉, for latency-bound
  /// code) rather than ((a + b) + c) + d (n − 1 operations after FMA contraction, for loops
  /// over independent members, which are throughput-bound).
  Block(const Bindings& bindings, std::string temp_prefix = "t", bool balanced_sums = true);
  ~Block();
  Block(Block&&) noexcept;
  Block& operator=(Block&&) noexcept;

  /// Print for a SIMD type instead of double (the fused batch kernels): temporaries are declared
  /// `const <value_type>`, and a call `std::f(…)` prints as `<call_namespace>::f(…)`, so that the
  /// kernel can supply lane-wise overloads of the math functions.
  void set_vector_type(const std::string& value_type, const std::string& call_namespace);
  /// Append `lhs = e;` (lhs is copied verbatim, e.g. "dxdt[2]" or "const double r0").
  void assign(const std::string& lhs, const GiNaC::ex& e);
  /// The code: temporaries first (each declared just before its first use), one statement a line,
  /// every line prefixed by `indent`.
  std::string code(const std::string& indent) const;
  /// Number of temporaries the block declares (valid after code()).
  int n_temporaries() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace isd::codegen
