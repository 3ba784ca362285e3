// `dustagg erode --interim DIR --output OUT`: the tables and fits of the runs of an unfinished sweep that
// have finished so far, as a directory of their own that `dustagg plot` and the Python readers read like
// a finished sweep's. It reads DIR without taking its lock, so it may run while workers, a --jobs
// pool or Slurm tasks are still adding runs (each run's result file appears whole, by rename).
#pragma once

#include <filesystem>

namespace dustagg::app {

void write_interim_tables(const std::filesystem::path& sweep_dir, const std::filesystem::path& output, bool overwrite);

}  // namespace dustagg::app
