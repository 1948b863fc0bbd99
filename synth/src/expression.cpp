// synth/src/expression.cpp — lexer, recogniser and canonical text for GiNaC::parser (see expression.h).
#include "expression.h"

#include "bodies.h"
#include "nonsmooth.h"

#include "isd/support/nearest.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

namespace isd::synth::detail {
namespace {

enum class Tok { Number, Ident, Op, LParen, RParen, Comma, End };

struct Token {
  Tok kind;
  size_t pos;        ///< byte offset in the expression text
  std::string text;  ///< the token as written
};

/// Functions an expression may call (all of them smooth where suspensions operate, and all known to
/// GiNaC's default reader and to C's <math.h>, so the code generator can print them).
const std::set<std::string>& functions() {
  static const std::set<std::string> f{"sqrt", "exp", "log", "sin", "cos", "tanh", "atan"};
  return f;
}

bool is_observable_name(const std::string& s) { return s == "disp" || s == "vel" || s == "acc" || s == "force"; }

bool ident_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

/// Upper bounds the recogniser keeps for each subexpression so that powers cannot explode.
struct Size {
  bool numeric = true;  ///< no symbol at all: GiNaC evaluates it exactly, at parse time
  double value = 0;     ///< its value in double precision (numeric only; may be inf or NaN)
  double bits = 0;      ///< bound on the bits of numerator + denominator (numeric only)
  double degree = 0;    ///< bound on the polynomial degree in the symbols
  bool has_s = false;   ///< contains the Laplace variable s (admittances only)
};

class Reader {
 public:
  Reader(std::string_view text, const ExprEnv& env) : text_(text), env_(env) {}

  GiNaC::ex run() {
    lex();
    check_parentheses();
    if (tokens_[0].kind == Tok::End) fail(0, "expected an expression");
    std::string canonical;
    expr(canonical, 0);
    if (peek().kind != Tok::End) fail(peek().pos, "unexpected '" + peek().text + "' (expected an operator)");
    try {
      GiNaC::parser p(table_, /*strict=*/true);
      return p(canonical);
    } catch (const std::exception& e) {
      // Division by zero in a constant and the like: GiNaC reports it while building.
      fail(0, std::string("cannot evaluate expression: ") + e.what());
    }
  }

 private:
  [[noreturn]] void fail(size_t pos, const std::string& message) const {
    throw Error(SourceLoc{env_.file, env_.line, env_.column + static_cast<int>(pos)}, message);
  }

