// Running a program without a shell (fork + execvp), capturing its output.
#pragma once

#include <string>
#include <vector>

namespace isd::codegen::detail {

struct ProcessResult {
  bool started = false;  ///< false when exec failed (see exec_error)
  int exec_errno = 0;
  int exit_code = -1;    ///< exit status, or 128 + signal
  std::string output;    ///< stdout and stderr, interleaved
};

/// Run argv[0] (searched in PATH) with argv; stdout and stderr go to `log_path`, which is read back.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& log_path);

}  // namespace isd::codegen::detail
