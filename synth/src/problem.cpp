// synth/src/problem.cpp — objectives, constraints and their compilation (isd/synth/problem.h).
#include "isd/synth/problem.h"

#include "expression.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <sstream>
#include <set>

namespace isd::synth {

namespace {

bool valid_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::map<std::string, GiNaC::symbol> param_table(const Network& net) {
  std::map<std::string, GiNaC::symbol> t;
  for (const Param& p : net.params) t.emplace(p.name, p.symbol);
  return t;
}

GiNaC::ex parse_part(const Network& net, const std::string& text, const SourceLoc& at,
                     const std::map<std::string, GiNaC::symbol>& params, ProblemRefs& refs) {
  detail::ExprEnv env;
  env.context = detail::ExprContext::Problem;
  env.file = at.file;
  env.line = at.line;
  env.column = at.column;
  env.params = &params;
  env.is_output = [&net](const std::string& n) {
    for (const Output& o : net.outputs)
      if (o.name == n) return true;
    return false;
  };
  for (const Output& o : net.outputs) env.output_names.push_back(o.name);
  // With signal inputs the shares of a variance are the independent random signals'; otherwise
  // the road tracks' and the forces'.
  if (net.has_signal_inputs()) {
    env.input_names = net.stochastic_signals();
  } else {
    for (const RoadInput& r : net.roads) env.input_names.push_back(r.track);
    for (const ForceInput& f : net.forces) env.input_names.push_back(f.name);
  }
  env.is_input = [names = env.input_names](const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  env.problem_refs = &refs;
  return detail::parse_expression(text, env);
}

size_t skip_space(const std::string& s, size_t i) {
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return i;
}

ObjectiveStatement objective(const Network& net, const std::string& text, const SourceLoc& at,
                             const std::map<std::string, GiNaC::symbol>& params, bool name_required) {
  ObjectiveStatement o;
  // NAME = EXPR (the name is required in a file, optional on the command line).
  size_t i = skip_space(text, 0), j = i;
  while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_')) ++j;
  const size_t eq = skip_space(text, j);
  const bool named = j > i && eq < text.size() && text[eq] == '=' && (eq + 1 >= text.size() || text[eq + 1] != '=');
  size_t expr_at = 0;
  if (named) {
    o.name = text.substr(i, j - i);
    if (!valid_name(o.name))
      throw Error(
          {at.file, at.line, at.column + static_cast<int>(i)},
          "invalid objective name '" + o.name + "' (names are letters, digits and '_', not starting with a digit)");
    expr_at = skip_space(text, eq + 1);
  } else if (name_required) {
    throw Error({at.file, at.line, at.column + static_cast<int>(j == i ? i : skip_space(text, j))},
                "expected 'objective NAME = EXPR'");
  }
  o.text = text.substr(expr_at);
  while (!o.text.empty() && std::isspace(static_cast<unsigned char>(o.text.back()))) o.text.pop_back();
  if (o.text.empty())
    throw Error({at.file, at.line, at.column + static_cast<int>(expr_at)}, "the objective is missing EXPR");
  if (!named) o.name = o.text;
  o.loc = {at.file, at.line, at.column + static_cast<int>(expr_at)};
  o.expr = parse_part(net, o.text, o.loc, params, o.refs);
  return o;
}

ConstraintStatement constraint(const Network& net, const std::string& text, const SourceLoc& at,
                               const std::map<std::string, GiNaC::symbol>& params) {
  ConstraintStatement c;
  c.text = text.substr(skip_space(text, 0));
  while (!c.text.empty() && std::isspace(static_cast<unsigned char>(c.text.back()))) c.text.pop_back();
  c.loc = at;
  size_t rel = std::string::npos;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    const bool two = i + 1 < text.size() && text[i + 1] == '=';
    if ((ch == '<' || ch == '>') && two) {
      if (rel != std::string::npos)
        throw Error({at.file, at.line, at.column + static_cast<int>(i)},
                    "a constraint has one '<=' or '>=', found a second");
      rel = i;
      ++i;
    } else if (ch == '<' || ch == '>' || ch == '=') {
      throw Error({at.file, at.line, at.column + static_cast<int>(i)},
                  std::string("unexpected '") + ch + "' (a constraint is 'EXPR <= EXPR' or 'EXPR >= EXPR')");
    }
  }
  if (rel == std::string::npos)
    throw Error({at.file, at.line, at.column + static_cast<int>(text.size())},
                "expected '<=' or '>=' (a constraint is 'EXPR <= EXPR' or 'EXPR >= EXPR')");
  c.less_equal = text[rel] == '<';
  const std::string lhs = text.substr(0, rel), rhs = text.substr(rel + 2);
  if (skip_space(lhs, 0) >= lhs.size())
    throw Error({at.file, at.line, at.column + static_cast<int>(rel)}, "the constraint is missing the left-hand side");
  if (skip_space(rhs, 0) >= rhs.size())
    throw Error({at.file, at.line, at.column + static_cast<int>(rel + 2)},
                "the constraint is missing the right-hand side");
  c.lhs = parse_part(net, lhs, at, params, c.refs);
  c.rhs = parse_part(net, rhs, {at.file, at.line, at.column + static_cast<int>(rel + 2)}, params, c.refs);
  return c;
}

// GiNaC expression → postfix program. GiNaC's operand order depends on symbol serials and on hashes
// seeded from addresses in its library (so it changes from run to run), and so does the sign it
// gives a sum that stands as a factor: (a − b)·c may come as −(b − a)·c. The program is written
// from a form that depends on neither, so that it, and the rounding of its sums and products, are
// the same in every run: operands in the order of a canonical key, and every sum that is a factor,
// or the base of an integer power, oriented so that its first term (keys compared without sign) is
// positive, with the sign moved to the product's number.
class Compiler {
 public:
  explicit Compiler(const SourceLoc& loc) : loc_(loc) {}
  std::vector<GiNaC::symbol> symbols;  // slot i ↔ symbols[i]

