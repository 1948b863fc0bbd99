// parse_admittance(): `--admittance EXPR` through the expression reader (isd/synth/parse_admittance.h).
#include "isd/synth/parse_admittance.h"

#include "expression.h"
#include "isd/synth/network.h"

#include <map>

namespace isd::synth {

GiNaC::ex parse_admittance(const std::string& text, const std::vector<std::pair<std::string, std::string>>& sets,
                           const GiNaC::symbol& s) {
  std::map<std::string, GiNaC::symbol> names{{"s", s}};
  GiNaC::exmap values;
  for (const auto& [name, value] : sets) {
    if (name == "s") throw Error({"--set", 0, 0}, "'s' is the Laplace variable of --admittance, not a parameter");
    detail::ExprEnv env;
    env.context = detail::ExprContext::Number;
    env.file = "--set " + name;
    env.line = 1;
    env.column = 1;
    const GiNaC::ex v = detail::parse_expression(value, env);
    GiNaC::symbol p(name);
    names.emplace(name, p);
    values[p] = v;
  }
  detail::ExprEnv env;
  env.context = detail::ExprContext::Coefficient;
  env.file = "--admittance";
  env.line = 1;
  env.column = 1;
  env.params = &names;
  try {
    return detail::parse_expression(text, env).subs(values);
  } catch (const Error& e) {
    if (e.message().rfind("unknown parameter", 0) == 0)
      throw Error(e.loc(), e.message() + " (--admittance may use s and the names given values with --set)");
    throw;
  }
}

}  // namespace isd::synth
