// isd/app/realisation.h — the realisation of `isd synthesize` (exact methods, and the structure search
// for admittances of degree ≤ 3) and its JSON, shared with `isd optimize --class` (its `realisation`).
#pragma once

#include "isd/search/realise.h"
#include "isd/synth/synthesis.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace isd::cli {

struct Searched {
  synth::Realisation r;
  std::optional<search::StructureRealisation> structure;  ///< when the search's result was chosen
};

/// Realises Y by method m; for auto and series-parallel and degree ≤ 3 the structure search runs too
/// and wins when it needs fewer elements. Throws as synth::synthesize.
Searched realise(const GiNaC::ex& y, const GiNaC::symbol& s, synth::SynthesisMethod m, int max_elements);

/// The JSON of `isd synthesize --json` for a realisation of Y (`ytext`) whose file text is `text`.
nlohmann::ordered_json realisation_json(const Searched& found, const std::string& ytext, const std::string& text);

}  // namespace isd::cli
