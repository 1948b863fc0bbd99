// `isd cache list` and `isd cache clean`: what the model cache holds, and removing what isd wrote
// there (isd/codegen/cache_admin.h; docs/codegen.md "Run-time compilation and the cache").
#include "isd/app/commands.h"
#include "isd/app/common.h"

#include "isd/codegen/cache_admin.h"

#include <iomanip>
#include <iostream>
#include <memory>

namespace isd::cli {
namespace {

using nlohmann::ordered_json;

std::string size_text(std::uintmax_t b) {
  if (b >= (1u << 20)) return fmt(static_cast<double>(b) / (1u << 20), 3) + " MiB";
  if (b >= (1u << 10)) return fmt(static_cast<double>(b) / (1u << 10), 3) + " KiB";
  return std::to_string(b) + " B";
}

ordered_json listing_json(const codegen::CacheListing& l) {
  ordered_json j;
  j["directory"] = l.dir;
  j["exists"] = l.exists;
  j["private"] = l.not_private.empty();
  if (!l.not_private.empty()) j["not_private"] = l.not_private;
  ordered_json entries = ordered_json::array();
  std::uintmax_t total = 0;
  for (const auto& e : l.entries) {
    entries.push_back({{"file", e.file},
                       {"kind", e.kind},
                       {"network", e.network},
                       {"bytes", e.bytes},
                       {"age_days", number(e.age_days)}});
    total += e.bytes;
  }
  j["entries"] = entries;
  j["bytes"] = total;
  j["foreign"] = l.foreign;
  return j;
}

struct CacheArgs {
  bool json = false;
  double older_than_days = 0;
};

int run_list(const CacheArgs& a) {
  const codegen::CacheListing l = codegen::list_cache();
  if (a.json) {
    print_json(listing_json(l));
    return kOk;
  }
  std::ostream& o = std::cout;
  o << "model cache " << l.dir;
  if (!l.exists) {
    o << ": does not exist yet (made at the first run-time compile)\n";
    return kOk;
  }
  if (!l.not_private.empty()) {
    o << ": not private (" << l.not_private << "); isd neither reads nor writes it\n";
    return kOk;
  }
  std::uintmax_t total = 0;
  for (const auto& e : l.entries) total += e.bytes;
  o << ": " << l.entries.size() << " entries, " << size_text(total) << "\n";
  if (!l.entries.empty()) {
    o << std::left << std::setw(16) << "kind" << std::setw(12) << "size" << std::setw(10) << "age_days"
      << "file\n";
    for (const auto& e : l.entries)
      o << std::setw(16) << e.kind << std::setw(12) << size_text(e.bytes) << std::setw(10) << fmt(e.age_days, 3)
        << e.file << '\n';
  }
  for (const auto& f : l.foreign) o << "not isd's (left alone): " << f << '\n';
  return kOk;
}

int run_clean(const CacheArgs& a) {
  if (!(a.older_than_days >= 0)) throw UsageError("--older-than must be a non-negative number of days");
  codegen::CacheCleaning c;
  try {
    c = codegen::clean_cache({}, a.older_than_days);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  if (a.json) {
    ordered_json j;
    j["directory"] = c.before.dir;
    j["removed"] = c.removed;
    j["bytes"] = c.bytes;
    j["failed"] = c.failed;
    j["foreign"] = c.before.foreign;
    print_json(j);
  } else {
    message("removed " + std::to_string(c.removed.size()) + " entries (" + size_text(c.bytes) + ") from " +
            c.before.dir +
            (c.before.foreign.empty()
                 ? std::string()
                 : "; left " + std::to_string(c.before.foreign.size()) + " entries that are not isd's"));
  }
  for (const auto& f : c.failed) warning("could not remove " + f);
  return c.failed.empty() ? kOk : kFailure;
}

}  // namespace

Runner add_cache(CLI::App& app) {
  auto a = std::make_shared<CacheArgs>();
  auto* sub = app.add_subcommand("cache", "the run-time compiled models: list them, or clean the cache");
  sub->require_subcommand(1);
  auto* list = sub->add_subcommand("list", "what the model cache holds (kind, size, age)");
  list->add_flag("--json", a->json, "machine-readable listing on stdout");
  auto* clean = sub->add_subcommand("clean", "remove the cache's entries (only what isd wrote there)");
  clean->add_option("--older-than", a->older_than_days, "only entries last modified more than DAYS ago")
      ->type_name("DAYS");
  clean->add_flag("--json", a->json, "machine-readable result on stdout");
  sub->footer(
      "Examples:\n  isd cache list\n  isd cache clean --older-than 30\n"
      "The cache is $ISD_CACHE_DIR, else $XDG_CACHE_HOME/isd, else ~/.cache/isd. Files isd did not write\n"
      "there are listed and never removed; models a running isd is loading are kept.");
  return [a, list] { return list->parsed() ? run_list(*a) : run_clean(*a); };
}

}  // namespace isd::cli
