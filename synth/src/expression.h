// synth/src/expression.h — the expression reader behind every `EXPR` of a network file (internal).
//
// Our own lexer and recursive-descent recogniser run over the text first: they know the exact column
// of every token, enforce the nesting limit before GiNaC's recursive parser ever sees the text, check
// which names are allowed where, and bound the size of powers (2^2^2^2^2 would make CLN compute a
// 20 000-digit integer; (a+b+c)^1000 would make normal() expand forever). They emit a fully
// parenthesised canonical text with conventional precedence (-a^2 = -(a^2), a^-2*b = a^(-2)*b,
// a^b^c = a^(b^c); GiNaC's own grammar differs), exact rationals for decimal literals and private
// symbol names, which GiNaC::parser (strict, with a symbol table) turns into the expression.
#pragma once

#include "isd/synth/network.h"

#include <ginac/ginac.h>

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace isd::synth::detail {

/// Deepest nesting of parentheses, unary signs and powers an expression may have.
constexpr int kMaxExpressionDepth = 200;
/// Largest polynomial degree a power may produce (x^3 is typical; x^1000 would only make trouble).
constexpr double kMaxDegree = 100;

/// What an expression may refer to.
enum class ExprContext {
  Number,       ///< a parameter's value or bound: numbers and arithmetic only
  Coefficient,  ///< mass, k =, c =, b =: parameters
  SpringLaw,    ///< F = ... of a spring: parameters and the deflection x
  DamperLaw,    ///< F = ... of a damper: parameters and the relative velocity v
  Admittance,   ///< Y = ... of an admittance element: parameters and s, rational in s
  Output,       ///< parameters and disp(NODE), vel(NODE), acc(NODE), force(ELEMENT)
  Problem,      ///< objectives and constraints: parameters, rms(OUTPUT), baseline(OUTPUT)
};

struct ExprEnv {
  ExprContext context = ExprContext::Number;
  std::string file;
  int line = 0;
  int column = 0;  ///< 1-based column of the expression's first byte in its line
  const std::map<std::string, GiNaC::symbol>* params = nullptr;
  const GiNaC::symbol* x = nullptr;
  const GiNaC::symbol* v = nullptr;
  const GiNaC::symbol* s = nullptr;  ///< Admittance only: the Laplace variable
  /// Admittance only: what must be rational in s, in the messages ("an admittance", "a weight").
  const char* rational_what = "an admittance";
  std::function<bool(const std::string&)> is_node;     ///< Output only
  std::function<bool(const std::string&)> is_element;  ///< Output only
  /// Output only: 0 when the name is not a body, else its number of coordinates (2, or 3 with roll).
  std::function<int(const std::string&)> body_axes;
  /// Output only: placeholder symbols, shared by all outputs of a network (one per observable).
  std::vector<std::pair<GiNaC::symbol, Observable>>* observables = nullptr;
  /// Problem only: whether a name is an output of this network; the placeholders of rms()/baseline().
  std::function<bool(const std::string&)> is_output;
  /// Problem only: whether a name is an input of this network (a road track or a force).
  std::function<bool(const std::string&)> is_input;
  /// Output only: the node and element names, asked for only after an unknown one ("did you mean").
  std::function<std::vector<std::string>()> node_names, element_names;
  /// Problem only: the names of the outputs and inputs, for "did you mean" after an unknown one.
  std::vector<std::string> output_names, input_names;
  ProblemRefs* problem_refs = nullptr;
};

/// Parse one expression. Throws Error at the exact line:column of the problem.
GiNaC::ex parse_expression(std::string_view text, const ExprEnv& env);

/// Names that cannot be parameters (they mean something else inside expressions or in the model).
bool is_reserved_name(const std::string& name);

}  // namespace isd::synth::detail
