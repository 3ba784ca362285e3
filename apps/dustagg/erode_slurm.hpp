// `dustagg erode --slurm`: the launches of a sweep directory not yet finished as one Slurm job array
// (DIR/slurm/array.sbatch, task I = `erode --task I`) and a job that collects the results once the array
// has ended (DIR/slurm/collect.sbatch, afterany); with --submit, both submitted with sbatch. The job ids
// are kept in DIR/slurm/jobs.json, so that submitting again redoes only what did not finish and is
// refused while tasks of an earlier submission are still queued or running.
#pragma once

#include <string>
#include <vector>

#include "erode_work.hpp"

namespace dustagg::app {

struct SlurmOptions {
  bool submit = false;
  std::string partition, account;
  std::string time_limit = "auto";  // HH:MM:SS, or auto: the cost model (estimate_run_costs)
  int max_parallel = 0;             // 0: no throttle
  int gpus_per_task = 0;
  std::vector<std::string> sbatch_args;
};

// The wall time a launch may take at most: the cost model's estimate with its safety margin.
double launch_time_limit_s(double estimated_s);
std::string slurm_time(double seconds);  // "D-HH:MM:SS", rounded up to the minute

// Writes the scripts; with options.submit, submits them and leaves the directory to the jobs (the
// caller has checked, before making the directory, that sbatch is on PATH).
void submit_to_slurm(SweepWork& work, const SlurmOptions& options);

// Whether a command is on PATH (sbatch, squeue).
bool on_path(const std::string& command);

// Array job ids of this sweep's submissions still queued or running, by squeue (empty without squeue).
std::vector<std::string> active_slurm_jobs(const std::filesystem::path& sweep_dir);

}  // namespace dustagg::app