  void lex() {
    size_t i = 0;
    const size_t n = text_.size();
    while (i < n) {
      const char c = text_[i];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++i;
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && i + 1 < n && std::isdigit(static_cast<unsigned char>(text_[i + 1])))) {
        const size_t start = i;
        while (i < n && std::isdigit(static_cast<unsigned char>(text_[i]))) ++i;
        if (i < n && text_[i] == '.') {
          ++i;
          while (i < n && std::isdigit(static_cast<unsigned char>(text_[i]))) ++i;
        }
        bool bad = false;
        if (i < n && (text_[i] == 'e' || text_[i] == 'E')) {
          ++i;
          if (i < n && (text_[i] == '+' || text_[i] == '-')) ++i;
          if (i >= n || !std::isdigit(static_cast<unsigned char>(text_[i]))) bad = true;
          while (i < n && std::isdigit(static_cast<unsigned char>(text_[i]))) ++i;
        }
        // "2x", "1.2.3", "1e": a number glued to letters or dots is a typo, not implicit multiplication.
        if (i < n && (ident_char(text_[i]) || text_[i] == '.')) {
          bad = true;
          while (i < n && (ident_char(text_[i]) || text_[i] == '.')) ++i;
        }
        std::string t(text_.substr(start, i - start));
        if (bad) fail(start, "bad number '" + t + "'");
        tokens_.push_back({Tok::Number, start, t});
      } else if (ident_start(c)) {
        // A dotted name (strut.k, a.b.mid) refers to something inside a part (`use`, `--fill`):
        // every piece is itself a name, so "a." and "a.2" are typos, not names.
        const size_t start = i;
        while (i < n && ident_char(text_[i])) ++i;
        while (i < n && text_[i] == '.') {
          if (i + 1 >= n || !ident_start(text_[i + 1])) {
            while (i < n && (ident_char(text_[i]) || text_[i] == '.')) ++i;
            fail(start, "bad name '" + std::string(text_.substr(start, i - start)) +
                            "' (a dotted name is NAME.NAME, each part a name)");
          }
          ++i;
          while (i < n && ident_char(text_[i])) ++i;
        }
        tokens_.push_back({Tok::Ident, start, std::string(text_.substr(start, i - start))});
      } else if (c == '+' || c == '-' || c == '*' || c == '/' || c == '^') {
        tokens_.push_back({Tok::Op, i, std::string(1, c)});
        ++i;
      } else if (c == '(') {
        tokens_.push_back({Tok::LParen, i, "("});
        ++i;
      } else if (c == ')') {
        tokens_.push_back({Tok::RParen, i, ")"});
        ++i;
      } else if (c == ',') {
        tokens_.push_back({Tok::Comma, i, ","});
        ++i;
      } else {
        const unsigned char u = static_cast<unsigned char>(c);
        std::string shown = (u >= 0x20 && u < 0x7f) ? std::string(1, c) : "\\x" + hex(u);
        fail(i, "unexpected character '" + shown + "'");
      }
    }
    tokens_.push_back({Tok::End, n, "end of expression"});
  }

  static std::string hex(unsigned char u) {
    const char* d = "0123456789abcdef";
    return {d[u >> 4], d[u & 15]};
  }

  // Balance and depth of parentheses, checked on the flat token list (no recursion) so that a
  // 10 000-deep input fails here, at the exact '(' that crosses the limit.
  void check_parentheses() const {
    std::vector<size_t> open;
    for (const Token& t : tokens_) {
      if (t.kind == Tok::LParen) {
        open.push_back(t.pos);
        if (static_cast<int>(open.size()) > kMaxExpressionDepth)
          fail(t.pos, "expression nested too deeply (more than " + std::to_string(kMaxExpressionDepth) + " levels)");
      } else if (t.kind == Tok::RParen) {
        if (open.empty()) fail(t.pos, "unbalanced parentheses: ')' without '('");
        open.pop_back();
      }
    }
    if (!open.empty()) fail(open.back(), "unbalanced parentheses: '(' is never closed");
  }

  const Token& peek() const { return tokens_[at_]; }
  const Token& next() { return tokens_[at_++]; }
  bool is_op(char c) const { return peek().kind == Tok::Op && peek().text[0] == c; }

  [[noreturn]] void expected_operand() const {
    const Token& t = peek();
    if (t.kind == Tok::End) fail(t.pos, "expected an operand at the end of the expression");
    fail(t.pos, "expected an operand, found '" + t.text + "'");
  }

  struct DepthGuard {
    DepthGuard(Reader& r, size_t pos) : r_(r) {
      if (++r_.depth_ > kMaxExpressionDepth)
        r_.fail(pos, "expression nested too deeply (more than " + std::to_string(kMaxExpressionDepth) + " levels)");
    }
    ~DepthGuard() { --r_.depth_; }
    DepthGuard(const DepthGuard&) = delete;
    DepthGuard& operator=(const DepthGuard&) = delete;
    Reader& r_;
  };

  // expr := term (('+'|'-') term)*  — a loop, so a megabyte-long sum costs no stack.
  Size expr(std::string& out, int) {
    std::string t;
    Size s = term(t);
    if (!is_op('+') && !is_op('-')) {
      out += t;
      return s;
    }
    out += "(" + t + ")";
    while (is_op('+') || is_op('-')) {
      const char op = next().text[0];
      std::string r;
      const Size rs = term(r);
      out += op;
      out += "(" + r + ")";
      s = combine_add(s, rs, op);
    }
    return s;
  }

