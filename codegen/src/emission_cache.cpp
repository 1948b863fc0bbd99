// Keys and the on-disk form of the emission cache (emission_cache.h).
#include "emission_cache.h"

#include "generator_fingerprint.h"  // configured at build time: ISD_GENERATOR_FINGERPRINT

#include <sstream>

namespace isd::codegen::detail {
namespace {
constexpr const char* kEmissionFormat = "isd emitted code 1\n";
}

const char* generator_fingerprint() { return ISD_GENERATOR_FINGERPRINT; }

std::string emission_key(const std::string& text, const std::string& file) {
  std::uint64_t key = fnv1a64(kEmissionFormat);
  key = fnv1a64(generator_fingerprint(), key);
  key = fnv1a64(file + "\n", key);
  key = fnv1a64(text, key);
  return hex64(key);
}

// Fields as "NAME LENGTH\n" + bytes + "\n", in a fixed order, after the format line.
std::string serialise_emission(const EmittedCode& code) {
  std::ostringstream o;
  o << kEmissionFormat;
  auto field = [&o](const char* name, const std::string& v) { o << name << ' ' << v.size() << '\n' << v << '\n'; };
  field("name", code.name);
  field("header_file", code.header_file);
  field("source_file", code.source_file);
  field("hash", code.hash);
  field("n_cache", std::to_string(code.n_cache));
  field("header", code.header);
  field("source", code.source);
  return o.str();
}

std::optional<EmittedCode> parse_emission(const std::string& bytes) {
  const std::string fmt = kEmissionFormat;
  if (bytes.compare(0, fmt.size(), fmt) != 0) return std::nullopt;
  std::size_t at = fmt.size();
  auto field = [&](const char* name, std::string& out) {
    const std::string tag = std::string(name) + ' ';
    if (bytes.compare(at, tag.size(), tag) != 0) return false;
    at += tag.size();
    const std::size_t nl = bytes.find('\n', at);
    if (nl == std::string::npos || nl == at || nl - at > 12) return false;
    std::size_t len = 0;
    for (std::size_t i = at; i < nl; ++i) {
      if (bytes[i] < '0' || bytes[i] > '9') return false;
      len = len * 10 + static_cast<std::size_t>(bytes[i] - '0');
    }
    at = nl + 1;
    if (len > bytes.size() - at || bytes.size() - at - len < 1 || bytes[at + len] != '\n') return false;
    out = bytes.substr(at, len);
    at += len + 1;
    return true;
  };
  EmittedCode c;
  std::string n_cache;
  if (!field("name", c.name) || !field("header_file", c.header_file) || !field("source_file", c.source_file) ||
      !field("hash", c.hash) || !field("n_cache", n_cache) || !field("header", c.header) ||
      !field("source", c.source) || at != bytes.size())
    return std::nullopt;
  if (n_cache.empty() || n_cache.size() > 9 || n_cache.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  c.n_cache = std::stoi(n_cache);
  // Integrity is the SHA-256 sidecar's job; this only rejects an entry of another shape.
  if (c.name.empty() || c.header_file != c.name + ".h" || c.source_file != c.name + ".cpp") return std::nullopt;
  return c;
}

}  // namespace isd::codegen::detail
