// The run-time C++ compiler: found once, on trusted ground only, and probed once per identity
// (docs/codegen.md, "The run-time compiler").
#pragma once

#include <string>
#include <vector>

namespace isd::codegen {
struct LoadOptions;
}

namespace isd::codegen::detail {

/// The compiler command a load uses: LoadOptions::compiler, else $ISD_CXX, else "c++".
std::string compiler_command(const LoadOptions& options);

/// A compiler command whose programs are resolved to absolute paths that may be run.
struct Compiler {
  std::vector<std::string> argv;  ///< the command's words, its program (and a launcher's compiler) absolute
  std::string reported_as;        ///< the command as the user gave it, for messages
  /// What identifies the programs on disk: each resolved path with its device, inode, size and
  /// modification and status-change times. A reinstalled compiler has another.
  std::string fingerprint;
};

/// Resolves `command` (ISD_CXX, LoadOptions::compiler or "c++"; blanks split words, no shell). A word
/// without '/' is looked up in the absolute entries of $PATH only: an empty entry, '.' or any relative
/// entry never stands for the working directory. The program found, and behind a launcher (ccache,
/// sccache, distcc) the compiler word after it, must pass untrusted_program_reason(). Resolved once
/// per command and $PATH in a process. Throws std::runtime_error naming the command and the reason.
Compiler resolve_compiler(const std::string& command);

/// Why the program at the absolute path `path` must not be run, or "" when it may: the file and every
/// directory on its path — and on the path of every symbolic link's target — belong to root or the
/// effective user, and none is writable by group or others, except a directory with the sticky bit
/// (such as /tmp), whose entries only their owners can replace. The file is a regular executable.
std::string untrusted_program_reason(const std::string& path);

/// The compiler's predefined macros under the run-time flags (-dM -E): its version, the target and
/// every instruction-set extension -march=native resolved to (__AVX2__, __AVX512F__, …), so that a
/// cache key changes with any of them. "" when the compiler cannot be run. Asked once per compiler
/// and process, and kept in the trusted cache directory `cache_dir` (when not empty) under the
/// compiler's fingerprint, the flags and this CPU's identity, so later processes do not run it.
std::string compiler_identity(const Compiler& compiler, const std::string& cache_dir = "");

}  // namespace isd::codegen::detail