  // term := unary (('*'|'/') unary)*
  Size term(std::string& out) {
    std::string t;
    Size s = unary(t);
    if (!is_op('*') && !is_op('/')) {
      out += t;
      return s;
    }
    out += "(" + t + ")";
    while (is_op('*') || is_op('/')) {
      const char op = next().text[0];
      std::string r;
      const Size rs = unary(r);
      out += op;
      out += "(" + r + ")";
      s.degree += rs.degree;
      s.bits += rs.bits;
      s.value = op == '*' ? s.value * rs.value : s.value / rs.value;
      s.numeric = s.numeric && rs.numeric;
      s.has_s = s.has_s || rs.has_s;
    }
    return s;
  }

  static Size combine_add(Size a, const Size& b, char op) {
    a.degree = std::max(a.degree, b.degree);
    a.bits = std::max(a.bits, b.bits) + 1;
    a.value = op == '+' ? a.value + b.value : a.value - b.value;
    a.numeric = a.numeric && b.numeric;
    a.has_s = a.has_s || b.has_s;
    return a;
  }

  // unary := ('+'|'-') unary | power.  The sign binds looser than '^': -a^2 = -(a^2).
  Size unary(std::string& out) {
    DepthGuard guard(*this, peek().pos);
    if (is_op('-') || is_op('+')) {
      const char op = next().text[0];
      std::string u;
      Size s = unary(u);
      if (op == '-') {
        out += "(-(" + u + "))";
        s.value = -s.value;
      } else {
        out += u;
      }
      return s;
    }
    return power(out);
  }

  // power := primary ('^' unary)?  — right associative, and the exponent may carry a sign.
  Size power(std::string& out) {
    std::string b;
    Size base = primary(b);
    if (!is_op('^')) {
      out += b;
      return base;
    }
    const size_t caret = next().pos;
    std::string e;
    const Size ex = unary(e);
    out += "(" + b + ")^(" + e + ")";
    // An admittance must be rational in s: s only under integer powers, never in an exponent.
    if (ex.has_s)
      fail(caret, std::string("'s' in an exponent: ") + env_.rational_what + " must be a rational function of s");
    if (base.has_s && !(ex.numeric && std::isfinite(ex.value) && ex.value == std::floor(ex.value)))
      fail(caret, std::string("non-integer power of an expression in s: ") + env_.rational_what +
                      " must be a rational function of s");
    Size s = base;
    if (ex.numeric) {
      const double k = std::fabs(ex.value);
      if (!std::isfinite(k)) fail(caret, "power too large: the exponent is not a finite number");
      s.degree = base.degree * k;
      if (s.degree > kMaxDegree)
        fail(caret, "power too large: degree " + fmt(s.degree) + " (the limit is " + fmt(kMaxDegree) + ")");
      if (base.numeric) {
        s.bits = std::max(base.bits, 1.0) * k;
        if (s.bits > 65536) fail(caret, "power too large: the number would have about " + fmt(s.bits) + " bits");
        s.value = std::pow(base.value, ex.value);
      }
    } else {
      // A symbolic exponent (x^p): not a polynomial; GiNaC keeps it as it is.
      s.numeric = false;
      s.degree = base.degree + 1;
    }
    return s;
  }

  static std::string fmt(double d) {
    std::ostringstream o;
    o << d;
    return o.str();
  }

  Size primary(std::string& out) {
    const Token& t = peek();
    switch (t.kind) {
      case Tok::Number: {
        next();
        return number(t, out);
      }
      case Tok::LParen: {
        next();
        std::string inner;
        Size s = expr(inner, 0);
        if (peek().kind != Tok::RParen) fail(peek().pos, "expected ')', found '" + peek().text + "'");
        next();
        out += "(" + inner + ")";
        return s;
      }
      case Tok::Ident:
        next();
        return identifier(t, out);
      default:
        expected_operand();
    }
  }

