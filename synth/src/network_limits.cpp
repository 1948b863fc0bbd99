// synth/src/network_limits.cpp — the composition's plan: every file a network reaches through `use`,
// counted before anything is parsed or flattened (network_limits.h, docs/network-format.md "Limits").
//
// A few hundred bytes can ask for an exponential network (fifteen files each using the next twice
// flatten to 2¹⁴ copies of the last), so the counts are taken over the graph of files, each file read
// and scanned once, with saturating sums; the flattening itself happens only when they are within
// the limits.
#include "network_limits.h"

#include "compose_internal.h"
#include "isd/synth/compose.h"
#include "isd/synth/network.h"

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

namespace isd::synth::detail {
namespace {

constexpr std::size_t kSaturated = std::numeric_limits<std::size_t>::max();

std::size_t add(std::size_t a, std::size_t b) { return a > kSaturated - b ? kSaturated : a + b; }

std::string count_text(std::size_t n) {
  return n == kSaturated ? "more than " + std::to_string(kSaturated) : std::to_string(n);
}

std::size_t from_env(const char* name, std::size_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v, &end, 10);
  if (*v == '-' || end == v || *end != '\0' || errno != 0 || n == 0)
    throw Error(SourceLoc{name, 0, 0},
                std::string("the limit ") + name + "='" + v + "' is not a positive whole number");
  return static_cast<std::size_t>(n);
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// One statement that adds to a flattened count: an element of the file itself, or a `use`.
struct Item {
  int line = 0, column = 0;
  bool element = false;  ///< else a parameter (own) or a use (child >= 0)
  int child = -1;        ///< the used file's index
};

struct FileScan {
  std::string path, canonical;
  std::vector<Item> items;  ///< in file order
  // Flattened totals (valid once done).
  std::size_t elements = 0, params = 0, parts = 0;
  bool done = false;
};

/// The words of one line up to a comment, with their columns.
std::vector<std::pair<std::string, int>> words(const std::string& text, std::size_t begin, std::size_t end) {
  std::vector<std::pair<std::string, int>> out;
  std::size_t i = begin;
  while (i < end && out.size() < 3) {
    while (i < end && is_blank(text[i])) ++i;
    if (i >= end || text[i] == '#') break;
    const std::size_t start = i;
    while (i < end && !is_blank(text[i]) && text[i] != '#') ++i;
    out.emplace_back(text.substr(start, i - start), static_cast<int>(start - begin) + 1);
  }
  return out;
}

class Planner {
 public:
  explicit Planner(const Limits& limits) : limits_(limits) {}

  std::map<std::string, std::string> run(const std::string& text, const std::string& file) {
    files_.push_back(FileScan{file, canonical_path(file), {}, 0, 0, 0, false});
    index_[files_[0].canonical] = 0;
    scan(0, text);
    // Depth-first over the graph of files with an explicit stack: (file, next item to look at).
    std::vector<std::pair<int, std::size_t>> stack{{0, 0}};
    std::vector<bool> on_stack(1, true);
    while (!stack.empty()) {
      const int fi = stack.back().first;
      std::size_t& next = stack.back().second;
      if (next == files_[static_cast<std::size_t>(fi)].items.size()) {
        total(fi);
        on_stack[static_cast<std::size_t>(fi)] = false;
        stack.pop_back();
        continue;
      }
      const Item item = files_[static_cast<std::size_t>(fi)].items[next++];
      if (item.child < 0) continue;
      const std::size_t c = static_cast<std::size_t>(item.child);
      on_stack.resize(files_.size(), false);
      if (files_[c].done || on_stack[c]) continue;  // counted already, or a cycle (the reader reports it)
      if (stack.size() >= limits_.use_depth) {
        std::string chain;
        for (std::size_t k = 0; k < stack.size(); ++k) {
          if (k == 2 && stack.size() > 5) {
            chain += "... -> ";
            k = stack.size() - 3;
            continue;
          }
          chain += files_[static_cast<std::size_t>(stack[k].first)].path + " -> ";
        }
        throw Error(SourceLoc{files_[static_cast<std::size_t>(fi)].path, item.line, item.column},
                    "'use' nested more than " + std::to_string(limits_.use_depth) + " files deep (" + chain +
                        files_[c].path + " ...); set ISD_MAX_USE_DEPTH to allow deeper nesting");
      }
      on_stack[c] = true;
      stack.emplace_back(static_cast<int>(c), 0);
      scan(c, texts_.at(files_[c].canonical));
    }
    check(0);
    return std::move(texts_);
  }

