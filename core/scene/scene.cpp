#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <fmt/format.h>
#include <map>
#include <set>
#include <stdexcept>

#include "experiments/cake_walls.hpp"
#include "generators/random.hpp"
#include "io/sample_io.hpp"
#include "material/material_file.hpp"
#include "physics/characteristic.hpp"
#include "scene/toml_reader.hpp"

namespace dustagg {
namespace {

// The keys each table may hold; anything else is an error, never silently ignored.
const TomlSchema schema{
    {"", {"name", "seed", "material", "effects", "sample", "projectiles", "ensemble", "run"}},
    {"ensemble", {"members", "spacing_um"}},
    {"material", {"file"}},
    {"effects", {"damping", "rolling", "sliding", "twisting", "walls"}},
    {"sample", {"file", "generator", "n", "base_um", "seed", "migration", "height_um", "slice_top", "cut_sphere_um"}},
    {"projectiles", {"count", "speed_m_s", "gap_um"}},
    {"run", {"dt_s", "steps", "output_every", "backend"}},
};

}  // namespace

SampleSpec read_sample_spec(const Reader& r, const std::string& prefix, const Material& mat, const std::filesystem::path& dir,
                            bool generator_cuts, bool file_must_exist) {
  const auto key = [&](const char* name) { return prefix + name; };
  std::vector<const char*> generator_keys{"n", "base_um", "seed", "migration"};
  if (generator_cuts) generator_keys.insert(generator_keys.end(), {"height_um", "slice_top", "cut_sphere_um"});
  SampleSpec out;
  const bool from_file = r.find(key("file")) != nullptr, from_generator = r.find(key("generator")) != nullptr;
  if (from_file == from_generator)
    throw SceneError(fmt::format("give exactly one of '{}' and '{}'", r.label(key("file")), r.label(key("generator"))));
  if (from_file) {
    for (const char* name : generator_keys)
      if (r.find(key(name))) throw SceneError(fmt::format("'{}' belongs to a generator, not to a sample file", r.label(key(name))));
    const std::string file = r.choice(key("file"), std::nullopt, {});
    out.file = std::filesystem::path(file).is_absolute() ? file : (dir / file).string();
    if (file_must_exist && !std::filesystem::exists(out.file)) throw SceneError(fmt::format("'{}' = '{}': no such file", r.label(key("file")), out.file));
    return out;
  }
  const auto& kinds = generator_kinds();
  GeneratorOptions g;
  g.kind = r.choice(key("generator"), std::nullopt, std::set<std::string>(kinds.begin(), kinds.end()));
  const bool by_height = generator_cuts && r.find(key("height_um"));
  g.n = r.integer(key("n"), by_height ? std::optional<std::int64_t>(0) : std::nullopt, 1, 100'000'000);
  const std::vector<double> base = r.pair(key("base_um"), {100.0, 100.0}, 1e-3, 1e6, "um");
  g.base_x_m = base[0] * 1e-6, g.base_z_m = base[1] * 1e-6;
  g.seed = static_cast<std::uint64_t>(r.integer(key("seed"), 1, 0, std::numeric_limits<std::int64_t>::max()));
  const std::string migration = r.choice(key("migration"), "random", {"random", "closest", "interior"});
  g.migration = migration == "closest" ? MigrationChoice::closest : migration == "interior" ? MigrationChoice::interior : MigrationChoice::random;
  if (generator_cuts) {
    g.target_height_m = 1e-6 * r.number(key("height_um"), 0.0, 0.0, 1e6, "um");
    g.slice_top_fraction = r.number(key("slice_top"), 0.0, 0.0, 1.0, "fraction of the height");
    g.cut_sphere_radius_m = 1e-6 * r.number(key("cut_sphere_um"), 0.0, 0.0, 1e6, "um");
  }
  std::vector<std::string> given;
  for (const char* name : generator_keys)
    if (r.find(key(name))) given.emplace_back(name);
  try {
    check_options_given(g, given);
    validate(g, mat);
  } catch (const GeneratorOptionError& e) {
    throw SceneError(fmt::format("'{}' {}", r.label(key(e.key.c_str())), e.what()));
  }
  out.generator = g;
  return out;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    if (!std::filesystem::exists(path)) throw SceneError("no such file");
    toml::table root = parse_toml_file(path);
    for (const std::string& o : overrides) apply_override(root, o);
    check_keys(root, "", schema);
    const Reader r(root);
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    const auto relative = [&](const std::string& file) { return std::filesystem::path(file).is_absolute() ? file : (dir / file).string(); };

    Scene s;
    s.source = path;
    s.overrides = overrides;
    std::ostringstream effective;
    effective << root;
    s.effective_toml = effective.str();
    s.name = r.choice("name", std::filesystem::path(path).stem().string(), {});
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
    s.material = r.find("material.file") ? load_material_file(relative(r.choice("material.file", std::nullopt, {}))) : silicate();

    s.effects.damping = damping_model_named(r.choice("effects.damping", "viscoelastic", damping_model_names()));
    s.effects.rolling = r.boolean("effects.rolling", true);
    s.effects.sliding = r.boolean("effects.sliding", true);
    s.effects.twisting = r.boolean("effects.twisting", true);
    s.walls = r.choice("effects.walls", "auto", {"auto", "none", "floor", "box"});

    const SampleSpec sample = read_sample_spec(r, "sample.", s.material, dir, /*generator_cuts=*/true);
    s.sample_file = sample.file;
    s.generator = sample.generator;

    s.projectiles.count = static_cast<int>(r.integer("projectiles.count", 0, 0, 1'000'000));
    if (s.projectiles.count > 0) {
      s.projectiles.speed_m_s = r.number("projectiles.speed_m_s", std::nullopt, 1e-9, 1e4, "m/s, > 0");
      const std::vector<double> gap = r.pair("projectiles.gap_um", {0.0, 1.0}, 0.0, 1e6, "um");
      if (gap[1] < gap[0]) throw SceneError("'projectiles.gap_um' must be [lower, upper] with lower <= upper");
      s.projectiles.gap_min_m = gap[0] * 1e-6, s.projectiles.gap_max_m = gap[1] * 1e-6;
    }

    s.members = static_cast<int>(r.integer("ensemble.members", 1, 1, 100000));
    s.member_spacing_m = 1e-6 * r.number("ensemble.spacing_um", 0.0, 0.0, 1e9, "um, 0 = automatic");
    if (s.walls == "box" && s.members > 1)
      throw SceneError("'effects.walls' = 'box' cannot hold several members: side walls are infinite planes (use 'floor')");

    const CharacteristicScales scales = characteristic_scales(s.material);
    s.dt_s = r.number("run.dt_s", scales.dt_default_s, 1e-18, scales.dt_max_s, "s, at most 0.05 P_s of the material");
    s.steps = r.integer("run.steps", std::nullopt, 1, std::int64_t{1} << 40);
    s.output_every = static_cast<int>(r.integer("run.output_every", std::max<std::int64_t>(1, s.steps / 100), 1, 1 << 30));
    s.backend = r.choice("run.backend", "reference", {});
    return s;
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("scene '{}': {}", path, e.what()));
  }
}

