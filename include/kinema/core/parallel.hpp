#pragma once
/// @file
/// A small parallel-for over indices: the one thread pool of kinema (detection over images,
/// reconstruction over frames, rendering). Threads are started per call and joined before it
/// returns; indices are handed out one at a time, so uneven work balances itself.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace kinema::core {

/// `requested` threads when positive, else the hardware's count (at least 1).
[[nodiscard]] inline int thread_count(int requested) noexcept {
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs `body(i)` once for every i in [0, n) on up to `threads` threads (the caller's among them;
/// 0 or less: thread_count(0)), and returns when every call has returned. Calls for different i
/// may run at the same time: `body` must only write state of its own index (or lock). `body` must
/// not throw. Cost: one thread start per extra thread, one atomic increment per index.
template <class Body>
void parallel_for(std::size_t n, int threads, Body&& body) {
  const std::size_t workers =
      std::min<std::size_t>(static_cast<std::size_t>(thread_count(threads)), n);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) body(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(workers > 0 ? workers - 1 : 0);
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  if (workers > 0) work();
  for (auto& t : pool) t.join();
}

}  // namespace kinema::core
