#include "batch.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

#include "codes.hpp"
#include "integrator.hpp"

namespace lcp {

std::vector<std::exception_ptr> run_batch(std::vector<Run> &runs, double t0, double dt,
                                          int steps, int threads, int check_every) {
  std::vector<std::exception_ptr> failures(runs.size());
  std::vector<size_t> python, compiled;
  for (size_t b = 0; b < runs.size(); ++b)
    (runs[b].law->kind() == kPython ? python : compiled).push_back(b);
  auto attempt = [&](size_t b) {
    try {
      integrate_run(runs[b], t0, dt, steps, check_every);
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
