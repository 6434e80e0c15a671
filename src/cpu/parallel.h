// A minimal parallel-for over [0, n) in chunks, on fresh std::threads (one per core). Passes are
// long enough (milliseconds) that starting threads per pass costs nothing worth a pool.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace caustics::cpu {

inline unsigned resolve_threads(unsigned requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Calls body(begin, end) for consecutive chunks of `chunk` items, chunks handed out dynamically
// so that uneven work (pixels behind glass) balances. body must not throw.
template <class Body>
void parallel_for(size_t n, size_t chunk, unsigned threads, const Body& body) {
  if (n == 0) return;
  chunk = std::max<size_t>(1, chunk);
  size_t chunks = (n + chunk - 1) / chunk;
  unsigned workers = unsigned(std::min<size_t>(resolve_threads(threads), chunks));
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t c; (c = next.fetch_add(1, std::memory_order_relaxed)) < chunks;)
      body(c * chunk, std::min(n, (c + 1) * chunk));
  };
  if (workers <= 1) {
    run();
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (unsigned t = 1; t < workers; ++t) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
}

// Splits [0, n) into `parts` near-equal contiguous ranges and runs body(part, begin, end) for
// each on its own thread (for passes whose phases need per-thread state, like the radix sort).
template <class Body>
void parallel_parts(size_t n, unsigned parts, const Body& body) {
  std::vector<std::thread> pool;
  for (unsigned p = 1; p < parts; ++p)
    pool.emplace_back([&, p] { body(p, n * p / parts, n * (p + 1) / parts); });
  body(0u, size_t(0), n / parts);
  for (auto& t : pool) t.join();
}

}  // namespace caustics::cpu
