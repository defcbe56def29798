#include "proprio/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace proprio {

std::size_t workerCount() { return std::max(1u, std::thread::hardware_concurrency()); }

void parallelFor(std::size_t count, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t)>& progress) {
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex progress_mutex;
  const std::size_t workers = std::min(workerCount(), std::max<std::size_t>(1, count));
  std::vector<std::exception_ptr> errors(workers);
  std::vector<std::thread> pool;
  pool.reserve(workers);
  for (std::size_t w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      try {
        for (std::size_t i = next++; i < count; i = next++) {
          job(i);
          if (!progress) continue;
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(++done);
        }
      } catch (...) {
        errors[w] = std::current_exception();
        next = count;  // the others take no new work
      }
    });
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace proprio
