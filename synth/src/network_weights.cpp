// synth/src/network_weights.cpp — `output NAME = EXPR weight = W` (docs/weightings.md): the weight W
// read in the file's second pass, a named weighting (isd/synth/weightings.h) or a rational
// expression in s checked like an input's shaping filter (rational_filter(), network_inputs.cpp).
#include "isd/synth/weightings.h"

#include "isd/support/nearest.h"
#include "network_reader.h"

#include <string>
#include <vector>

namespace isd::synth::detail {

void FileReader::weight(Output& o, const PendingExpr& pe) {
  o.weight_text = pe.text.text;
  o.weight_loc = SourceLoc{net_.file, pe.line, pe.text.column};
  const std::string& text = pe.text.text;
  // A bare name that is neither s nor a parameter names a weighting.
  if (valid_name(text) && text != "s" && !param_table_.count(text)) {
    if (const Weighting* w = find_weighting(text)) {
      o.weight = weighting_sections(*w, net_.s);
      return;
    }
    fail(pe.line, pe.text.column,
         "unknown weighting '" + text + "' (expected one of Wk Wd Wb Wc We Wf Wj Wm, or a rational expression in s)" +
             support::suggestion(text, weighting_names()));
  }
  ExprEnv env = plain_env(pe, param_table_);
  env.rational_what = "a weight";
  const GiNaC::ex w = parse_expression(text, env);
  std::vector<double> num, den;
  rational_filter(w, net_.s, defaults_, o.weight_loc, "the weight of output '" + o.name + "'",
                  "the weighted output would need derivatives of EXPR; a weight must be proper",
                  "a weighting filter must be stable", num, den);
  o.weight = {w};
}

}  // namespace isd::synth::detail
