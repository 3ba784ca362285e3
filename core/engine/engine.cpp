#include "engine/engine.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "physics/characteristic.hpp"

namespace dustagg {

namespace {
const std::pair<const char*, DampingModel> damping_models[] = {
    {"viscoelastic", DampingModel::viscoelastic}, {"constant", DampingModel::constant}, {"none", DampingModel::none}};
}  // namespace

const std::set<std::string>& damping_model_names() {
  static const std::set<std::string> names = [] {
    std::set<std::string> out;
    for (const auto& [name, model] : damping_models) out.insert(name);
    return out;
  }();
  return names;
}

std::string name_of(DampingModel model) {
  for (const auto& [name, m] : damping_models)
    if (m == model) return name;
  throw std::invalid_argument("unknown damping model");
}

DampingModel damping_model_named(const std::string& name) {
  for (const auto& [n, model] : damping_models)
    if (name == n) return model;
  std::string choices;
  for (const auto& [n, model] : damping_models) choices += (choices.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument(fmt::format("unknown damping model '{}' (one of: {})", name, choices));
}

void validate(const EngineConfig& config, std::size_t n_particles) {
  const CharacteristicScales scales = characteristic_scales(config.material);
  if (!std::isfinite(config.dt_s) || config.dt_s <= 0.0)
    throw std::invalid_argument(fmt::format("dt must be a positive number of seconds, got {}", config.dt_s));
  if (config.dt_s > scales.dt_max_s && !config.numerics.allow_dt_above_limit)
    throw std::invalid_argument(fmt::format(
        "dt = {:.4g} s is above the stability limit 0.05 P_s = {:.4g} s of this material", config.dt_s,
        scales.dt_max_s));
  if (config.numerics.jkr_newton_iterations < 0 || !(config.numerics.skin_radii >= 0.0 && config.numerics.skin_radii <= 1.0))
    throw std::invalid_argument("numerics: Newton iterations must be >= 0 and the skin within [0, 1] radii");
  if (config.max_contacts_per_particle < 1)
    throw std::invalid_argument("max_contacts_per_particle must be at least 1");
  for (std::size_t w = 0; w < config.walls.size(); ++w) {
    const Wall& wall = config.walls[w];
    if (!wall.point_m.allFinite() || !wall.normal.allFinite() || std::fabs(wall.normal.norm() - 1.0) > 1e-12 ||
        std::isnan(wall.top_y_m))
      throw std::invalid_argument(fmt::format("wall {} needs a finite point and a unit normal", w));
  }
  if (!config.particle_group.empty() && config.particle_group.size() != n_particles)
    throw std::invalid_argument(fmt::format("particle_group has {} entries for {} particles", config.particle_group.size(), n_particles));
  for (int g : config.particle_group)
    if (g < 0) throw std::invalid_argument(fmt::format("particle groups must be >= 0, got {}", g));
}

int group_count(const EngineConfig& config) {
  return config.particle_group.empty() ? 1 : 1 + *std::max_element(config.particle_group.begin(), config.particle_group.end());
}

void check_ledgers(const EngineState& state, const EngineConfig& config) {
  const int groups = group_count(config);
  if (state.ledgers.size() < static_cast<std::size_t>(groups))
    throw std::invalid_argument(fmt::format("state has {} energy ledgers for {} particle groups", state.ledgers.size(), groups));
}

ContactLaw engine_sphere_law(const EngineConfig& config) {
  ContactLaw law = sphere_sphere_law(config.material);
  law.newton_iterations = config.numerics.jkr_newton_iterations;
  return law;
}

ContactLaw engine_wall_law(const EngineConfig& config) {
  ContactLaw law = sphere_wall_law(config.material);
  law.newton_iterations = config.numerics.jkr_newton_iterations;
  return law;
}

Observation observation_of(const EngineState& s, std::size_t walls) {
  Observation o;
  o.step = s.step;
  o.particles = s.particles;
  for (const ContactRecord& c : s.contacts) o.contacts.emplace_back(c.i, c.j);
  o.wall_bits.assign(s.particles.size(), 0);
  for (std::size_t p = 0; p < s.particles.size(); ++p)
    for (std::size_t w = 0; w < walls; ++w) o.wall_bits[p] |= int(s.wall_contacts[p * walls + w].active) << w;
  return o;
}

EngineState select_particles(const EngineState& s, const std::vector<char>& keep, std::size_t walls) {
  const std::vector<int> new_index = kept_numbering(keep, s.particles.size());
  EngineState out;
  out.step = s.step;
  out.ledgers = s.ledgers;  // the groups stay (some may be left without particles)
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    if (new_index[p] < 0) continue;
    out.particles.add_copy_of(s.particles, p);
    out.force_N.push_back(s.force_N[p]);
    out.torque_Nm.push_back(s.torque_Nm[p]);
    for (std::size_t w = 0; w < walls; ++w) out.wall_contacts.push_back(s.wall_contacts[p * walls + w]);
  }
  for (ContactRecord c : s.contacts) {
    if (new_index[c.i] < 0 || new_index[c.j] < 0) continue;
    c.i = new_index[c.i], c.j = new_index[c.j];
    out.contacts.push_back(c);
  }
  return out;
}

std::vector<int> kept_numbering(const std::vector<char>& keep, std::size_t n_particles) {
  if (keep.size() != n_particles)
    throw std::invalid_argument(fmt::format("a selection of particles has {} entries for {} particles", keep.size(), n_particles));
  std::vector<int> index(n_particles, -1);
  int kept = 0;
  for (std::size_t p = 0; p < n_particles; ++p)
    if (keep[p]) index[p] = kept++;
  return index;
}

std::vector<int> kept_entries(const std::vector<int>& values, const std::vector<char>& keep) {
  std::vector<int> out;
  for (std::size_t p = 0; p < values.size(); ++p)
    if (keep.at(p)) out.push_back(values[p]);
  return out;
}

std::string cut_contacts_message(std::size_t cut) {
  return fmt::format("cannot remove these particles: {} contacts join them to particles that stay (remove whole fragments)", cut);
}

Observation Engine::observe() const {
  const EngineState s = state();
  return observation_of(s, s.particles.size() > 0 ? s.wall_contacts.size() / s.particles.size() : 0);
}

EngineMemoryError::EngineMemoryError(const std::string& message, std::size_t bytes) : std::runtime_error(message), bytes_asked(bytes) {}

std::string storage_failure_message(const std::string& engine, std::size_t particles, std::size_t bytes, const std::string& reason) {
  return fmt::format("the {} engine cannot hold {} particles: its storage needs about {:.3g} GB ({}); run fewer particles at "
                     "once (a smaller sample, fewer members per launch) or on a device with more memory",
                     engine, particles, static_cast<double>(bytes) / 1e9, reason);
}

NonFiniteState::NonFiniteState(std::size_t particle_index, std::int64_t step_index)
    : std::runtime_error(fmt::format("non-finite position or velocity of particle {} at step {}",
                                     particle_index, step_index)),
      particle(particle_index),
      step(step_index) {}

}  // namespace dustagg
