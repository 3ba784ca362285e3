// Erosion sweeps: a TOML file naming targets x damping variants x velocities x projectile sizes x
// seeds, validated completely before any run starts (examples/erosion/*.toml).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "erosion/erosion_run.hpp"
#include "erosion/placement.hpp"
#include "scene/scene.hpp"

namespace dustagg {

struct SweepTarget {
  std::string name;
  SampleSpec sample;          // seed s of the sweep uses generator seed + (s - 1): a new target per seed
  double cut_sphere_m = 0.0;  // aggregates: keep the monomers within this radius of the centre (0: all)
};

struct SweepVariant {
  std::string name;
  Effects effects;
  Material material;          // the sweep's material with this variant's damping constants
};

struct Sweep {
  std::string source, name;
  ErosionProtocol protocol = ErosionProtocol::cake_normal;
  std::vector<SweepTarget> targets;
  std::vector<SweepVariant> variants;
  std::vector<double> velocities_m_s;
  std::vector<int> projectile_sizes;
  std::vector<int> seeds{1};  // "seeds = K" means 1 .. K; a list picks seeds (e.g. to split a sweep across machines)
  int projectiles = 100;      // per barrage
  int barrages = 1;           // > 1: a passivation series on the same target
  int size_threshold = 10;
  ProjectileOptions placement;  // edge margin, injection distance, impact rule (speed, size, seed per run)
  StoppingRule stopping;        // max_duration_s <= 0: the protocol's duration
  double dt_s = 0.0;
  std::string backend;          // empty: the fastest available
  int members_per_launch = 1;   // runs advanced by one engine together (GPU ensembles; results do not change)
  bool fit_unresolved = false;  // fit also the barrages ended by max_duration with projectiles still on their way
};

struct SweepRun {
  std::string id;               // unique, usable as a file name
  int target = 0, variant = 0, seed = 1, projectile_size = 1;
  double speed_m_s = 0.0;
  std::uint64_t projectile_seed = 0;
};

// Throws std::runtime_error("sweep 'F': ...") naming the key and the problem. Without read_targets the
// target files are not read (a worker of a checked sweep reads only its own, when its runs need it).
Sweep load_sweep(const std::string& path, const std::string& base_dir = "", bool read_targets = true);
std::vector<SweepRun> sweep_runs(const Sweep& sweep);

// The target of a run as a sample (generated or read; aggregates cut and centred).
Sample sweep_target_sample(const Sweep& sweep, const SweepRun& run);

}  // namespace dustagg
