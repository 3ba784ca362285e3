#include "erosion/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "generators/generators.hpp"
#include "io/sample_io.hpp"
#include "material/material_file.hpp"
#include "physics/characteristic.hpp"
#include "scene/toml_reader.hpp"

namespace dustagg {

namespace {
// Projectiles larger than 10 % of a target are fragmentation, not erosion (physics.md §7).
bool too_large_for(std::size_t n_target, int projectile_size) { return 10 * static_cast<std::size_t>(projectile_size) > n_target; }
}  // namespace
namespace {

const TomlSchema sweep_schema{
    {"", {"name", "protocol", "targets", "variants", "velocities_m_s", "projectile_sizes", "seeds", "projectiles",
          "barrages", "size_threshold", "material", "effects", "placement", "run"}},
    {"material", {"file"}},
    {"effects", {"rolling", "sliding", "twisting"}},
    {"placement", {"edge_margin_um", "injection_um", "impact_parameter", "min_vertical"}},
    {"run", {"dt_s", "backend", "max_duration_s", "quiet_time_s", "check_every_s", "members_per_launch", "fit_unresolved"}},
};
const std::set<std::string> target_keys{"name", "file", "generator", "n", "base_um", "seed", "migration", "cut_sphere_um"};
const std::set<std::string> variant_keys{"name", "damping", "constant_damping_g_s", "viscoelastic_time_s"};

// Each element of an array of tables ([[targets]], [[variants]]) with its allowed keys.
const toml::array& table_array(const toml::table& root, const std::string& key, const std::set<std::string>& allowed,
                               bool required) {
  static const toml::array empty;
  const toml::node* node = root.get(key);
  if (!node) {
    if (required) throw SceneError(fmt::format("missing '[[{}]]' (at least one)", key));
    return empty;
  }
  const toml::array* array = node->as_array();
  if (!array || !array->is_array_of_tables()) throw SceneError(fmt::format("'{}' must be an array of tables ([[{}]])", key, key));
  if (required && array->empty()) throw SceneError(fmt::format("'{}' is empty", key));
  for (std::size_t k = 0; k < array->size(); ++k)
    for (const auto& [name, value] : *array->at(k).as_table())
      if (!allowed.count(std::string(name.str())))
        throw SceneError(fmt::format("unknown key '{}[{}].{}' (allowed here: {})", key, k, std::string(name.str()), joined(allowed)));
  return *array;
}

template <class T>
std::vector<T> number_list(const Reader& r, const std::string& path, double lo, double hi, const char* what) {
  const toml::node* node = r.find(path);
  if (!node) throw SceneError(fmt::format("missing key '{}' ({})", path, what));
  const toml::array* array = node->as_array();
  if (!array) throw SceneError(fmt::format("'{}' must be a list ({})", path, what));
  if (array->empty()) throw SceneError(fmt::format("'{}' is empty: give at least one value ({})", path, what));
  std::vector<T> out;
  for (const toml::node& item : *array) {
    const auto v = item.value<double>();
    if (!v || !std::isfinite(*v) || *v < lo || *v > hi || (std::is_integral<T>::value && std::floor(*v) != *v))
      throw SceneError(fmt::format("'{}' holds {}: each value must be in [{}, {}] ({})", path,
                                   v ? fmt::format("{}", *v) : std::string("a non-number"), lo, hi, what));
    out.push_back(static_cast<T>(*v));
  }
  return out;
}

// FNV-1a: a stable seed from a run's id.
std::uint64_t stable_hash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string file_safe(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s;
}

}  // namespace

Sweep load_sweep(const std::string& path, const std::string& base_dir, bool read_targets) {
  try {
    if (!std::filesystem::exists(path)) throw SceneError("no such file");
    const toml::table root = parse_toml_file(path);
    check_keys(root, "", sweep_schema);
    const Reader r(root);
    const std::filesystem::path dir = base_dir.empty() ? std::filesystem::path(path).parent_path() : std::filesystem::path(base_dir);
    Sweep s;
    s.source = path;
    s.name = r.choice("name", std::filesystem::path(path).stem().string(), {});
    s.protocol = protocol_from_name(r.choice("protocol", std::nullopt, {"cake_normal", "cake_random", "aggregate"}));
    const bool cake = s.protocol != ErosionProtocol::aggregate;
    Material material = silicate();
    if (r.find("material.file")) {
      const std::string file = r.choice("material.file", std::nullopt, {});
      material = load_material_file(std::filesystem::path(file).is_absolute() ? file : (dir / file).string());
    }
    Effects effects;
    effects.rolling = r.boolean("effects.rolling", true);
    effects.sliding = r.boolean("effects.sliding", true);
    effects.twisting = r.boolean("effects.twisting", true);

    const toml::array& targets = table_array(root, "targets", target_keys, true);
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const Reader t(*targets.at(k).as_table(), fmt::format("targets[{}].", k));
      SweepTarget target;
      target.name = t.choice("name", fmt::format("target{}", k), {});
      target.sample = read_sample_spec(t, "", material, dir, false, read_targets);
      target.cut_sphere_m = 1e-6 * t.number("cut_sphere_um", 0.0, 0.0, 1e6, "um, 0 = keep all");
      if (cake && target.sample.generator && target.sample.generator->kind != "rbd")
        throw SceneError(fmt::format("'targets[{}].generator' = '{}': protocol '{}' needs a cake (rbd)", k,
                                     target.sample.generator->kind, protocol_name(s.protocol)));
      if (!cake && target.sample.generator && target.sample.generator->kind == "rbd")
        throw SceneError(fmt::format("'targets[{}].generator' = 'rbd': protocol 'aggregate' needs an aggregate", k));
      s.targets.push_back(target);
    }
    const toml::array& variants = table_array(root, "variants", variant_keys, false);
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const Reader v(*variants.at(k).as_table(), fmt::format("variants[{}].", k));
      SweepVariant variant{v.choice("name", fmt::format("variant{}", k), {}), effects, material};
      variant.effects.damping = damping_model_named(v.choice("damping", "viscoelastic", damping_model_names()));
      // g/s in the file (the paper's unit), kg/s inside.
      variant.material.constant_damping_kg_s = 1e-3 * v.number("constant_damping_g_s", material.constant_damping_kg_s * 1e3, 0.0, 1e3, "g/s");
      variant.material.viscoelastic_time_s = v.number("viscoelastic_time_s", material.viscoelastic_time_s, 0.0, 1e-6, "s");
      s.variants.push_back(variant);
    }
    if (s.variants.empty()) s.variants.push_back({"viscoelastic", effects, material});
    for (std::size_t a = 0; a < s.variants.size(); ++a)
      for (std::size_t b = a + 1; b < s.variants.size(); ++b)
        if (s.variants[a].name == s.variants[b].name) throw SceneError(fmt::format("two variants are named '{}'", s.variants[a].name));
    for (std::size_t a = 0; a < s.targets.size(); ++a)
      for (std::size_t b = a + 1; b < s.targets.size(); ++b)
        if (s.targets[a].name == s.targets[b].name) throw SceneError(fmt::format("two targets are named '{}'", s.targets[a].name));

