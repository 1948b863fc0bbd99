// Running a program without a shell (fork + execvp), capturing its output.
#pragma once

#include <functional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace isd::codegen::detail {

struct ProcessResult {
  bool started = false;  ///< false when exec failed (see exec_error)
  int exec_errno = 0;
  int exit_code = -1;  ///< exit status, or 128 + signal
  std::string output;  ///< stdout and stderr, interleaved
};

/// Run argv[0] with argv (searched in PATH by execvp when it has no '/'; the compiler's is always
/// absolute, compiler.h); its stdout and stderr are read through a pipe into
/// memory, so the compiler's diagnostics survive a full disk (they used to go to a log file in the
/// cache). `on_started` receives the child's pid once it is forked (e.g. to stop it on a signal).
ProcessResult run_process(const std::vector<std::string>& argv, const std::function<void(pid_t)>& on_started = {});

/// A command line split on blanks (spaces and tabs), e.g. ISD_CXX="ccache g++": no quoting, no shell.
std::vector<std::string> split_words(const std::string& command);

}  // namespace isd::codegen::detail
