// A minimal parallel-for over [0, n) in chunks, on fresh std::threads (one per core). Passes are
// long enough (milliseconds) that starting threads per pass costs nothing worth a pool.
//
// The calling thread only waits: work on it ran at a speed that depended on where the process's
// stack happened to start (address space layout randomisation): in every other run of the same
// binary pass 1 of the paper's 1M-photon frame took 196-204 ms instead of 164-168 on the
// development machine, and never with randomisation off (setarch -R). A new thread's stack is
// page-aligned, the same in every run (docs/benchmarks.md, "The CPU frame"). The results never
// depended on it: an item's work is the same on whichever thread it runs.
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
  pool.reserve(workers);
  for (unsigned t = 0; t < workers; ++t) pool.emplace_back(run);
  for (auto& t : pool) t.join();
}

// Splits [0, n) into `parts` near-equal contiguous ranges and runs body(part, begin, end) for
// each on its own thread (for passes whose phases need per-thread state, like the radix sort).
template <class Body>
void parallel_parts(size_t n, unsigned parts, const Body& body) {
  if (parts <= 1) {
    body(0u, size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  for (unsigned p = 0; p < parts; ++p)
    pool.emplace_back([&, p] { body(p, n * p / parts, n * (p + 1) / parts); });
  for (auto& t : pool) t.join();
}

}  // namespace caustics::cpu
