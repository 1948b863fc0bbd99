// The model hash: FNV-1a 64 of the emitted text below the banner (isd/codegen/emit.h), and the
// stamping of that hash into the table's source_hash field.
#include "isd/codegen/emit.h"

#include "emit_internal.hpp"

#include <string>

namespace isd::codegen {

std::uint64_t fnv1a64(std::string_view text, std::uint64_t h) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<size_t>(i)] = digits[v & 0xf];
  return s;
}

namespace detail {

std::string stamp_hash(const std::string& header, std::string& source) {
  const std::string hash = hex64(fnv1a64(source, fnv1a64(header)));
  const std::string placeholder = kHashPlaceholder;
  source.replace(source.find(placeholder), placeholder.size(), hash);
  return hash;
}

}  // namespace detail
}  // namespace isd::codegen