  void emit(const GiNaC::ex& e, Rpn& out) const {
    using namespace GiNaC;
    if (is_a<numeric>(e)) {
      const numeric& n = ex_to<numeric>(e);
      if (!n.is_real()) fail("the expression is complex");
      out.push_back({RpnOp::Number, n.to_double(), 0, {}});
    } else if (is_a<constant>(e)) {
      const ex v = e.evalf();
      if (!is_a<numeric>(v)) fail("cannot evaluate a constant");
      emit(v, out);
    } else if (is_a<symbol>(e)) {
      for (size_t i = 0; i < symbols.size(); ++i)
        if (symbols[i].is_equal(ex_to<symbol>(e))) {
          out.push_back({RpnOp::Load, 0.0, static_cast<int>(i), {}});
          return;
        }
      fail("internal error: a symbol without a slot");
    } else if (is_a<add>(e)) {
      emit_sum(e, false, out);
    } else if (is_a<mul>(e) || is_a<power>(e)) {
      const Product p = product(e);
      for (const Factor& f : p.factors) emit_factor(f, out);
      int count = static_cast<int>(p.factors.size());
      if (!p.coefficient.is_equal(1) || count == 0) {
        emit(p.coefficient, out);
        ++count;
      }
      if (count > 1) out.push_back({RpnOp::Mul, 0.0, count, {}});
    } else if (is_a<function>(e)) {
      static const std::set<std::string> known{"exp", "log", "sin", "cos", "tanh", "atan", "abs"};
      const std::string name = ex_to<function>(e).get_name();
      if (!known.count(name) || e.nops() != 1) fail("the function '" + name + "' cannot be used in a design problem");
      emit(e.op(0), out);
      out.push_back({RpnOp::Call, 0.0, 0, name});
    } else {
      fail("cannot compile this expression for the optimiser");
    }
  }

 private:
  // A factor of a product: `e` (a sum, a power or anything else but a product or a number), or, with
  // `negated`, the sum e with every term negated (or the power of that sum). The negation is kept
  // aside rather than built with GiNaC, which would orient the sum by its own order again.
  struct Factor {
    GiNaC::ex e;
    bool negated = false;
  };
  struct Product {
    GiNaC::numeric coefficient = 1;
    std::vector<Factor> factors;  // sorted by factor_key
  };

  static bool is_sum(const GiNaC::ex& e) { return GiNaC::is_exactly_a<GiNaC::add>(e); }

