// isd/realise/series_parallel.h — realisation by structure: the simplest series–parallel network of
// springs, dampers and inerters (no lever) whose admittance is a given Y(s), found by enumerating
// the structures within a budget and solving for their element values (docs/synthesis.md,
// "Realisation by structure search").
//
// Structures are tried in the canonical order (fewest elements first). A structure is a candidate
// when its admittance in lowest terms has Y's degrees and coefficient support (decided exactly at
// generic element values). Its element values p > 0 are then fitted (Ceres, in log p, seeded starts) to Y's
// coefficients normalised by the denominator's leading one. A fit whose values are rationals that reproduce Y
// symbolically is exact; otherwise the values are floating and the realisation is accepted only
// when every normalised coefficient is reproduced to the relative tolerance and the one check of a
// realisation (check_realisation(), isd/realise/synthesis.h) agrees to 100 times that tolerance.
// synthesize() (auto, series-parallel) calls this search; call it directly for its counts.
#pragma once

#include "isd/realise/structures.h"
#include "isd/realise/synthesis.h"

#include <ginac/ginac.h>

#include <cstdint>
#include <optional>
#include <string>

namespace isd::realise {

struct RealiseOptions {
  Budget budget{6, -1, -1, -1};  ///< at most 6 elements of any kind
  std::uint64_t seed = 1;
  int starts = 12;          ///< seeded Ceres starts per candidate structure
  double tolerance = 1e-9;  ///< accepted relative error of each normalised coefficient (floating values)
};

struct StructureRealisation {
  Structure structure;
  realise::Realisation realisation;  ///< method "series-parallel"; elements named as structure_elements()
  bool exact = false;                ///< rational values, checked symbolically; else floating
  double max_relative_error = 0;     ///< of the normalised coefficients (0 when exact)
};

struct RealiseResult {
  std::optional<StructureRealisation> found;
  size_t structures = 0;  ///< structures within the budget
  size_t candidates = 0;  ///< with Y's degrees, support and enough elements
  /// "no series-parallel structure of at most N elements realises Y (S structures, C with Y's
  /// degrees and coefficient support, fitted)", or what was found and why it was chosen.
  std::string summary;
};

/// Searches the budget's structures for a realisation of Y (rational in s with rational
/// coefficients, positive real — not checked here). Among the structures with the fewest elements
/// that realise Y, an exact one is preferred. Throws std::invalid_argument when Y is not a rational
/// function of s with numeric coefficients.
RealiseResult realise_by_structure(const GiNaC::ex& y, const GiNaC::symbol& s, const RealiseOptions& options = {});

}  // namespace isd::realise
