// How the CLI tests run `isd`: in a scratch directory, with the model cache where the test says,
// standard input from /dev/null, standard output and error captured in files of that directory.
// The test target defines ISD_BINARY (the built program's path).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace isd::test {

struct CliResult {
  int status = -1;  ///< exit status, -1 when killed by a signal
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Runs `isd ARGS` (ARGS as a shell would split them) in `dir` with ISD_CACHE_DIR = `cache`.
inline CliResult run_isd(const std::filesystem::path& dir, const std::filesystem::path& cache,
                         const std::string& args) {
  const std::filesystem::path out = dir / "stdout", err = dir / "stderr";
  const std::string cmd = "cd '" + dir.string() + "' && env ISD_CACHE_DIR='" + cache.string() + "' '" ISD_BINARY "' " +
                          args + " > '" + out.string() + "' 2> '" + err.string() + "' < /dev/null";
  const int rc = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace isd::test
