// Series–parallel structures: generation, text, admittance, network file (isd/realise/structures.h).
#include "isd/realise/structures.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace isd::realise {
namespace {

using Kind = Structure::Kind;

bool is_leaf(Kind k) { return k == Kind::Spring || k == Kind::Damper || k == Kind::Inerter; }

/// a ∘ b for ∘ = series or parallel, flattened (a series of a series is one series) and sorted.
Structure combine(Kind kind, const Structure& a, const Structure& b) {
  Structure out;
  out.kind = kind;
  for (const Structure* part : {&a, &b}) {
    if (part->kind == kind)
      out.parts.insert(out.parts.end(), part->parts.begin(), part->parts.end());
    else
      out.parts.push_back(*part);
  }
  std::sort(out.parts.begin(), out.parts.end());
  return out;
}

bool within(const Structure& s, const Budget& b) {
  auto ok = [](int have, int limit) { return limit < 0 || have <= limit; };
  return s.elements() <= b.max_elements && ok(s.count(Kind::Spring), b.springs) &&
         ok(s.count(Kind::Damper), b.dampers) && ok(s.count(Kind::Inerter), b.inerters);
}

const char* leaf_letter(Kind k) { return k == Kind::Spring ? "k" : k == Kind::Damper ? "c" : "b"; }

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

int Structure::elements() const {
  if (is_leaf(kind)) return 1;
  int n = 0;
  for (const Structure& p : parts) n += p.elements();
  return n;
}

int Structure::count(Kind leaf) const {
  if (is_leaf(kind)) return kind == leaf ? 1 : 0;
  int n = 0;
  for (const Structure& p : parts) n += p.count(leaf);
  return n;
}

bool Structure::operator==(const Structure& o) const { return kind == o.kind && parts == o.parts; }

bool Structure::operator<(const Structure& o) const {
  const int a = elements(), b = o.elements();
  if (a != b) return a < b;
  if (kind != o.kind) return kind < o.kind;
  return parts < o.parts;  // lexicographic, by this same order
}

std::vector<Structure> series_parallel_structures(const Budget& budget) {
  if (budget.max_elements < 1) throw std::invalid_argument("a structure needs at least one element");
  // by_size[n]: every structure of n elements within the budget. Every series–parallel structure of
  // n ≥ 2 elements is a ∘ b of two smaller ones (split off one part of its top composition), so the
  // pairs of smaller sizes generate them all; flattening and sorting make each come out once.
  std::vector<std::set<Structure>> by_size(static_cast<size_t>(budget.max_elements) + 1);
  for (Kind k : {Kind::Spring, Kind::Damper, Kind::Inerter}) {
    Structure leaf;
    leaf.kind = k;
    if (within(leaf, budget)) by_size[1].insert(leaf);
  }
  for (int n = 2; n <= budget.max_elements; ++n)
    for (int i = 1; i <= n / 2; ++i)
      for (const Structure& a : by_size[static_cast<size_t>(i)])
        for (const Structure& b : by_size[static_cast<size_t>(n - i)])
          for (Kind kind : {Kind::Series, Kind::Parallel}) {
            Structure s = combine(kind, a, b);
            if (within(s, budget)) by_size[static_cast<size_t>(n)].insert(std::move(s));
          }
  std::vector<Structure> out;
  for (const auto& level : by_size) out.insert(out.end(), level.begin(), level.end());
  return out;
}

std::string structure_text(const Structure& s) {
  if (is_leaf(s.kind)) return leaf_letter(s.kind);
  std::string out;
  for (const Structure& p : s.parts) {
    if (!out.empty()) out += s.kind == Kind::Series ? " — " : " ∥ ";
    out += is_leaf(p.kind) ? structure_text(p) : "(" + structure_text(p) + ")";
  }
  return out;
}

std::vector<StructureElement> structure_elements(const Structure& s) {
  std::vector<StructureElement> out;
  int counts[3] = {0, 0, 0};
  std::function<void(const Structure&)> walk = [&](const Structure& t) {
    if (!is_leaf(t.kind)) {
      for (const Structure& p : t.parts) walk(p);
      return;
    }
    const int k = static_cast<int>(t.kind);
    out.push_back({t.kind, leaf_letter(t.kind) + std::to_string(++counts[k])});
  };
  walk(s);
  return out;
}

GiNaC::ex structure_admittance(const Structure& s, const GiNaC::symbol& laplace, std::vector<GiNaC::symbol>* symbols) {
  const std::vector<StructureElement> elements = structure_elements(s);
  std::vector<GiNaC::symbol> syms;
  for (const StructureElement& e : elements) syms.emplace_back(e.name);
  size_t next = 0;
  std::function<GiNaC::ex(const Structure&)> y = [&](const Structure& t) -> GiNaC::ex {
    switch (t.kind) {
      case Kind::Spring:
        return syms[next++] / laplace;
      case Kind::Damper:
        return syms[next++];
      case Kind::Inerter:
        return syms[next++] * laplace;
      case Kind::Parallel: {
        GiNaC::ex sum = 0;
        for (const Structure& p : t.parts) sum += y(p);
        return sum;
      }
      case Kind::Series: {
        GiNaC::ex compliance = 0;  // series elements carry one force: their 1/Y add
        for (const Structure& p : t.parts) compliance += 1 / y(p);
        return 1 / compliance;
      }
    }
    return 0;
  };
  const GiNaC::ex out = y(s).normal();
  if (symbols) *symbols = syms;
  return out;
}

std::string structure_network_text(const Structure& s, const std::string& name, const std::vector<double>& values,
                                   const KindBounds& bounds) {
  const std::vector<StructureElement> elements = structure_elements(s);
  if (values.size() != elements.size())
    throw std::invalid_argument("structure_network_text: " + std::to_string(elements.size()) + " values needed, " +
                                std::to_string(values.size()) + " given");
  std::ostringstream out;
  out << "# " << structure_text(s) << "\n";
  out << "network " << name << "\n";
  for (size_t i = 0; i < elements.size(); ++i) {
    out << "param " << elements[i].name << " = " << number_text(values[i]);
    if (bounds.given) {
      const int k = static_cast<int>(elements[i].kind);
      out << " [" << number_text(bounds.lo[k]) << ", " << number_text(bounds.hi[k]) << "]";
    }
    out << "\n";
  }
  out << "port a b\n";
  size_t next = 0;
  int nodes = 0;
  std::function<void(const Structure&, const std::string&, const std::string&)> place =
      [&](const Structure& t, const std::string& a, const std::string& b) {
        switch (t.kind) {
          case Kind::Spring:
          case Kind::Damper:
          case Kind::Inerter: {
            const std::string& e = elements[next++].name;
            const char* kw = t.kind == Kind::Spring ? "spring" : t.kind == Kind::Damper ? "damper" : "inerter";
            const char* coef = t.kind == Kind::Spring ? "k" : t.kind == Kind::Damper ? "c" : "b";
            out << kw << " " << e << " " << a << " " << b << " " << coef << " = " << e << "\n";
            return;
          }
          case Kind::Parallel:
            for (const Structure& p : t.parts) place(p, a, b);
            return;
          case Kind::Series: {
            std::string from = a;
            for (size_t i = 0; i < t.parts.size(); ++i) {
              const std::string to = i + 1 == t.parts.size() ? b : "n" + std::to_string(++nodes);
              place(t.parts[i], from, to);
              from = to;
            }
            return;
          }
        }
      };
  place(s, "a", "b");
  return out.str();
}

}  // namespace isd::realise