  // A decimal literal becomes an exact rational so that symbolic identities stay exact.
  Size number(const Token& t, std::string& out) {
    errno = 0;
    const double value = std::strtod(t.text.c_str(), nullptr);
    std::string mantissa;
    long long exponent = 0;
    size_t i = 0;
    bool after_point = false;
    for (; i < t.text.size() && t.text[i] != 'e' && t.text[i] != 'E'; ++i) {
      if (t.text[i] == '.') {
        after_point = true;
      } else {
        mantissa += t.text[i];
        if (after_point) --exponent;
      }
    }
    mantissa.erase(0, std::min(mantissa.find_first_not_of('0'), mantissa.size()));
    Size s;
    s.numeric = true;
    s.value = value;
    if (mantissa.empty()) {
      out += "0";
      return s;
    }
    // strtod reports ERANGE for subnormal results too (1e-308): those fit in a double. Refused are
    // overflow and a non-zero literal that underflows to 0.
    if (!std::isfinite(value) || value == 0) fail(t.pos, "number out of range '" + t.text + "'");
    if (mantissa.size() > 100) fail(t.pos, "number has too many digits (more than 100)");
    if (i < t.text.size()) exponent += std::strtoll(t.text.c_str() + i + 1, nullptr, 10);  // range-checked above
    if (exponent >= 0) {
      out += "(" + mantissa + std::string(static_cast<size_t>(exponent), '0') + ")";
    } else {
      out += "(" + mantissa + "/1" + std::string(static_cast<size_t>(-exponent), '0') + ")";
    }
    s.bits = 3.33 * static_cast<double>(mantissa.size() + static_cast<size_t>(std::llabs(exponent)));
    return s;
  }

  Size identifier(const Token& t, std::string& out) {
    const std::string& name = t.text;
    const ExprContext ctx = env_.context;
    if (nonsmooth_arity(name)) return nonsmooth_call(t, out);
    if (functions().count(name)) {
      if (peek().kind != Tok::LParen) fail(peek().pos, "expected '(' after the function '" + name + "'");
      next();
      std::string arg;
      Size s = expr(arg, 0);
      if (peek().kind == Tok::Comma) fail(peek().pos, "the function '" + name + "' takes one argument");
      if (peek().kind != Tok::RParen) fail(peek().pos, "expected ')', found '" + peek().text + "'");
      next();
      if (s.has_s)
        fail(t.pos,
             "'" + name + "' of an expression in s: " + env_.rational_what + " must be a rational function of s");
      out += name + "(" + arg + ")";
      if (s.numeric) s.value = apply(name, s.value);
      return s;
    }
    BodyAxis axis{};
    ObservableKind body_kind{};
    if (peek().kind == Tok::LParen && body_observable_name(name, axis, body_kind)) {
      if (ctx != ExprContext::Output) fail(t.pos, "'" + name + "(...)' can only be used in an output");
      body_observable(t, axis, body_kind, out);
      Size s;
      s.numeric = false;
      s.degree = 1;
      return s;
    }
    if (ctx == ExprContext::Problem &&
        (name == "rms" || name == "baseline" || name == "hinf" || time_measure(name) != ProblemRef::Param) &&
        peek().kind == Tok::LParen) {
      problem_ref(t, out);
      Size s;
      s.numeric = false;
      s.degree = 1;
      return s;
    }
    if (peek().kind == Tok::LParen && !is_observable_name(name)) fail(t.pos, "unknown function '" + name + "'");
    Size s;
    s.numeric = false;
    s.degree = 1;
    if (ctx == ExprContext::Number) {
      fail(t.pos, "expected a number, found '" + name + "' (parameter values and bounds are numbers)");
    }
    if (name == "x" && !(env_.params && env_.params->count(name))) {
      if (ctx != ExprContext::SpringLaw)
        fail(t.pos, "'x' (the deflection) can only be used in a spring's force law 'F = ...'");
      out += sym("isd_x", *env_.x);
      return s;
    }
    if (name == "v" && !(env_.params && env_.params->count(name))) {
      if (ctx != ExprContext::DamperLaw)
        fail(t.pos, "'v' (the relative velocity) can only be used in a damper's force law 'F = ...'");
      out += sym("isd_v", *env_.v);
      return s;
    }
    if (name == "s" && !(env_.params && env_.params->count(name))) {
      if (ctx != ExprContext::Admittance)
        fail(t.pos, "'s' (the Laplace variable) can only be used in an admittance's 'Y = ...'");
      out += sym("isd_laplace_s", *env_.s);
      s.has_s = true;
      return s;
    }
    if (is_observable_name(name)) {
      if (ctx != ExprContext::Output) fail(t.pos, "'" + name + "(...)' can only be used in an output");
      observable(t, out);
      return s;
    }
    auto it = env_.params->find(name);
    if (it == env_.params->end()) {
      std::vector<std::string> known;
      for (const auto& kv : *env_.params) known.push_back(kv.first);
      fail(t.pos, "unknown parameter '" + name + "'" + support::suggestion(name, known));
    }
    out += sym(name, it->second);
    return s;
  }

