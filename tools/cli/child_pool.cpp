// The child-process pool (see child_pool.hpp).
#include "child_pool.hpp"

#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <map>

namespace rvs::tools {

void run_children(std::size_t count, int jobs, const std::function<pid_t(std::size_t)>& start,
                  const std::function<void(std::size_t, int, double)>& finished, const std::atomic<bool>* stop) {
  using Clock = std::chrono::steady_clock;
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  while (true) {
    while ((!stop || !stop->load()) && static_cast<int>(running.size()) < jobs && next < count) {
      const std::size_t k = next++;
      const Clock::time_point t0 = Clock::now();
      const pid_t pid = start(k);
      if (pid > 0) running[pid] = {k, t0};
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;  // a signal (Ctrl-C): keep waiting for the children
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto [k, t0] = it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    finished(k, code, std::chrono::duration<double>(Clock::now() - t0).count());
  }
}

}  // namespace rvs::tools