 private:
  // Reads the statements of file `fi`; each `use` FILE that resolves to a readable file becomes a
  // child (scanned when first met).
  void scan(std::size_t fi, const std::string& text) {
    const std::string dir = std::filesystem::path(files_[fi].path).parent_path().string();
    std::size_t pos = 0;
    int line = 0;
    while (pos <= text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      ++line;
      const auto w = words(text, pos, end);
      if (!w.empty()) {
        if (++statements_ > limits_.statements)
          throw Error(SourceLoc{files_[fi].path, line, w[0].second},
                      "more than " + std::to_string(limits_.statements) +
                          " statements (in this file and the parts it uses); set ISD_MAX_STATEMENTS to allow more");
        const std::string& kw = w[0].first;
        if (kw == "mass" || kw == "spring" || kw == "damper" || kw == "inerter" || kw == "admittance" ||
            kw == "lever" || kw == "body") {
          files_[fi].items.push_back(Item{line, w[0].second, true, -1});
        } else if (kw == "param") {
          files_[fi].items.push_back(Item{line, w[0].second, false, -1});
        } else if (kw == "use" && w.size() == 3) {
          if (const std::optional<std::size_t> c = child(w[2].first, dir))
            files_[fi].items.push_back(Item{line, w[2].second, false, static_cast<int>(*c)});
        }
      }
      if (end == text.size()) break;
      pos = end + 1;
    }
  }

  std::optional<std::size_t> child(const std::string& spec, const std::string& dir) {
    const std::string path = resolve_part(spec, dir);
    if (path.empty()) return std::nullopt;
    const std::string canonical = canonical_path(path);
    if (const auto it = index_.find(canonical); it != index_.end()) return it->second;
    std::string text;
    try {
      text = read_network_file(path);
    } catch (const Error&) {
      return std::nullopt;  // the reader says why
    }
    static const std::string kBom = "\xEF\xBB\xBF";
    if (text.compare(0, kBom.size(), kBom) == 0) text.erase(0, kBom.size());
    const std::size_t c = files_.size();
    files_.push_back(FileScan{path, canonical, {}, 0, 0, 0, false});
    index_[canonical] = c;
    texts_[canonical] = std::move(text);  // scanned when the walk reaches it: no recursion here
    return c;
  }

  void total(int fi) {
    FileScan& f = files_[static_cast<std::size_t>(fi)];
    for (const Item& it : f.items) {
      if (it.child < 0) {
        (it.element ? f.elements : f.params) += 1;
        continue;
      }
      const FileScan& c = files_[static_cast<std::size_t>(it.child)];
      if (!c.done) continue;  // a cycle
      f.elements = add(f.elements, c.elements);
      f.params = add(f.params, c.params);
      f.parts = add(f.parts, add(c.parts, 1));
    }
    f.done = true;
  }

  // Refuses the main file when a flattened count is over its limit, at the statement where the
  // running count passes it.
  void check(std::size_t fi) const {
    const FileScan& f = files_[fi];
    struct Count {
      const char* what;
      const char* env;
      std::size_t total, limit;
      std::size_t FileScan::*member;
    };
    const Count counts[] = {{"elements", "ISD_MAX_ELEMENTS", f.elements, limits_.elements, &FileScan::elements},
                            {"parameters", "ISD_MAX_PARAMS", f.params, limits_.params, &FileScan::params},
                            {"parts", "ISD_MAX_PARTS", f.parts, limits_.parts, &FileScan::parts}};
    for (const Count& c : counts) {
      if (c.total <= c.limit) continue;
      std::size_t running = 0;
      for (const Item& it : f.items) {
        const bool own = it.child < 0 && (c.member == &FileScan::elements ? it.element : !it.element);
        if (it.child < 0 && !own) continue;
        if (it.child < 0 || c.member != &FileScan::parts) {
          running = add(running, it.child < 0 ? 1 : files_[static_cast<std::size_t>(it.child)].*c.member);
        } else {
          running = add(running, add(files_[static_cast<std::size_t>(it.child)].parts, 1));
        }
        if (running <= c.limit) continue;
        throw Error(SourceLoc{f.path, it.line, it.column},
                    "the network would have " + count_text(c.total) + " " + c.what +
                        (f.parts > 0 ? " once every 'use' is flattened (a part counts each time it is used)" : "") +
                        ", more than the limit of " + std::to_string(c.limit) + "; set " + c.env + " to allow more");
      }
    }
  }

  const Limits& limits_;
  std::vector<FileScan> files_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, std::string> texts_;
  std::size_t statements_ = 0;
};

}  // namespace

Limits limits() {
  Limits l;
  l.use_depth = from_env("ISD_MAX_USE_DEPTH", l.use_depth);
  l.statements = from_env("ISD_MAX_STATEMENTS", l.statements);
  l.elements = from_env("ISD_MAX_ELEMENTS", l.elements);
  l.parts = from_env("ISD_MAX_PARTS", l.parts);
  l.params = from_env("ISD_MAX_PARAMS", l.params);
  l.states = from_env("ISD_MAX_STATES", l.states);
  return l;
}

std::map<std::string, std::string> plan_composition(const std::string& text, const std::string& file,
                                                    const Limits& limits) {
  return Planner(limits).run(text, file);
}

}  // namespace isd::synth::detail
