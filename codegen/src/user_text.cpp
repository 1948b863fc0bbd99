// The whitelist through which user text enters emitted code (isd/codegen/user_text.h).
#include "isd/codegen/user_text.h"

#include <stdexcept>

namespace isd::codegen {
namespace {

bool alpha(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool digit(unsigned char c) { return c >= '0' && c <= '9'; }

/// Printable text of a diagnostic: the offending name, never raw control bytes in a message.
std::string shown(std::string_view text) {
  std::string s;
  for (unsigned char c : text) s += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  return s;
}

}  // namespace

std::string emit_user_text(std::string_view text, UserText use) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  switch (use) {
    case UserText::Identifier:
      if (text.empty() || !alpha(static_cast<unsigned char>(text[0])))
        throw std::invalid_argument("codegen: '" + shown(text) + "' is not an identifier [A-Za-z_][A-Za-z0-9_]*");
      for (unsigned char c : text)
        if (!alpha(c) && !digit(c))
          throw std::invalid_argument("codegen: '" + shown(text) + "' is not an identifier [A-Za-z_][A-Za-z0-9_]*");
      return std::string(text);
    case UserText::Comment:
      for (unsigned char c : text) {
        if (alpha(c) || digit(c) || c == '.' || c == ',' || c == '/' || c == '+' || c == '-') {
          out += static_cast<char>(c);
        } else {
          out += '%';
          out += hex[c >> 4];
          out += hex[c & 0xf];
        }
      }
      return out;
    case UserText::StringLiteral:
      out = "\"";
      for (unsigned char c : text) {
        if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\' && c != '?') {
          out += static_cast<char>(c);
        } else {
          out += '\\';
          out += static_cast<char>('0' + (c >> 6));
          out += static_cast<char>('0' + ((c >> 3) & 7));
          out += static_cast<char>('0' + (c & 7));
        }
      }
      return out + "\"";
  }
  throw std::invalid_argument("codegen: unknown use of user text");
}

}  // namespace isd::codegen
