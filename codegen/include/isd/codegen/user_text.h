// isd/codegen/user_text.h — the one way text that comes from the user (network and file names, paths,
// parameter, state and output names, messages built from them) enters emitted C++ (docs/codegen.md,
// "User text in emitted code"). Nothing else may copy user text into the code.
#pragma once

#include <string>
#include <string_view>

namespace isd::codegen {

enum class UserText {
  /// A name used in code (isd_model_NAME, NAME.h, ISD_NAME_*): must match [A-Za-z_][A-Za-z0-9_]*,
  /// else std::invalid_argument; returned as it is.
  Identifier,
  /// Inside a comment or banner: bytes in [A-Za-z0-9_.,/+-] are kept, every other byte becomes %XX
  /// (two upper-case hex digits; % itself is %25). So no newline, no "*/", no backslash (a line
  /// continuation), no "??" (a trigraph), nothing non-ASCII.
  Comment,
  /// A C++ string literal, quotes included: printable ASCII other than " \ ? is kept, every other
  /// byte is a three-digit octal escape \ooo (octal, not \x: a hex escape would swallow following
  /// hex digits). The string the program sees is the text, byte for byte.
  StringLiteral,
};

/// `text` rendered for `use` in emitted code (see UserText).
std::string emit_user_text(std::string_view text, UserText use);

}  // namespace isd::codegen
