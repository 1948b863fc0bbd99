// isd/optim/expression.h — the numeric form of a design problem's expressions (docs/optimization.md).
//
// The objectives and constraints a user writes (`objective NAME = EXPR`, `constraint EXPR <= EXPR`)
// are parsed and differentiated by synth (GiNaC) and reach the optimiser as plain data: a postfix
// program over a few slots (the parameters, rms(OUT) and baseline(OUT) it mentions), plus one
// program per slot for the partial derivative by that slot. Evaluating a program touches only its
// own stack, so any number of threads may evaluate the same CompiledExpr at once; GiNaC never runs
// inside the optimiser. Programs that C++ builds itself (the paper's J when a problem states none,
// the engineering-constraint shorthands) may leave the derivative programs out: the evaluator then
// differentiates the value program forward-mode, to the same exactness.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace isd::optim {

/// What a slot of an expression stands for.
struct ExprRef {
  /// Peak, Vdv, MeanSquare: peak(OUT), vdv(OUT), mean_square(OUT) over a simulation of the
  /// deterministic inputs alone (time_domain.h).
  enum Kind : std::uint8_t { Param, Rms, Baseline, Hinf, Peak, Vdv, MeanSquare };
  Kind kind = Param;
  /// Param: index into the model's parameter vector; Rms, Hinf, Peak, Vdv, MeanSquare: index into
  /// the model's outputs;
  /// Baseline: index into Scorer::baseline_values() (the baseline network's outputs).
  int index = -1;
  std::string name;  ///< the parameter or output name (messages, JSON)
  /// Rms, `rms(OUT, IN, …)`: the input channels whose contributions count (sim::RmsResult::
  /// input_variance's indices: tracks, then forces), ascending; empty: every input (the total).
  /// Hinf, `hinf(OUT, IN)`: the one channel the norm is from (sim::hinf_input_names' index);
  /// empty: the model's only input.
  std::vector<int> inputs;
  /// Peak, Vdv or MeanSquare.
  bool time_domain() const { return kind == Peak || kind == Vdv || kind == MeanSquare; }
};

/// The function name of a slot kind: "rms", "baseline", "hinf", "peak", "vdv", "mean_square" (""
/// for Param).
const char* ref_function(ExprRef::Kind kind);

enum class ExprOp : std::uint8_t {
  Number,  ///< push value
  Load,    ///< push slot[arg]
  Add,     ///< pop arg operands, push their sum
  Mul,     ///< pop arg operands, push their product
  Pow,     ///< pop exponent, pop base, push base^exponent
  Div,     ///< pop divisor, pop dividend, push their quotient
  Exp,
  Log,
  Sin,
  Cos,
  Tanh,
  Atan,
  Sqrt,
  Abs,  ///< one operand
};

struct ExprInstr {
  ExprOp op = ExprOp::Number;
  int arg = 0;         ///< Load: slot; Add, Mul: operand count (≥ 1)
  double value = 0.0;  ///< Number
};

/// A postfix program. eval() returns NaN for a malformed program (never reads out of bounds).
struct ExprProgram {
  std::vector<ExprInstr> code;
  double eval(const double* slots, int n_slots) const;
  /// Value and ∂/∂slot_i (forward mode); grad gets n_slots entries.
  double eval_gradient(const double* slots, int n_slots, std::vector<double>& grad) const;
  /// Checks the stack discipline and the slot indices; throws std::invalid_argument with the reason.
  void validate(int n_slots) const;
};

/// One expression: its slots, its value program and (optionally) a derivative program per slot.
struct CompiledExpr {
  std::string text;           ///< as the user wrote it (messages, JSON)
  std::vector<ExprRef> refs;  ///< the slots
  ExprProgram value;
  std::vector<ExprProgram> d;  ///< d[i] = ∂value/∂refs[i]; empty = forward mode

  /// The slot values for a design: params (model parameter vector), rms (model outputs), baseline;
  /// an Rms slot naming inputs takes √(Σ over its inputs of input_variance[input][output]) (NaN when
  /// input_variance does not have them); a Hinf slot takes hinf[j].second[output] of the entry j
  /// whose channel (first; −1 for the only input) is its input (NaN when there is none); a Peak,
  /// Vdv or MeanSquare slot takes time_domain[0, 1 or 2][output] (NaN when it is not there).
  std::vector<double> slots(const std::vector<double>& params, const std::vector<double>& rms,
                            const std::vector<double>& baseline,
                            const std::vector<std::vector<double>>& input_variance = {},
                            const std::vector<std::pair<int, std::vector<double>>>& hinf = {},
                            const std::vector<std::vector<double>>& time_domain = {}) const;
  /// Whether some slot is a time-domain measure (peak, vdv, mean_square).
  bool uses_time_domain() const;
  /// Whether some Rms slot names inputs (rms(OUT, IN, …)).
  bool splits_inputs() const;
  double eval(const std::vector<double>& slots) const;
  /// Value and the gradient by the slots.
  double eval_gradient(const std::vector<double>& slots, std::vector<double>& grad) const;
  /// Throws std::invalid_argument if a program is malformed or refs/d disagree.
  void validate() const;
};

/// `objective NAME = EXPR`, minimised.
struct ProblemObjective {
  std::string name;
  CompiledExpr expr;
};

/// `constraint LHS <= RHS` (less_equal) or `LHS >= RHS`.
struct ProblemConstraint {
  std::string text;  ///< the whole constraint as written, e.g. "rms(BA) <= baseline(BA)"
  CompiledExpr lhs, rhs;
  bool less_equal = true;
};

/// Small builders for programs C++ writes itself.
CompiledExpr expr_number(double v, const std::string& text = "");
CompiledExpr expr_ref(const ExprRef& ref);
/// Σ c_i · a_i   (the refs of all a_i merged by kind and index)
CompiledExpr expr_linear(const std::vector<double>& c, const std::vector<CompiledExpr>& a, const std::string& text);
/// a · b^p
CompiledExpr expr_mul_pow(const CompiledExpr& a, const CompiledExpr& b, double p, const std::string& text);

}  // namespace isd::optim
