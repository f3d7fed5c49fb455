#pragma once
// Runs a function in a forked child process and returns what it produced: for tests that need a
// fresh process, such as seeded OMPL runs (ompl::RNG::setSeed works once per process).

#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>

namespace amrrt::test {

/// The string `run` returns in a child process; "child failed" if the child did not exit normally.
inline std::string output_of_child(const std::function<std::string()>& run) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const std::string out = run();
    const ssize_t written = write(fds[1], out.data(), out.size());
    _exit(written == static_cast<ssize_t>(out.size()) ? 0 : 1);
  }
  close(fds[1]);
  std::string out;
  char buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;)
    out.append(buffer, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? out : "child failed";
}

}  // namespace amrrt::test
