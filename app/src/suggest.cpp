// "Did you mean …?" for a mistyped subcommand or option: the nearest name by edit distance.
#include "isd/app/common.h"

#include <algorithm>
#include <string>
#include <vector>

namespace isd::cli {

namespace {

// Optimal string alignment distance: insertions, deletions, substitutions and adjacent swaps
// ("rsm" → "rms" is one edit), the typos people make.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// The closest candidate within a third of the word's length (at least 1, at most 3 edits), or "".
std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::min<size_t>(3, std::max<size_t>(1, word.size() / 3)) + 1;
  for (const auto& c : candidates) {
    const size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::vector<std::string> long_options(const CLI::App& app) {
  std::vector<std::string> out{"--help"};
  for (const CLI::Option* o : app.get_options())
    for (const auto& n : o->get_lnames()) out.push_back("--" + n);
  return out;
}

}  // namespace

std::string did_you_mean(const CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> names;
  const CLI::App* sub = nullptr;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) {
    names.push_back(s->get_name());
    if (argc > 1 && s->get_name() == argv[1]) sub = s;
  }
  if (argc > 1 && sub == nullptr && argv[1][0] != '-') {
    const std::string n = nearest(argv[1], names);
    if (!n.empty()) return "unknown subcommand '" + std::string(argv[1]) + "': did you mean '" + n + "'?";
    std::string all;
    for (const auto& name : names) all += (all.empty() ? "" : ", ") + name;
    return "unknown subcommand '" + std::string(argv[1]) + "' (the subcommands: " + all + ")";
  }
  if (sub == nullptr) return "";
  const std::vector<std::string> options = long_options(*sub);
  for (int i = 2; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0) continue;
    word = word.substr(0, word.find('='));
    if (std::find(options.begin(), options.end(), word) != options.end()) continue;
    const std::string n = nearest(word, options);
    return "unknown option '" + word + "' of 'isd " + sub->get_name() + "'" +
           (n.empty() ? "" : ": did you mean '" + n + "'?");
  }
  return "";
}

}  // namespace isd::cli
