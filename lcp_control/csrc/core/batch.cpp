#include "batch.hpp"

#include <algorithm>
#include <atomic>
#include <map>
#include <thread>
#include <utility>

namespace lcp {
namespace {

// The runs of one part of a lock-step group, to step `end`.
void advance_together(std::vector<std::unique_ptr<Integration>> &runs,
                      const std::vector<size_t> &part, int end, std::vector<int> &rows,
                      std::vector<std::exception_ptr> &failures) {
  const Law &law = *runs[part.front()]->run().law;
  std::unique_ptr<BatchWorkspace> workspace;
  try {
    workspace = law.make_batch_workspace(static_cast<int>(part.size()));
  } catch (...) {
    for (size_t b : part) failures[b] = std::current_exception();
    return;
  }
  std::vector<size_t> active = part, waiting;
  std::vector<LawCall *> calls;
  while (!active.empty()) {
    calls.clear();
    waiting.clear();
    for (size_t b : active) {
      try {
        if (LawCall *call = runs[b]->next(end)) {
          calls.push_back(call);
          waiting.push_back(b);
        } else {
          rows[b] = runs[b]->finish_chunk();
        }
      } catch (...) {
        failures[b] = std::current_exception();
      }
    }
    if (calls.empty()) break;
    try {
      law.evaluate_many(calls.data(), static_cast<int>(calls.size()), *workspace);
    } catch (...) {
      for (size_t b : waiting) failures[b] = std::current_exception();
      break;
    }
    active.swap(waiting);
  }
}

}  // namespace

std::vector<std::exception_ptr> advance_batch(std::vector<std::unique_ptr<Integration>> &runs,
                                              int end, int threads, std::vector<int> &rows) {
  std::vector<std::exception_ptr> failures(runs.size());
  rows.assign(runs.size(), 0);
  const int workers = std::max(1, std::min<int>(threads, static_cast<int>(runs.size())));
  // work items: the parts of every lock-step group first (the heaviest), then single runs
  std::map<std::pair<const void *, int>, std::vector<size_t>> groups;
  std::vector<std::vector<size_t>> items;
  std::vector<bool> together;
  std::vector<size_t> singles;
  for (size_t b = 0; b < runs.size(); ++b) {
    if (!runs[b] || runs[b]->stopped()) continue;
    if (const void *group = runs[b]->run().law->batch_group())
      groups[{group, runs[b]->run().sensing.sample_every}].push_back(b);
    else
      singles.push_back(b);
  }
  for (auto &[key, members] : groups) {
    const size_t parts = std::min<size_t>(workers, members.size());
    for (size_t p = 0; p < parts; ++p) {
      const size_t lo = members.size() * p / parts, hi = members.size() * (p + 1) / parts;
      items.emplace_back(members.begin() + lo, members.begin() + hi);
      together.push_back(true);
    }
  }
  for (size_t b : singles) {
    items.push_back({b});
    together.push_back(false);
  }
  std::atomic<size_t> next{0};
  auto work = [&]() {
    for (size_t i = next++; i < items.size(); i = next++) {
      if (together[i]) {
        advance_together(runs, items[i], end, rows, failures);
        continue;
      }
      const size_t b = items[i].front();
      try {
        rows[b] = runs[b]->advance(end);
      } catch (...) {
        failures[b] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto &thread : pool) thread.join();
  return failures;
}

}  // namespace lcp
