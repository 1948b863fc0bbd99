// isd/synth/problem.h — design problems as data: `objective NAME = EXPR`, `constraint EXPR <= EXPR`
// (or >=) and `baseline FILE` in a network file, and the same expressions from the command line
// (docs/optimization.md). The statements are parsed with the network (parse_network fills
// Network::objectives / constraints / baseline_file); this header adds the option forms and the
// compilation of an expression and of its GiNaC derivatives into plain postfix programs that carry
// no GiNaC (the optimiser evaluates them on many threads).
#pragma once

#include "isd/synth/network.h"

#include <string>
#include <vector>

namespace isd::synth {

/// One instruction of a postfix program (mirrors isd::optim::ExprInstr; the CLI converts).
struct RpnOp {
  enum Kind { Number, Load, Add, Mul, Pow, Call };
  Kind kind = Number;
  double value = 0.0;    ///< Number
  int arg = 0;           ///< Load: slot; Add, Mul: operand count
  std::string function;  ///< Call: exp, log, sin, cos, tanh, atan, abs
};
using Rpn = std::vector<RpnOp>;

/// An expression compiled for numeric use: its slots, its value and ∂/∂slot for every slot
/// (GiNaC's diff of the parsed expression). Baseline slots are constants to the optimiser, but their
/// derivatives are compiled too (d has one entry per slot).
struct CompiledProblemExpr {
  std::string text;
  std::vector<ProblemRef> refs;
  Rpn value;
  std::vector<Rpn> d;
};

/// Compile an expression over `refs` (rms()/baseline() placeholders) and the network's parameters.
/// Throws Error at `loc` for what a numeric program cannot express (a complex number, an unknown
/// function).
CompiledProblemExpr compile_problem_expr(const Network& net, const GiNaC::ex& e, const ProblemRefs& refs,
                                         const std::string& text, const SourceLoc& loc);

/// `--objective "EXPR"` or `--objective "NAME = EXPR"`: errors are Error with file = `origin`
/// (e.g. "--objective"), line 1 and the column in the option's text. Without a NAME the name is the
/// expression's text.
ObjectiveStatement parse_objective_option(const Network& net, const std::string& text,
                                          const std::string& origin = "--objective");
/// `--constraint "EXPR <= EXPR"` (or >=), reported the same way.
ConstraintStatement parse_constraint_option(const Network& net, const std::string& text,
                                            const std::string& origin = "--constraint");

namespace detail {
/// For parse_network: the text after `objective` / `constraint` on a line, its column and line.
void parse_problem_statement(Network& net, const std::string& keyword, const std::string& text, int line, int column,
                             const std::map<std::string, GiNaC::symbol>& params);
}  // namespace detail

}  // namespace isd::synth
