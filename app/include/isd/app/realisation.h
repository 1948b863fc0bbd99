// isd/app/realisation.h — the JSON of a realisation (realise::synthesize()'s result) as `isd synthesize
// --json` prints it, shared with `isd optimize --class` (its `realisation`).
#pragma once

#include "isd/realise/synthesis.h"

#include <nlohmann/json.hpp>

#include <string>

namespace isd::cli {

/// The JSON of `isd synthesize --json` for a realisation of Y (`ytext`) whose file text is `text`.
nlohmann::ordered_json realisation_json(const realise::Realisation& r, const std::string& ytext,
                                        const std::string& text);

}  // namespace isd::cli
