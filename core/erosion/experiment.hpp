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

// The cost model of a sweep (Slurm time limits, `erode --dry-run`): a run takes at most max_steps (its
// barrages at their maximum durations; the stopping rule usually ends them sooner), each costing what a
// step of its target costs on the engine. That is measured once per target and variant, on its first
// run's first barrage: `probe_steps` steps after a first one that builds the contact list. Other seeds
// are taken to cost what the first does (the same generator and size).
struct RunCost {
  std::int64_t max_steps = 0;
  double seconds_per_step = 0.0;
  double seconds() const { return static_cast<double>(max_steps) * seconds_per_step; }
};
std::vector<RunCost> estimate_run_costs(const Sweep& sweep, const std::vector<SweepRun>& runs, const EngineFactory& make_engine,
                                        int probe_steps = 200);

}  // namespace dustagg