  // abs(u), sign(u), min(a, b), max(a, b): force laws and outputs only (the optimiser's own
  // evaluator of objectives and the parameter values know none of them).
  Size nonsmooth_call(const Token& t, std::string& out) {
    const std::string& name = t.text;
    const int arity = nonsmooth_arity(name);
    const ExprContext ctx = env_.context;
    if (ctx != ExprContext::SpringLaw && ctx != ExprContext::DamperLaw && ctx != ExprContext::Output)
      fail(t.pos, "the function '" + name + "' can only be used in a force law 'F = ...' or an output");
    if (peek().kind != Tok::LParen) fail(peek().pos, "expected '(' after the function '" + name + "'");
    next();
    const std::string takes = arity == 1 ? "one argument" : "two arguments";
    std::string args;
    Size s;
    std::vector<double> values;
    for (int k = 0; k < arity; ++k) {
      if (k > 0) {
        if (peek().kind != Tok::Comma)
          fail(peek().pos, "the function '" + name + "' takes " + takes + ", found " + std::to_string(k));
        next();
        args += ",";
      }
      if (peek().kind == Tok::RParen || peek().kind == Tok::Comma)
        fail(peek().pos, "the function '" + name + "' takes " + takes + ": expected an argument");
      std::string a;
      const Size as = expr(a, 0);
      args += "(" + a + ")";
      values.push_back(as.value);
      s = k == 0 ? as : combine_add(s, as, '+');
    }
    if (peek().kind == Tok::Comma) fail(peek().pos, "the function '" + name + "' takes " + takes + ", found more");
    if (peek().kind != Tok::RParen) fail(peek().pos, "expected ')', found '" + peek().text + "'");
    next();
    out += nonsmooth_ginac_name(name) + "(" + args + ")";
    // A constant call (max(2, 3)^1000) keeps its value, so that the power bound still sees it.
    if (s.numeric) {
      const double a = values[0];
      s.value = name == "abs"    ? std::fabs(a)
                : name == "sign" ? static_cast<double>((a > 0) - (a < 0))
                : name == "max"  ? std::max(a, values[1])
                                 : std::min(a, values[1]);
    }
    return s;
  }

  static double apply(const std::string& f, double a) {
    if (f == "sqrt") return std::sqrt(a);
    if (f == "exp") return std::exp(a);
    if (f == "log") return std::log(a);
    if (f == "sin") return std::sin(a);
    if (f == "cos") return std::cos(a);
    if (f == "tanh") return std::tanh(a);
    return std::atan(a);
  }

