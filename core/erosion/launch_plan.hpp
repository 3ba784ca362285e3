// The launches of a sweep: its runs, members_per_launch at a time, in the order of their targets (same
// target, variant and seed next to each other: the same cake and walls), so that the runs of a launch can
// share one engine (run_experiments groups them further by variant and walls). The plan
// is made once, when the sweep's directory is created, and frozen there (launches.json), so that every
// worker and every Slurm array task agrees on what launch I means, whatever version or options it has.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "erosion/sweep.hpp"

namespace dustagg {

struct LaunchPlan {
  int members_per_launch = 1;
  std::vector<std::vector<std::string>> launches;  // run ids of launch I, in the order they are run
};

LaunchPlan plan_launches(const std::vector<SweepRun>& runs, int members_per_launch);

// Atomic write; reading checks that the plan names exactly the sweep's runs, each once.
void write_launch_plan(const std::filesystem::path& path, const LaunchPlan& plan);
LaunchPlan read_launch_plan(const std::filesystem::path& path, const std::vector<SweepRun>& runs);

// The runs of launch I (by id, from `runs`); throws naming the range when I is not a launch of the plan.
std::vector<SweepRun> launch_runs(const LaunchPlan& plan, int launch, const std::vector<SweepRun>& runs);

}  // namespace dustagg
