// synthesize(): the one entry point of realisation and the policy of `auto` (isd/realise/synthesis.h).
// The closed-form methods run first (synthesis.cpp); for auto and series-parallel on an admittance of
// degree up to 3 the structure search (series_parallel.cpp) runs too, but only for structures with
// fewer elements than the closed-form result (so a closed form wins a tie), and its result says when
// the values are floating. `isd synthesize` and Python's isd.synthesize print what this returns.
#include "isd/realise/series_parallel.h"
#include "isd/realise/synthesis.h"
#include "synthesis_internal.h"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>

namespace isd::realise {

Realisation synthesize(const GiNaC::ex& y, const GiNaC::symbol& s, SynthesisMethod m, const SynthesisOptions& options) {
  if (options.max_elements < 0 || options.max_elements > 6)
    throw std::invalid_argument("the structure search's budget must be between 1 and 6 elements (0: no search), not " +
                                std::to_string(options.max_elements));
  const bool searchable = m == SynthesisMethod::Auto || m == SynthesisMethod::SeriesParallel;
  const GiNaC::ex nd = y.normal().numer_denom();
  const int degree = std::max(nd.op(0).degree(s), nd.op(1).degree(s));
  if (!searchable || degree > 3 || options.max_elements == 0) return detail::synthesize_closed_form(y, s, m);
  std::optional<Realisation> closed;
  std::string refused;
  try {
    closed = detail::synthesize_closed_form(y, s, m);
  } catch (const MethodDoesNotApply& e) {
    refused = e.what();
  }
  RealiseOptions o;
  o.budget.max_elements = options.max_elements;
  if (closed) o.budget.max_elements = std::min(options.max_elements, static_cast<int>(closed->elements.size()) - 1);
  if (o.budget.max_elements < 1) return *closed;
  const RealiseResult found = realise_by_structure(y, s, o);
  if (!found.found) {
    if (!closed)
      throw MethodDoesNotApply(refused + "; " + found.summary + " (a larger --max-elements searches more structures)");
    closed->why += "; structure search: " + found.summary + " with fewer elements than this";
    return *closed;
  }
  Realisation out = found.found->realisation;
  const std::string label = m == SynthesisMethod::Auto ? "auto chose series-parallel by " : "";
  out.why = label + found.summary +
            (closed ? "; fewer elements than " + closed->method + "'s " + std::to_string(closed->elements.size()) +
                          " (" + closed->why + ")"
                    : "; the exact methods did not apply (" + refused + ")");
  return out;
}

}  // namespace isd::realise
