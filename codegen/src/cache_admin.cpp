// `isd cache list|clean` (isd/codegen/cache_admin.h): the entries the loader writes, recognised by
// name; everything else in the directory is foreign and left alone.
#include "isd/codegen/cache_admin.h"

#include "cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <regex>
#include <set>

namespace fs = std::filesystem;

namespace isd::codegen {

namespace {

// Build directories and temporaries younger than this may belong to a compile in progress (the
// loader's own start-up cleaning uses the same age).
constexpr std::chrono::hours kLeftoverAge{1};

struct Pattern {
  std::regex re;
  const char* kind;
};

const std::vector<Pattern>& patterns() {
  static const std::vector<Pattern> p{
      {std::regex(R"(^(.+)-[0-9a-f]{16}\.so$)"), "model"},
      {std::regex(R"(^(.+)-[0-9a-f]{16}\.so\.sha256$)"), "digest"},
      {std::regex(R"(^(.+)-[0-9a-f]{16}\.lock$)"), "lock"},
      {std::regex(R"(^(.+\.isd)-[0-9a-f]{16}\.emit(\.sha256)?$)"), "emission"},
      {std::regex(R"(^\.build-(.+)-[A-Za-z0-9]{6}$)"), "build leftover"},
      {std::regex(R"(^\.tmp-(.+)-[A-Za-z0-9]{6}$)"), "temporary"},
      // The run-time compiler's kept identity probe (compiler.cpp): isd's own, rebuilt on demand.
      {std::regex(R"(^(compiler)-[0-9a-f]{32}\.id$)"), "compiler identity"},
  };
  return p;
}

double age_days(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  if (ec) return 0;
  return std::chrono::duration<double>(fs::file_time_type::clock::now() - t).count() / 86400.0;
}

std::uintmax_t size_of(const fs::directory_entry& e) {
  std::error_code ec;
  if (e.is_symlink(ec)) return 0;
  if (e.is_regular_file(ec)) return e.file_size(ec);
  std::uintmax_t sum = 0;
  if (e.is_directory(ec))
    for (fs::recursive_directory_iterator it(e.path(), ec), end; !ec && it != end; it.increment(ec))
      if (it->is_regular_file(ec)) sum += it->file_size(ec);
  return sum;
}

// The stem NAME-KEY of a model's files ("" for other kinds).
std::string model_stem(const CacheEntry& e) {
  if (e.kind == std::string("model")) return e.file.substr(0, e.file.size() - 3);
  if (e.kind == std::string("digest")) return e.file.substr(0, e.file.size() - 10);
  if (e.kind == std::string("lock")) return e.file.substr(0, e.file.size() - 5);
  return "";
}

}  // namespace

CacheListing list_cache(const LoadOptions& options) {
  CacheListing out;
  out.dir = cache_directory(options);
  std::error_code ec;
  const auto st = fs::symlink_status(out.dir, ec);
  out.exists = !ec && fs::exists(st);
  if (!out.exists) return out;
  out.not_private = detail::untrusted_cache_reason(out.dir);
  if (!out.not_private.empty()) return out;  // not ours to read either
  for (fs::directory_iterator it(out.dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    bool known = false;
    for (const auto& p : patterns()) {
      std::smatch m;
      if (!std::regex_match(name, m, p.re)) continue;
      std::error_code e2;
      const bool dir = it->is_directory(e2) && !it->is_symlink(e2);
      // A build leftover is a directory, every other entry a regular file: a look-alike of the
      // wrong type is not something the loader wrote.
      if (dir != (std::string(p.kind) == "build leftover")) break;
      out.entries.push_back({name, p.kind, std::string(p.kind) == "build leftover" ? "" : m[1].str(), size_of(*it),
                             age_days(it->path())});
      known = true;
      break;
    }
    if (!known) out.foreign.push_back(name);
  }
  std::sort(out.entries.begin(), out.entries.end(),
            [](const CacheEntry& a, const CacheEntry& b) { return a.file < b.file; });
  std::sort(out.foreign.begin(), out.foreign.end());
  return out;
}

CacheCleaning clean_cache(const LoadOptions& options, double older_than_days) {
  CacheCleaning out;
  out.before = list_cache(options);
  if (!out.before.exists) return out;
  if (!out.before.not_private.empty())
    throw std::runtime_error("the model cache " + out.before.dir + " is not private (" + out.before.not_private +
                             "): isd cleans only a cache directory of its own");
  const fs::path dir = out.before.dir;

  // A model whose lock a running load holds is in use: its object, digest and lock stay.
  std::set<std::string> busy;
  for (const auto& e : out.before.entries) {
    if (e.kind != std::string("lock")) continue;
    const int fd = ::open((dir / e.file).c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) busy.insert(model_stem(e));
    ::close(fd);  // releases it: the removal below is a new look, racing loads only recompile
  }
  auto remove = [&](const CacheEntry& e) {
    std::error_code ec;
    if (fs::remove(dir / e.file, ec) && !ec) {
      out.removed.push_back(e.file);
      out.bytes += e.bytes;
    } else if (ec) {
      out.failed.push_back(e.file + ": " + ec.message());
    }
  };
  for (const auto& e : out.before.entries) {
    if (e.age_days < older_than_days) continue;
    const std::string kind = e.kind;
    if (kind == "build leftover" || kind == "temporary") continue;  // below, by age
    if (busy.count(model_stem(e))) continue;
    if (kind == "lock") continue;  // after its model, below
    remove(e);
  }
  for (const auto& e : out.before.entries)
    if (e.kind == std::string("lock") && e.age_days >= older_than_days && !busy.count(model_stem(e))) remove(e);
  // Leftovers of interrupted compiles, by the loader's own rule: older than an hour (a younger one may
  // be a compile in progress), and older than asked.
  const auto leftover_age = std::max(std::chrono::duration_cast<std::chrono::seconds>(kLeftoverAge),
                                     std::chrono::seconds(static_cast<long long>(older_than_days * 86400.0)));
  detail::remove_stale_leftovers(dir.string(), leftover_age);
  for (const auto& e : out.before.entries) {
    if (e.kind != std::string("build leftover") && e.kind != std::string("temporary")) continue;
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(dir / e.file, ec))) {
      out.removed.push_back(e.file);
      out.bytes += e.bytes;
    }
  }
  std::sort(out.removed.begin(), out.removed.end());
  return out;
}

}  // namespace isd::codegen
