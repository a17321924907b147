#include "batch.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

#include "codes.hpp"

namespace lcp {

std::vector<std::exception_ptr> advance_batch(std::vector<std::unique_ptr<Integration>> &runs,
                                              int end, int threads, std::vector<int> &rows) {
  std::vector<std::exception_ptr> failures(runs.size());
  rows.assign(runs.size(), 0);
  std::vector<size_t> python, compiled;
  for (size_t b = 0; b < runs.size(); ++b) {
    if (!runs[b] || runs[b]->stopped()) continue;
    (runs[b]->run().law->kind() == kPython ? python : compiled).push_back(b);
  }
  auto attempt = [&](size_t b) {
    try {
      rows[b] = runs[b]->advance(end);
    } catch (...) {
      failures[b] = std::current_exception();
    }
  };
  std::atomic<size_t> next{0};
  auto work = [&](bool first) {
    if (first)
      for (size_t b : python) attempt(b);
    for (size_t i = next++; i < compiled.size(); i = next++) attempt(compiled[i]);
  };
  const int workers = std::max(1, std::min<int>(threads, static_cast<int>(runs.size())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, false);
  work(true);
  for (auto &thread : pool) thread.join();
  return failures;
}

}  // namespace lcp
