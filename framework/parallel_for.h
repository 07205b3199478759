#pragma once

#include <atomic>
#include <cstddef>
#include <functional>

namespace roterr {

/// The project's one thread pool: runs task(0), ..., task(n - 1) on up to
/// `jobs` threads (at least one, at most n), handing out `chunk`
/// consecutive indices at a time as threads become free. The first
/// exception a task throws stops the handing out (tasks under way finish)
/// and is rethrown here after every thread has ended; so does `*stop`
/// becoming true, without an exception. Tasks run concurrently: what they
/// share must be safe to share. When the system cannot start a thread, the
/// threads started finish their tasks under way and std::runtime_error
/// says how many threads were asked for and how many could start.
/// The most threads a command may ask for (its --jobs); more is refused.
inline constexpr int kMaxJobs = 1024;

void ParallelFor(size_t n, int jobs, const std::function<void(size_t)>& task,
                 const std::atomic<bool>* stop = nullptr, size_t chunk = 1);

}  // namespace roterr