  void observable(const Token& t, std::string& out) {
    if (peek().kind != Tok::LParen) fail(peek().pos, "expected '(' after '" + t.text + "'");
    next();
    const Token& arg = peek();
    const bool is_force = t.text == "force";
    if (arg.kind != Tok::Ident)
      fail(arg.pos, std::string("expected ") + (is_force ? "an element" : "a node") + " name in '" + t.text + "(...)'");
    next();
    if (is_force ? !env_.is_element(arg.text) : !env_.is_node(arg.text)) {
      const auto names = is_force ? env_.element_names : env_.node_names;
      const std::string near = names ? support::nearest_name(arg.text, names()) : std::string();
      const std::string hint = near.empty() ? "" : " (did you mean '" + near + "'?)";
      fail(arg.pos, is_force ? "unknown element '" + arg.text + "'" + hint
                             : "unknown node '" + arg.text + "'" + (hint.empty() ? " (no element mentions it)" : hint));
    }
    if (peek().kind != Tok::RParen) fail(peek().pos, "expected ')', found '" + peek().text + "'");
    next();
    const ObservableKind kind = t.text == "disp"  ? ObservableKind::Disp
                                : t.text == "vel" ? ObservableKind::Vel
                                : t.text == "acc" ? ObservableKind::Acc
                                                  : ObservableKind::Force;
    auto& obs = *env_.observables;
    auto it = std::find_if(obs.begin(), obs.end(),
                           [&](const auto& o) { return o.second.kind == kind && o.second.target == arg.text; });
    if (it == obs.end()) {
      obs.emplace_back(GiNaC::symbol(t.text + "(" + arg.text + ")"), Observable{kind, arg.text});
      it = obs.end() - 1;
    }
    out += sym("isd_o_" + t.text + "_" + arg.text, it->first);
  }

  // heave(BODY), pitch_vel(BODY), …: the observable of the body's coordinate node (bodies.h).
  void body_observable(const Token& t, BodyAxis axis, ObservableKind kind, std::string& out) {
    next();  // '('
    const Token& arg = peek();
    if (arg.kind != Tok::Ident) fail(arg.pos, "expected a body name in '" + t.text + "(...)'");
    next();
    const int axes = env_.body_axes ? env_.body_axes(arg.text) : 0;
    if (axes == 0) fail(arg.pos, "unknown body '" + arg.text + "' (bodies are declared by 'body NAME m = ...')");
    if (axis == BodyAxis::Roll && axes < 3)
      fail(arg.pos,
           "body '" + arg.text + "' does not roll (it has no 'Ix = ...'), so '" + t.text + "(...)' is not defined");
    if (peek().kind != Tok::RParen) fail(peek().pos, "expected ')', found '" + peek().text + "'");
    next();
    const std::string target = body_coordinate(arg.text, axis);
    auto& obs = *env_.observables;
    auto it = std::find_if(obs.begin(), obs.end(),
                           [&](const auto& o) { return o.second.kind == kind && o.second.target == target; });
    if (it == obs.end()) {
      obs.emplace_back(GiNaC::symbol(t.text + "(" + arg.text + ")"), Observable{kind, target});
      it = obs.end() - 1;
    }
    out += sym("isd_b_" + t.text + "_" + arg.text, it->first);
  }

  /// The time-domain measures of a design problem: peak(OUT), vdv(OUT), mean_square(OUT); Param
  /// for any other name.
  static ProblemRef::Kind time_measure(const std::string& name) {
    if (name == "peak") return ProblemRef::Peak;
    if (name == "vdv") return ProblemRef::Vdv;
    if (name == "mean_square") return ProblemRef::MeanSquare;
    return ProblemRef::Param;
  }