namespace {

// The sample of one member: generated with the generator's seed + member, or the scene's file.
Sample member_sample(const Scene& scene, int member) {
  if (!scene.generator) return read_sample_for_run(scene.sample_file, scene.material);
  GeneratorOptions generator = *scene.generator;
  generator.seed += static_cast<std::uint64_t>(member);
  return generate(generator, scene.material);
}

// The sample's monomers at rest plus the member's projectiles.
Particles with_projectiles(const Scene& scene, const Sample& sample, int member) {
  Particles p;
  for (const Vec3& x : sample.position_m) p.add(x, Vec3::Zero());
  if (scene.projectiles.count == 0) return p;
  // Projectiles: uniform over the sample's footprint (x, z) shrunk by 2r, each starting gap_min..gap_max
  // above the highest monomer under its fall line (2r wide), at least 2.05 r from every monomer, moving -y.
  const double r = scene.material.radius_m;
  Vec3 lo = sample.position_m.front(), hi = lo;
  for (const Vec3& x : sample.position_m) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  Random rng(scene.seed + static_cast<std::uint64_t>(member));
  for (int added = 0, attempts = 0; added < scene.projectiles.count; ++attempts) {
    if (attempts > 1000 * scene.projectiles.count)
      throw std::runtime_error(fmt::format("scene '{}': no free place for projectile {} above the sample", scene.source, added));
    const double x = rng.uniform(lo.x() + 2 * r, std::max(lo.x() + 2 * r, hi.x() - 2 * r));
    const double z = rng.uniform(lo.z() + 2 * r, std::max(lo.z() + 2 * r, hi.z() - 2 * r));
    double column_top = -1e300;
    for (const Vec3& c : sample.position_m)
      if (std::hypot(c.x() - x, c.z() - z) < 2 * r) column_top = std::max(column_top, c.y());
    if (column_top == -1e300) continue;  // a gap in the sample: draw again
    const Vec3 start(x, column_top + 2.05 * r + rng.uniform(scene.projectiles.gap_min_m, scene.projectiles.gap_max_m), z);
    bool free = true;
    for (const Vec3& other : p.position_m) free = free && (other - start).norm() > 2.05 * r;
    if (!free) continue;
    p.add(start, Vec3(0.0, -scene.projectiles.speed_m_s, 0.0));
    ++added;
  }
  return p;
}

}  // namespace

