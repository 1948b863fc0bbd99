// isd/realise/structures.h — the candidates of a structure search: series–parallel one-ports of
// springs, dampers and inerters within a budget of parts, their readable form, admittance and
// network file, and the removal of structures whose admittance families coincide
// (docs/search.md).
#pragma once

#include <ginac/ginac.h>

#include <cstdint>
#include <string>
#include <vector>

namespace isd::realise {

/// A series–parallel one-port. Leaves are elements; a Series or Parallel node has two or more parts,
/// none of its own kind (nested series are one series), in canonical order — so two structures are
/// the same network up to reordering exactly when they compare equal.
struct Structure {
  enum class Kind { Spring, Damper, Inerter, Series, Parallel };
  Kind kind = Kind::Spring;
  std::vector<Structure> parts;

  int elements() const;        ///< number of leaves
  int count(Kind leaf) const;  ///< number of leaves of one kind
  bool operator==(const Structure& o) const;
  bool operator<(const Structure& o) const;  ///< the canonical order (fewer elements first)
};

/// At most `max_elements` elements, and at most the given number of each kind (−1: no limit).
struct Budget {
  int max_elements = 3;
  int springs = -1, dampers = -1, inerters = -1;
};

/// Every series–parallel structure within the budget (at least one element), each once, in the
/// canonical order.
std::vector<Structure> series_parallel_structures(const Budget& budget);

/// The readable form: `k`, `c`, `b` for the elements, `∥` parallel, `—` series, parentheses where a
/// part is itself a composition: `k ∥ (c — b)`.
std::string structure_text(const Structure& s);

/// The structure's elements in depth-first order, named by kind and number (k1, k2, c1, b1, …).
struct StructureElement {
  Structure::Kind kind;
  std::string name;
};
std::vector<StructureElement> structure_elements(const Structure& s);

/// Y(s) = F/v with one symbol per element (named as structure_elements(), same order, returned in
/// `symbols` when given): spring k/s, damper c, inerter b·s; in normal form.
GiNaC::ex structure_admittance(const Structure& s, const GiNaC::symbol& laplace,
                               std::vector<GiNaC::symbol>* symbols = nullptr);

/// The structure as a one-port network file (`port a b`, internal nodes n1, n2, …), one parameter
/// per element with the given values (structure_elements() order) and bounds [lo, hi] per kind
/// (index: Spring, Damper, Inerter).
struct KindBounds {
  double lo[3] = {0, 0, 0};
  double hi[3] = {0, 0, 0};
  bool given = false;  ///< false: parameters without bounds
};
std::string structure_network_text(const Structure& s, const std::string& name, const std::vector<double>& values,
                                   const KindBounds& bounds = {});

/// The structures with distinct admittance families { Y(s; p) : every element value p > 0 }, each
/// kept once: of structures with the same family the first in `candidates`' order (pass them in the
/// canonical order to keep the simplest). `merged_into[i]` is the index in `candidates` of the
/// structure that i was merged into (i itself when kept). The test is numerical (docs/search.md):
/// equal degree and coefficient support, then each family's seeded sample points fitted exactly by
/// the other's parameters.
struct Distinct {
  std::vector<Structure> kept;
  std::vector<size_t> merged_into;
};
Distinct distinct_by_admittance(const std::vector<Structure>& candidates, std::uint64_t seed = 1);

}  // namespace isd::realise