    s.velocities_m_s = number_list<double>(r, "velocities_m_s", 1e-6, 1e4, "impact speeds in m/s, > 0");
    s.projectile_sizes = r.find("projectile_sizes") ? number_list<int>(r, "projectile_sizes", 1, 1e6, "monomers per projectile")
                                                    : std::vector<int>{1};
    if (cake)
      for (int n : s.projectile_sizes)
        if (n != 1) throw SceneError(fmt::format("'projectile_sizes' holds {}: cake protocols shoot single monomers", n));
    if (r.find("seeds") && r.find("seeds")->is_array()) {
      s.seeds = number_list<int>(r, "seeds", 1, 1e9, "seed numbers, each >= 1");
    } else {
      s.seeds.clear();
      for (int k = 1; k <= r.integer("seeds", 1, 1, 100000); ++k) s.seeds.push_back(k);
    }
    s.projectiles = static_cast<int>(r.integer("projectiles", 100, 1, 1000000));
    s.barrages = static_cast<int>(r.integer("barrages", 1, 1, 100000));
    s.size_threshold = static_cast<int>(r.integer("size_threshold", 10, 1, 1000000000));

    s.placement.protocol = s.protocol;
    s.placement.edge_margin_m = 1e-6 * r.number("placement.edge_margin_um", 5.0, 0.0, 1e6, "um");
    s.placement.injection_m = 1e-6 * r.number("placement.injection_um", 5.0, 0.0, 1e6, "um");
    s.placement.impact_rule = r.choice("placement.impact_parameter", "sqrt", {"sqrt", "cbrt"}) == "sqrt" ? ImpactRule::sqrt_u : ImpactRule::cbrt_u;
    s.placement.min_vertical = r.number("placement.min_vertical", 0.17, 0.0, 0.99, "|d_y| of random directions");