std::vector<Wall> scene_walls(const Scene& scene, const Sample& sample) {
  const bool cake = sample.floor_y_m.has_value();
  const std::string kind = scene.walls != "auto" ? scene.walls : !cake ? "none" : scene.members > 1 ? "floor" : "box";
  if (kind == "none") return {};
  if (!cake) throw std::runtime_error(fmt::format("scene '{}': 'effects.walls' = '{}' needs a cake (a sample with a floor)",
                                                  scene.source, kind));
  CakeWallOptions options;
  options.sides = kind == "box";
  return cake_walls(sample.position_m, *sample.floor_y_m, scene.material.radius_m, options).walls;
}

Particles build_member(const Scene& scene, int member) { return with_projectiles(scene, member_sample(scene, member), member); }

Ensemble build_ensemble(const Scene& scene) {
  // A sample file is the same for every member: read it once.
  const std::optional<Sample> shared = scene.generator ? std::nullopt : std::optional<Sample>(read_sample_for_run(scene.sample_file, scene.material));
  Ensemble e;
  double offset = 0.0, previous_right = 0.0;
  for (int m = 0; m < scene.members; ++m) {
    Particles member = with_projectiles(scene, shared ? *shared : member_sample(scene, m), m);
    double left = member.position_m.front().x(), right = left;
    for (const Vec3& x : member.position_m) left = std::min(left, x.x()), right = std::max(right, x.x());
    // Members sit side by side along x with a gap of 10 r at least (or the scene's spacing), so no
    // contact between them can form: the hashed cell list keeps them in separate cells.
    if (m > 0) offset = scene.member_spacing_m > 0.0 ? m * scene.member_spacing_m : previous_right + 10.0 * scene.material.radius_m - left;
    if (m > 0 && scene.member_spacing_m > 0.0 && left + offset < previous_right + 4.0 * scene.material.radius_m)
      throw std::runtime_error(fmt::format("scene '{}': 'ensemble.spacing_um' is too small for members this wide", scene.source));
    e.first.push_back(e.particles.size());
    for (std::size_t i = 0; i < member.size(); ++i)
      e.particles.add(member.position_m[i] + Vec3(offset, 0.0, 0.0), member.velocity_m_s[i], member.angular_velocity_rad_s[i]);
    previous_right = right + offset;
  }
  e.first.push_back(e.particles.size());
  e.walls = scene_walls(scene, shared ? *shared : member_sample(scene, 0));
  if (shared)
    for (const Vec3& v : shared->velocity_m_s) e.unused_sample_speed_m_s = std::max(e.unused_sample_speed_m_s, v.norm());
  return e;
}

std::vector<int> member_groups(const Ensemble& ensemble) {
  std::vector<int> group;
  if (ensemble.first.size() <= 2) return group;
  for (std::size_t m = 0; m + 1 < ensemble.first.size(); ++m)
    group.insert(group.end(), ensemble.first[m + 1] - ensemble.first[m], static_cast<int>(m));
  return group;
}

}  // namespace dustagg
