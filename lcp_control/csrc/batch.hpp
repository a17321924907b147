// A batch of independent runs on `threads` workers. Runs whose law is written in Python take
// the GIL at every evaluation, so they run one after another on the first worker (they could
// not run at once anyway); every other run goes to whichever worker is free. Plants and laws
// hold parameters only, so runs may share them. A run that throws stops alone: its exception
// is kept for its index, and the others go on.
#pragma once

#include <exception>
#include <memory>
#include <vector>

#include "integrator.hpp"

namespace lcp {

// Advance every run to step `end` (Integration::advance); a run's rows recorded, in `rows`.
std::vector<std::exception_ptr> advance_batch(std::vector<std::unique_ptr<Integration>> &runs,
                                              int end, int threads, std::vector<int> &rows);

}  // namespace lcp
