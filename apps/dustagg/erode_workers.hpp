// `dustagg erode --jobs N`: N worker processes (this program, `erode --task I`) share the pending
// launches of a sweep directory, one launch per worker at a time, while this process shows their progress.
#pragma once

#include <string>

#include "erode_work.hpp"

namespace dustagg::app {

// The cores this process may run on (its affinity mask): what --jobs auto means.
int usable_cores();

struct PoolOutcome {
  bool interrupted = false;   // Ctrl-C or SIGTERM: every worker was stopped
  std::size_t not_finished = 0;  // launches left failed, interrupted or busy elsewhere
};

// Returns when every launch that was pending has been run or tried once (a failed or killed worker's
// launch is left for --resume), or when this process is interrupted. Progress goes to stderr every
// report_every_s (0: 10 s on a terminal, 60 s otherwise).
PoolOutcome run_worker_pool(const SweepWork& work, int jobs, double report_every_s = 0.0);

}  // namespace dustagg::app
