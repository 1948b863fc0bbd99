#include "process.h"

#include <cerrno>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace isd::codegen::detail {

std::vector<std::string> split_words(const std::string& command) {
  std::vector<std::string> words;
  std::string w;
  for (const char c : command) {
    if (c == ' ' || c == '\t') {
      if (!w.empty()) words.push_back(w);
      w.clear();
    } else {
      w += c;
    }
  }
  if (!w.empty()) words.push_back(w);
  return words;
}

ProcessResult run_process(const std::vector<std::string>& argv, const std::function<void(pid_t)>& on_started) {
  ProcessResult r;
  if (argv.empty()) {
    r.exec_errno = ENOENT;
    return r;
  }
  // Everything the child needs is prepared before fork(): after it, only async-signal-safe calls.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int out_pipe[2];     // the child's stdout and stderr
  int status_pipe[2];  // the child writes errno here if exec fails; close-on-exec reports success
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    r.exec_errno = errno;
    return r;
  }
  if (::pipe2(status_pipe, O_CLOEXEC) != 0) {
    r.exec_errno = errno;
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return r;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.exec_errno = errno;
    for (const int fd : {out_pipe[0], out_pipe[1], status_pipe[0], status_pipe[1]}) ::close(fd);
    return r;
  }
  if (pid == 0) {
    ::dup2(out_pipe[1], STDOUT_FILENO);  // dup2's copies are not close-on-exec
    ::dup2(out_pipe[1], STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execvp(args[0], args.data());
    const int e = errno;
    ssize_t ignored = ::write(status_pipe[1], &e, sizeof e);
    (void)ignored;
    ::_exit(127);
  }
  if (on_started) on_started(pid);
  ::close(out_pipe[1]);
  ::close(status_pipe[1]);
  // Read the output to EOF before waiting: a child blocked on a full pipe would never exit.
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(out_pipe[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(out_pipe[0]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = ::read(status_pipe[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  ::close(status_pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (on_started) on_started(0);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    r.exec_errno = child_errno;
    return r;
  }
  r.started = true;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

}  // namespace isd::codegen::detail
