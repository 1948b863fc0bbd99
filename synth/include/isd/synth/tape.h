// isd/synth/tape.h — derived expressions evaluated without a compiler: a flat tape (docs/codegen.md,
// "Linear answers without a compiler").
//
// A Tape is built once from a list of GiNaC expressions over a list of symbols (parameters, and
// where wanted states, inputs or the vehicle speed) and then evaluated at numbers any number of
// times: one straight-line program of three-address instructions over a register file, common
// subexpressions shared across the whole list (hash-consed), integer powers as multiplications.
// Its forward mode gives exact derivatives with respect to any of the variables (the tangents of
// every instruction, carried along), so nothing needs GiNaC's diff at load time.
//
// The result does not depend on GiNaC's run-dependent term order: the operands of + and × are
// combined in an order given by a hash of their content (operation, variable index, the bits of a
// constant), never by addresses, and every sum is oriented (the sign of its first term taken
// outside) so that −(b − a) and a − b are one instruction. The same expressions give the same
// doubles in every run.
#pragma once

#include <ginac/ginac.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace isd::synth {

class Tape {
 public:
  enum class Op : std::uint8_t {
    Const,
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    Pow,
    Sqrt,
    Exp,
    Log,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Abs,
    Sign,
    Atan2,
    Min,
    Max
  };
  struct Instr {
    Op op;
    int a = 0, b = 0;  ///< operand registers
    double c = 0;      ///< the value of a Const
  };

  Tape() = default;
  /// Compiles `exprs` over `vars` (register i holds vars[i]). Throws std::invalid_argument naming a
  /// symbol that is not in `vars`, or a function or kind of expression that has no numeric form.
  Tape(const std::vector<GiNaC::ex>& exprs, const std::vector<GiNaC::symbol>& vars);

  size_t n_vars() const { return n_vars_; }
  size_t n_outputs() const { return outputs_.size(); }
  size_t n_instructions() const { return code_.size(); }
  /// Doubles of `work` that eval() needs.
  size_t work_size() const { return n_vars_ + code_.size(); }
  /// Whether output i is the constant 0 (a structurally zero entry).
  bool output_is_zero(size_t i) const { return zero_[i] != 0; }
  /// A digest of what the tape computes, from the content hashes of its outputs (not from register
  /// numbers): equal for the same expressions in every run.
  std::uint64_t digest() const { return digest_; }

  /// out[i] = exprs[i] at the variables' values v[0 … n_vars). `work` holds work_size() doubles.
  /// Never throws, never allocates.
  void eval(const double* v, double* out, double* work) const;
  /// As eval(), and the derivatives by the variables wrt[0 … n_wrt) (indices into v):
  /// dout[i·n_wrt + k] = ∂out_i/∂v[wrt[k]]. `work` holds work_size()·(1 + n_wrt) doubles. Forward
  /// mode: each instruction's tangent from its operands' (d|u| = sign(u) du, d sign = 0,
  /// d max(a, b) = (1 ± sign(a − b))/2 — GiNaC's derivatives of the non-smooth functions).
  void eval_derivatives(const double* v, const int* wrt, size_t n_wrt, double* out, double* dout, double* work) const;

 private:
  friend class TapeBuilder;
  size_t n_vars_ = 0;
  std::vector<Instr> code_;   ///< instruction k writes register n_vars + k
  std::vector<int> outputs_;  ///< register of each output
  std::vector<char> zero_;    ///< per output: the constant 0
  std::uint64_t digest_ = 0;
};

}  // namespace isd::synth