  // The sign of a term of a sum: a negative number, or a product whose number is negative. (A term
  // is never a sum: GiNaC flattens those.)
  static bool negative_term(const GiNaC::ex& t) {
    using namespace GiNaC;
    if (is_a<numeric>(t)) return ex_to<numeric>(t).is_real() && ex_to<numeric>(t).real() < 0;
    if (is_exactly_a<mul>(t))
      for (size_t i = 0; i < t.nops(); ++i)
        if (is_a<numeric>(t.op(i))) return ex_to<numeric>(t.op(i)).is_real() && ex_to<numeric>(t.op(i)).real() < 0;
    return false;
  }

  // The terms of a sum, each negated when `negated`, sorted by key.
  std::vector<GiNaC::ex> sum_terms(const GiNaC::ex& sum, bool negated) const {
    std::vector<GiNaC::ex> terms;
    for (size_t i = 0; i < sum.nops(); ++i) terms.push_back(negated ? GiNaC::ex(-sum.op(i)) : sum.op(i));
    std::vector<std::pair<std::string, GiNaC::ex>> keyed;
    for (const GiNaC::ex& t : terms) keyed.emplace_back(key(t), t);
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    terms.clear();
    for (const auto& k : keyed) terms.push_back(k.second);
    return terms;
  }

  // Whether a sum's first term, by the keys of its terms without their signs, is negative.
  bool leads_negative(const GiNaC::ex& sum) const {
    std::string first;
    bool negative = false;
    for (size_t i = 0; i < sum.nops(); ++i) {
      const GiNaC::ex& t = sum.op(i);
      const bool neg = negative_term(t);
      const std::string k = key(neg ? GiNaC::ex(-t) : t);
      if (i == 0 || k < first) first = k, negative = neg;
    }
    return negative;
  }

  Product product(const GiNaC::ex& e) const {
    using namespace GiNaC;
    Product p;
    const bool several = is_exactly_a<mul>(e);
    for (size_t i = 0; i < (several ? e.nops() : 1); ++i) {
      const ex f = several ? e.op(i) : e;
      if (is_a<numeric>(f)) {
        p.coefficient *= ex_to<numeric>(f);
      } else if (is_sum(f) && leads_negative(f)) {
        p.coefficient *= -1;
        p.factors.push_back({f, true});
      } else if (is_exactly_a<power>(f) && is_sum(f.op(0)) && f.op(1).info(info_flags::integer) &&
                 leads_negative(f.op(0))) {
        if (ex_to<numeric>(f.op(1)).is_odd()) p.coefficient *= -1;
        p.factors.push_back({f, true});
      } else {
        p.factors.push_back({f, false});
      }
    }
    std::vector<std::pair<std::string, Factor>> keyed;
    for (const Factor& f : p.factors) keyed.emplace_back(factor_key(f), f);
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    p.factors.clear();
    for (const auto& k : keyed) p.factors.push_back(k.second);
    return p;
  }

  void emit_sum(const GiNaC::ex& sum, bool negated, Rpn& out) const {
    const std::vector<GiNaC::ex> terms = sum_terms(sum, negated);
    for (const GiNaC::ex& t : terms) emit(t, out);
    out.push_back({RpnOp::Add, 0.0, static_cast<int>(terms.size()), {}});
  }

  void emit_factor(const Factor& f, Rpn& out) const {
    using namespace GiNaC;
    if (is_sum(f.e)) {
      emit_sum(f.e, f.negated, out);
    } else if (is_a<power>(f.e)) {
      if (is_sum(f.e.op(0)))
        emit_sum(f.e.op(0), f.negated, out);
      else
        emit(f.e.op(0), out);
      emit(f.e.op(1), out);
      out.push_back({RpnOp::Pow, 0.0, 0, {}});
    } else {
      emit(f.e, out);
    }
  }

  static std::string number_key(const GiNaC::numeric& n) {
    std::ostringstream o;
    o.precision(17);
    o << "n" << (n.is_real() ? n.to_double() : 0.0);
    return o.str();
  }

  static std::string join(const std::string& head, const std::vector<std::string>& parts) {
    std::string k = head + "(";
    for (const auto& part : parts) k += part + ",";
    return k + ")";
  }

