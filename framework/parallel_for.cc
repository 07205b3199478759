#include "roterr/framework/parallel_for.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace roterr {

void ParallelFor(size_t n, int jobs, const std::function<void(size_t)>& task,
                 const std::atomic<bool>* stop, size_t chunk) {
  if (n == 0) return;
  chunk = std::max<size_t>(1, chunk);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    for (;;) {
      const size_t begin = next.fetch_add(chunk);
      if (begin >= n) return;
      const size_t end = std::min(n, begin + chunk);
      for (size_t i = begin; i < end; ++i) {
        if (failed || (stop != nullptr && *stop)) return;
        try {
          task(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          failed = true;
          return;
        }
      }
    }
  };
  const size_t wanted = std::min<size_t>(static_cast<size_t>(std::max(1, jobs)), n);
  std::vector<std::thread> threads;
  threads.reserve(wanted);
  try {
    for (size_t t = 1; t < wanted; ++t) threads.emplace_back(worker);
  } catch (const std::system_error& e) {
    // Out of threads (a limit of the system or the user's): stop handing
    // out tasks and end the ones started before saying so.
    failed = true;
    for (std::thread& t : threads) t.join();
    throw std::runtime_error("cannot start thread " + std::to_string(threads.size() + 1) +
                             " of the " + std::to_string(wanted) + " asked for (" + e.what() +
                             "); ask for fewer with --jobs");
  }
  worker();  // this thread works too
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace roterr
