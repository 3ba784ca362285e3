// One point of a sweep: a target, its barrages (one, or a passivation series, physics.md §7.6) and
// the erosion counted after each.
#pragma once

#include <vector>

#include "erosion/erosion_run.hpp"
#include "erosion/sweep.hpp"
#include "generators/sample.hpp"

namespace dustagg {

struct BarrageResult {
  int barrage = 1;
  std::size_t n_target = 0;                      // the target body this barrage hit
  std::size_t projectile_monomers = 0;           // N_p of this barrage
  std::size_t cumulative_projectile_monomers = 0;
  ErosionCount count;
  bool stopped_by_rule = false;
  std::int64_t steps = 0;
  double simulated_time_s = 0.0, wall_time_s = 0.0;
  std::size_t frozen_monomers = 0;
  std::size_t launch_size = 1;  // runs advanced together in this barrage's launch (wall time is the launch's)
};

struct ExperimentResult {
  std::vector<BarrageResult> barrages;  // fewer than the sweep's barrages when the body was eroded to nothing
  Sample before, after;   // the target before the first barrage, everything after the last
  std::vector<char> after_in_body;
};

ExperimentResult run_experiment(const Sweep& sweep, const SweepRun& run, const EngineFactory& make_engine,
                                const ProgressReport& progress = {});

// Several runs of a sweep at once: in each barrage, the runs of one variant whose walls agree go into
// one launch (run_erosion_launch). Each result is the one run_experiment gives for that run alone.
std::vector<ExperimentResult> run_experiments(const Sweep& sweep, const std::vector<SweepRun>& runs,
                                              const EngineFactory& make_engine, const ProgressReport& progress = {});

}  // namespace dustagg
