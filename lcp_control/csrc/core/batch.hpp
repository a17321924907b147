// A batch of independent runs on `threads` workers. Runs whose laws share a batch group
// (Law::batch_group) and their controller's sample rate advance in lock-step groups: every
// run of a group steps to its next law evaluation, the law evaluates them all in one call
// (Law::evaluate_many: for a Python law, one Python call), and so on; a group is split into
// one part per worker, so the parts' C++ runs at once (a Python law's calls take turns on the
// GIL). Every other run is a work item of its own, on whichever worker is free. Plants and laws
// hold parameters only, so runs may share them. A run that throws stops alone (with a group's
// Python call: that part's runs), its exception kept for its index.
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