    const CharacteristicScales scales = characteristic_scales(material);
    s.dt_s = r.number("run.dt_s", scales.dt_default_s, 1e-18, scales.dt_max_s, "s, at most 0.05 P_s of the material");
    s.backend = r.choice("run.backend", "", {});
    s.stopping.max_duration_s = r.number("run.max_duration_s", 0.0, 0.0, 1.0, "s, 0 = the protocol's duration");
    s.stopping.quiet_time_s = r.number("run.quiet_time_s", 5e-6, 0.0, 1.0, "s");
    s.stopping.check_every_s = r.number("run.check_every_s", 1e-7, s.dt_s, 1.0, "s, at least one step");
    s.members_per_launch = static_cast<int>(r.integer("run.members_per_launch", 1, 1, 100000));
    s.fit_unresolved = r.boolean("run.fit_unresolved", false);

    // Refused up front, on the target's nominal size (sweep_target_sample checks it again as cut).
    for (std::size_t k = 0; k < s.targets.size() && read_targets; ++k) {
      const SweepTarget& t = s.targets[k];
      const std::size_t n_target = t.sample.generator ? static_cast<std::size_t>(t.sample.generator->n)
                                                      : read_sample_for_run(t.sample.file, material).position_m.size();
      for (int n : s.projectile_sizes)
        if (too_large_for(n_target, n))
          throw SceneError(fmt::format("projectiles of {} monomers are larger than 10 % of target '{}' ({} monomers)", n, t.name, n_target));
    }
    return s;
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("sweep '{}': {}", path, e.what()));
  }
}

std::vector<SweepRun> sweep_runs(const Sweep& s) {
  std::vector<SweepRun> out;
  for (std::size_t t = 0; t < s.targets.size(); ++t)
    for (std::size_t v = 0; v < s.variants.size(); ++v)
      for (double speed : s.velocities_m_s)
        for (int size : s.projectile_sizes)
          for (int seed : s.seeds) {
            SweepRun run;
            run.target = static_cast<int>(t), run.variant = static_cast<int>(v), run.seed = seed;
            run.speed_m_s = speed, run.projectile_size = size;
            run.id = file_safe(fmt::format("{}-{}-v{:g}-N{}-s{}", s.targets[t].name, s.variants[v].name, speed, size, seed));
            run.projectile_seed = stable_hash(run.id);
            out.push_back(run);
          }
  return out;
}

Sample sweep_target_sample(const Sweep& s, const SweepRun& run) {
  const SweepTarget& t = s.targets[run.target];
  const Material& mat = s.variants[run.variant].material;
  Sample sample;
  if (t.sample.generator) {
    GeneratorOptions g = *t.sample.generator;
    g.seed += static_cast<std::uint64_t>(run.seed - 1);
    sample = generate(g, mat);
  } else {
    sample = read_sample_for_run(t.sample.file, mat);
  }
  keep_largest_component(sample, mat);
  if (t.cut_sphere_m > 0.0) cut_sphere(sample, mat, t.cut_sphere_m);
  const int largest = *std::max_element(s.projectile_sizes.begin(), s.projectile_sizes.end());
  if (too_large_for(sample.position_m.size(), largest))  // on the target as cut
    throw SceneError(fmt::format("target '{}' (seed {}) keeps {} monomers{}: too few for projectiles of {} (at most 10 % of the target)",
                                 t.name, run.seed, sample.position_m.size(),
                                 t.cut_sphere_m > 0.0 ? fmt::format(" within its cut_sphere_um = {:g}", t.cut_sphere_m * 1e6) : "",
                                 largest));
  return sample;
}

}  // namespace dustagg
