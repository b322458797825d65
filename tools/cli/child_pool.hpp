// One child process per job, `jobs` at a time: what `rvs test` and `rvs sweep` share.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <functional>

namespace rvs::tools {

/// Runs jobs 0 … count-1: start(k) forks the child for job k and returns its pid (or -1: the job
/// is done without a child); finished(k, exit_code, seconds) is called as each child ends, in the
/// order they end. exit_code is the child's status, or 128 + the signal that ended it. Once *stop
/// is set no more jobs start; those running are waited for.
void run_children(std::size_t count, int jobs, const std::function<pid_t(std::size_t)>& start,
                  const std::function<void(std::size_t, int, double)>& finished, const std::atomic<bool>* stop = nullptr);

}  // namespace rvs::tools