  std::string sum_key(const GiNaC::ex& sum, bool negated) const {
    std::vector<std::string> parts;
    for (size_t i = 0; i < sum.nops(); ++i) parts.push_back(key(negated ? GiNaC::ex(-sum.op(i)) : sum.op(i)));
    std::sort(parts.begin(), parts.end());
    return join("+", parts);
  }

  std::string factor_key(const Factor& f) const {
    using namespace GiNaC;
    if (is_sum(f.e)) return sum_key(f.e, f.negated);
    if (is_a<power>(f.e))
      return join("^", {is_sum(f.e.op(0)) ? sum_key(f.e.op(0), f.negated) : key(f.e.op(0)), key(f.e.op(1))});
    return key(f.e);
  }

  // A text that depends only on the expression's structure and the slots' order, not on GiNaC's
  // term order or the signs it gives sums that are factors. Memoised: product() and leads_negative()
  // ask for the keys of the same subexpressions again.
  std::string key(const GiNaC::ex& e) const {
    const auto known = keys_.find(e);
    if (known != keys_.end()) return known->second;
    std::string k = compute_key(e);
    keys_.emplace(e, k);
    return k;
  }

  std::string compute_key(const GiNaC::ex& e) const {
    using namespace GiNaC;
    if (is_a<numeric>(e)) return number_key(ex_to<numeric>(e));
    if (is_a<symbol>(e)) {
      for (size_t i = 0; i < symbols.size(); ++i)
        if (symbols[i].is_equal(ex_to<symbol>(e))) return "s" + std::to_string(i);
      return "s?";
    }
    if (is_a<add>(e)) return sum_key(e, false);
    if (is_a<mul>(e) || is_a<power>(e)) {
      const Product p = product(e);
      if (p.factors.size() == 1 && p.coefficient.is_equal(1)) return factor_key(p.factors.front());
      std::vector<std::string> parts;
      for (const Factor& f : p.factors) parts.push_back(factor_key(f));
      parts.push_back(number_key(p.coefficient));
      return join("*", parts);
    }
    std::vector<std::string> parts;
    for (size_t i = 0; i < e.nops(); ++i) parts.push_back(key(e.op(i)));
    return join(is_a<function>(e) ? ex_to<function>(e).get_name() : "?", parts);
  }

  [[noreturn]] void fail(const std::string& m) const { throw Error(loc_, m); }
  SourceLoc loc_;
  mutable std::map<GiNaC::ex, std::string, GiNaC::ex_is_less> keys_;
};

}  // namespace

CompiledProblemExpr compile_problem_expr(const Network& net, const GiNaC::ex& e, const ProblemRefs& refs,
                                         const std::string& text, const SourceLoc& loc) {
  CompiledProblemExpr c;
  c.text = text;
  Compiler comp(loc);
  for (const auto& [sym, ref] : refs)
    if (e.has(sym)) {
      comp.symbols.push_back(sym);
      c.refs.push_back(ref);
    }
  for (const Param& p : net.params)
    if (e.has(p.symbol)) {
      comp.symbols.push_back(p.symbol);
      c.refs.push_back(ProblemRef{ProblemRef::Param, p.name, p.loc, {}});
    }
  comp.emit(e, c.value);
  for (const auto& s : comp.symbols) {
    c.d.emplace_back();
    comp.emit(e.diff(s), c.d.back());
  }
  return c;
}

ObjectiveStatement parse_objective_option(const Network& net, const std::string& text, const std::string& origin) {
  return objective(net, text, {origin, 1, 1}, param_table(net), false);
}

ConstraintStatement parse_constraint_option(const Network& net, const std::string& text, const std::string& origin) {
  return constraint(net, text, {origin, 1, 1}, param_table(net));
}

namespace detail {

void parse_problem_statement(Network& net, const std::string& keyword, const std::string& text, int line, int column,
                             const std::map<std::string, GiNaC::symbol>& params) {
  const SourceLoc at{net.file, line, column};
  if (keyword == "objective") {
    ObjectiveStatement o = objective(net, text, at, params, true);
    for (const auto& other : net.objectives)
      if (other.name == o.name)
        throw Error(
            at, "duplicate objective '" + o.name + "' (first defined at line " + std::to_string(other.loc.line) + ")");
    net.objectives.push_back(std::move(o));
  } else {
    net.constraints.push_back(constraint(net, text, at, params));
  }
}

}  // namespace detail

}  // namespace isd::synth
