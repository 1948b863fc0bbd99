// isd/app/class_optimize.h — `isd optimize NET --slot NAME --class biquadratic|bicubic`: the slot
// becomes an admittance element of the class, its coefficients are optimised subject to
// positive-realness (search/admittance_class.h) and the optimum is realised as `isd synthesize` does.
#pragma once

#include "isd/app/common.h"
#include "isd/app/problem.h"

#include "isd/search/admittance_class.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace isd::cli {

struct ClassRequest {
  CommonOptions common;
  ProblemOptions problem;
  std::string slot, cls;
  unsigned seed = 1, threads = 0;
  std::optional<unsigned> population, generations;
};

struct ClassOutcome {
  search::ClassResult r;
  nlohmann::ordered_json realisation;  ///< as `isd synthesize --json`
  std::string realisation_error;       ///< why the optimum could not be realised (then realisation is null)
};

/// Runs the class optimisation and the realisation. Throws UsageError for bad options.
ClassOutcome optimize_class_cli(const ClassRequest& request);

/// Adds `class`, `face`, `coefficients`, `admittance`, `admittance_note` and `realisation` to the
/// optimize JSON of the result.
void add_class_json(const ClassOutcome& c, nlohmann::ordered_json& j);

/// The text lines after the optimize result: the face, Y and the realisation.
void print_class_text(const ClassOutcome& c);

/// --set NAME=VALUE on a parsed network's parameter values (cmd_enumerate.cpp).
void apply_host_sets(synth::Network& net, const std::vector<std::string>& sets);

}  // namespace isd::cli