  // rms(OUT) / rms(OUT, IN, …) / hinf(OUT) / hinf(OUT, IN) / baseline(OUT) / peak(OUT) / vdv(OUT) /
  // mean_square(OUT) of a design problem: one placeholder symbol per (kind, output, set of inputs).
  void problem_ref(const Token& t, std::string& out) {
    next();  // '('
    const Token& arg = peek();
    if (arg.kind != Tok::Ident) fail(arg.pos, "expected an output name in '" + t.text + "(...)'");
    next();
    const bool is_rms = t.text == "rms", is_hinf = t.text == "hinf";
    const ProblemRef::Kind measure = time_measure(t.text);
    if ((is_rms || is_hinf || measure != ProblemRef::Param) && !env_.is_output(arg.text))
      fail(arg.pos, "unknown output '" + arg.text + "' in '" + t.text + "(...)'" +
                        support::suggestion(arg.text, env_.output_names));
    std::vector<std::string> inputs;
    while (peek().kind == Tok::Comma) {
      if (measure != ProblemRef::Param)
        fail(peek().pos, t.text +
                             "(OUTPUT) takes one output (it is over a simulation of every deterministic input "
                             "together)");
      if (!is_rms && !is_hinf)
        fail(peek().pos, "baseline(OUTPUT) takes one output (it is the baseline's total RMS, over all its inputs)");
      if (is_hinf && !inputs.empty())
        fail(peek().pos, "hinf(OUTPUT, INPUT) takes one input (the norm of one transfer)");
      next();
      const Token& in = peek();
      if (in.kind != Tok::Ident)
        fail(in.pos, "expected an input name (a road track or a force) in '" + t.text + "(...)'");
      if (!env_.is_input || !env_.is_input(in.text))
        fail(in.pos, "unknown input '" + in.text + "' in '" + t.text + "(...)'" +
                         (env_.input_names.empty() ? std::string(" (this network has no named input)")
                                                   : support::suggestion(in.text, env_.input_names)));
      if (std::find(inputs.begin(), inputs.end(), in.text) != inputs.end())
        fail(in.pos, "the input '" + in.text + "' is named twice in 'rms(...)'");
      inputs.push_back(in.text);
      next();
    }
    if (peek().kind != Tok::RParen) fail(peek().pos, "expected ')', found '" + peek().text + "'");
    next();
    std::sort(inputs.begin(), inputs.end());
    std::string key = arg.text;
    for (const auto& in : inputs) key += "," + in;
    const ProblemRef::Kind kind = is_rms                         ? ProblemRef::Rms
                                  : is_hinf                      ? ProblemRef::Hinf
                                  : measure != ProblemRef::Param ? measure
                                                                 : ProblemRef::Baseline;
    auto& refs = *env_.problem_refs;
    auto it = std::find_if(refs.begin(), refs.end(), [&](const auto& r) {
      return r.second.kind == kind && r.second.name == arg.text && r.second.inputs == inputs;
    });
    if (it == refs.end()) {
      refs.emplace_back(
          GiNaC::symbol(t.text + "(" + key + ")"),
          ProblemRef{kind, arg.text, SourceLoc{env_.file, env_.line, env_.column + static_cast<int>(arg.pos)}, inputs});
      it = refs.end() - 1;
    }
    out += sym("isd_p_" + t.text + "_" + key, it->first);
  }

  /// A private name for GiNaC's lexer: the user's own names may collide with GiNaC literals (I, Pi).
  std::string sym(const std::string& key, const GiNaC::symbol& s) {
    auto it = private_names_.find(key);
    if (it != private_names_.end()) return it->second;
    std::string name = "isd_s" + std::to_string(private_names_.size());
    private_names_.emplace(key, name);
    table_[name] = s;
    return name;
  }

  std::string_view text_;
  const ExprEnv& env_;
  std::vector<Token> tokens_;
  size_t at_ = 0;
  int depth_ = 0;
  std::map<std::string, std::string> private_names_;
  GiNaC::symtab table_;
};

}  // namespace

GiNaC::ex parse_expression(std::string_view text, const ExprEnv& env) { return Reader(text, env).run(); }

bool is_reserved_name(const std::string& name) {
  static const std::set<std::string> reserved{"x", "v", "s", "q", "qd", "qdd", "ground"};
  return reserved.count(name) || is_observable_name(name) || functions().count(name) || nonsmooth_arity(name);
}

}  // namespace isd::synth::detail
