// `dustagg erode --status DIR`: what became of each run of a sweep, read from its directory alone (it
// locks nothing and changes nothing): done, running (where, and how far), failed (with the error),
// interrupted (its process died), pending, and the Slurm jobs of the sweep still queued.
#pragma once

#include <filesystem>

namespace dustagg::app {

void print_sweep_status(const std::filesystem::path& target);

}  // namespace dustagg::app
