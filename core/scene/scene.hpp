// Scenes: a TOML file that says what to simulate (material, effects, the sample, projectiles, time
// step and length, outputs, seed), validated into a typed description. Every error names the key,
// the value and what is allowed. See examples/*.toml.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "generators/generators.hpp"

namespace dustagg {

struct ProjectileSpec {
  int count = 0;
  double speed_m_s = 0.0;
  double gap_min_m = 0.0, gap_max_m = 1e-6;  // start height above the sample's surface under the fall line
};

struct Scene {
  std::string source;        // the file it came from
  std::vector<std::string> overrides;  // --set assignments applied to it, in order
  std::string effective_toml;          // the file's table with the overrides applied (TOML)
  std::string name;
  std::uint64_t seed = 1;    // projectile placement (the generator has its own seed)
  Material material;
  Effects effects;
  std::string walls = "auto";  // none | floor | box | auto (box for a cake, floor for a cake ensemble)
  std::string sample_file;                  // either a file ...
  std::optional<GeneratorOptions> generator;  // ... or a generator
  ProjectileSpec projectiles;
  int members = 1;           // ensemble members advanced together, without interacting
  double member_spacing_m = 0.0;  // between members along x (0: the sample's extent plus 10 r)
  double dt_s = 0.0;
  std::int64_t steps = 0;
  int output_every = 0;
  std::string backend = "reference";
};

class Reader;
// A sample named by a file or by generator options: the keys file | generator, n, base_um, seed,
// migration under `prefix` ("sample." in scenes), and with `generator_cuts` height_um, slice_top and
// cut_sphere_um as `dustagg generate` has them (sweeps cut their targets themselves); a relative file is
// relative to `dir`. Every key a generator does not use is an error naming it.
struct SampleSpec {
  std::string file;
  std::optional<GeneratorOptions> generator;
};
// A file must exist unless file_must_exist is false (a sweep's worker, which reads only its own target).
SampleSpec read_sample_spec(const Reader& r, const std::string& prefix, const Material& mat, const std::filesystem::path& dir,
                            bool generator_cuts = false, bool file_must_exist = true);

// Reads and validates a scene; overrides are "section.key=value" with a TOML value, applied before
// validation (so they are checked like the file). Throws std::runtime_error("scene 'F': ...").
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// The particles of one member: the sample (as stored or generated with seed + member) plus the
// projectiles (placed with the scene seed + member), falling along -y.
Particles build_member(const Scene& scene, int member);

// The walls the scene asks for around a member's sample (physics.md §7.2, §10.11).
std::vector<Wall> scene_walls(const Scene& scene, const Sample& sample);

// An ensemble: every member side by side along x, far enough apart never to touch, in one particle
// set; member m holds particles [first[m], first[m + 1]). Member 0 is exactly build_member(scene, 0).
struct Ensemble {
  Particles particles;
  std::vector<std::size_t> first;
  std::vector<Wall> walls;  // shared by every member: only a floor when there are several
  // A sample starts at rest: the largest speed a sample file held (a frame of a trajectory), not used.
  double unused_sample_speed_m_s = 0.0;
};
Ensemble build_ensemble(const Scene& scene);

// Each particle's member, as the engine's particle groups (EngineConfig::particle_group): then no
// contact can join two members even if an ejected monomer flies from one into the other's region.
// Empty for a single member.
std::vector<int> member_groups(const Ensemble& ensemble);

}  // namespace dustagg
