// A batch of independent runs on `threads` workers. Runs whose law is written in Python take
// the GIL at every evaluation, so they run one after another on the first worker (they could
// not run at once anyway); every other run goes to whichever worker is free. Plants and laws
// hold parameters only, so runs may share them. A run that throws stops alone: its exception
// is kept for its index, and the others go on.
#pragma once

#include <exception>
#include <vector>

#include "run.hpp"

namespace lcp {

std::vector<std::exception_ptr> run_batch(std::vector<Run> &runs, double t0, double dt,
                                          int steps, int threads, int check_every);

}  // namespace lcp
