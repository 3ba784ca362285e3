// One barrage of an erosion experiment run to its end (physics.md §7, §10.8): the engine advances
// until a physical stopping rule holds, with the protocol's fixed duration as the fallback, and
// fragments that have left for good are frozen out of the integration (their monomers still count).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "erosion/counting.hpp"
#include "erosion/placement.hpp"
#include "experiments/pair_collision.hpp"

namespace dustagg {

struct StoppingRule {
  double max_duration_s = 1.2e-4;  // fallback: the original program's fixed run time
  double quiet_time_s = 5e-6;      // no contact created or broken for this long ...
  double check_every_s = 1e-7;     // ... judged every this often
};

struct ErosionRunInput {
  EngineConfig config;                    // with the walls
  int holding_walls = 0;                  // walls [0, holding_walls) hold the cake
  bool cake = false;
  Particles particles;                    // target monomers [0, n_target), then the projectiles
  std::optional<EngineState> state;       // continue from this state (passivation), else start fresh
  std::size_t n_target = 0;
  std::vector<std::size_t> projectile_first;  // projectile k: [first[k], first[k + 1])
  double speed_m_s = 0.0;
  int size_threshold = 10;
};

struct ErosionRunResult {
  ErosionCount count;
  bool stopped_by_rule = false;           // false: the maximum duration ended the run
  std::int64_t steps = 0;
  double simulated_time_s = 0.0, wall_time_s = 0.0;
  std::size_t frozen_monomers = 0;
  // Every monomer in input order, frozen ones moved on ballistically; one ledger, the member's own (of a
  // launch too), whose kinetic and elastic channels count only the monomers still integrated at the end.
  EngineState final_state;
  std::vector<char> in_body;              // per monomer: part of the target body at the end
};

// How far a launch has come, at each of its checks: simulated time since its start against the longest
// maximum duration of its members (the stopping rule usually ends it sooner), steps and wall time.
struct LaunchClock {
  int barrage = 1, barrages = 1;  // run_experiments fills these in for a passivation series
  std::int64_t steps = 0;
  double simulated_s = 0.0, max_duration_s = 0.0, wall_s = 0.0;
};
struct ProgressReport {
  std::function<void(const std::string&)> line;   // a line for a person, about every 10 s of wall time
  std::function<void(const LaunchClock&)> clock;  // at every check (workers report it to `erode --status`)
};

ErosionRunResult run_erosion(const ErosionRunInput& input, const EngineFactory& make_engine, const StoppingRule& rule,
                             const ProgressReport& progress = {});

// Several runs as members of one launch: one engine advances them all, each in its own particle group,
// so they never interact and each gives exactly the result it gives alone (the basis of GPU ensembles).
// They need the same engine settings (the caller's variant and dt; the walls and the holding walls are
// checked here), and all start fresh or all continue from states. Results in input order.
std::vector<ErosionRunResult> run_erosion_launch(const std::vector<ErosionRunInput>& inputs, const EngineFactory& make_engine,
                                                 const std::vector<StoppingRule>& rules, const ProgressReport& progress = {});

// Whether two runs can share a launch as far as the engine can tell: the same dt, walls and holding walls.
bool can_share_a_launch(const ErosionRunInput& a, const ErosionRunInput& b);

}  // namespace dustagg
