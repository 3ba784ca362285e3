#include "reference/reference_engine.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "physics/contact_energies.hpp"
#include "physics/verlet.hpp"
#include "reference/cell_list.hpp"

namespace dustagg::reference {

ReferenceEngine::ReferenceEngine(const EngineConfig& config, Particles initial)
    : config_(config),
      law_(engine_sphere_law(config)),
      monomer_(make_monomer(config.material)),
      particles_(std::move(initial)),
      wall_law_(engine_wall_law(config)) {
  validate(config_, particles_.size());
  ledgers_.assign(group_count(config_), EnergyLedger());
  wall_contacts_.assign(particles_.size() * config_.walls.size(), WallContact());
  position_old_m_ = particles_.position_m;
  const std::size_t n = particles_.size();
  force_N_.assign(n, Vec3::Zero());
  torque_Nm_.assign(n, Vec3::Zero());
  force_old_N_.assign(n, Vec3::Zero());
  torque_old_Nm_.assign(n, Vec3::Zero());
  for (const auto& [i, j] : pairs_within(particles_.position_m, 2.0 * monomer_.radius_m, config_.particle_group)) {
    const double compression = 2.0 * monomer_.radius_m - (particles_.position_m[i] - particles_.position_m[j]).norm();
    contacts_.push_back(make_contact(i, j, compression));
  }
  check_capacity();
  compute_forces(true);
}

Contact ReferenceEngine::make_contact(int i, int j, double compression_old_m) const {
  const Vec3 normal = (particles_.position_m[i] - particles_.position_m[j]).normalized();
  Contact c;
  c.i = i;
  c.j = j;
  // Initial pointers n1 = -nc, n2 = +nc (physics.md §2.4), stored in the body frames.
  c.tangential = new_contact_history(particles_.orientation[i], particles_.orientation[j], normal);
  c.normal_old = normal;
  c.compression_old_m = compression_old_m;
  c.is_new = false;
  c.damping_force_old_N = 0.0;
  return c;
}

void ReferenceEngine::step() {
  const VerletFactors verlet = verlet_factors(config_.dt_s, monomer_.mass_kg, monomer_.inertia_kg_m2);
  force_old_N_ = force_N_;
  torque_old_Nm_ = torque_Nm_;
  position_old_m_ = particles_.position_m;

  // 1. Predictor and 2. exact rotation (physics/verlet.hpp).
  for (std::size_t p = 0; p < particles_.size(); ++p) {
    particles_.position_m[p] =
        predicted_position_m(particles_.position_m[p], particles_.velocity_m_s[p], force_old_N_[p], verlet);
    particles_.orientation[p] =
        rotated_orientation(particles_.orientation[p], particles_.angular_velocity_rad_s[p], torque_old_Nm_[p], verlet);
  }
  // 3. Contact update, 4. forces.
  update_contacts();
  compute_forces(false);
  // 5. Corrector.
  for (std::size_t p = 0; p < particles_.size(); ++p) {
    particles_.velocity_m_s[p] =
        corrected_velocity(particles_.velocity_m_s[p], force_old_N_[p], force_N_[p], verlet.velocity_per_force_m_s_N);
    particles_.angular_velocity_rad_s[p] = corrected_velocity(particles_.angular_velocity_rad_s[p], torque_old_Nm_[p],
                                                              torque_Nm_[p], verlet.spin_per_torque_rad_s_Nm);
  }
  ++step_count_;
  check_finite();
}

void ReferenceEngine::update_contacts() {
  const double contact_distance = 2.0 * monomer_.radius_m;
  std::vector<Contact> kept;
  kept.reserve(contacts_.size());
  for (const Contact& c : contacts_) {
    const double compression = contact_distance - (particles_.position_m[c.i] - particles_.position_m[c.j]).norm();
    if (jkr_contact_breaks(law_, compression)) book_broken_contact(c);
    else kept.push_back(c);
  }
  // New contacts for touching pairs, merged in (i, j) order so the list stays sorted.
  std::vector<Contact> merged;
  merged.reserve(kept.size());
  auto old = kept.begin();
  for (const auto& [i, j] : pairs_within(particles_.position_m, contact_distance, config_.particle_group)) {
    for (; old != kept.end() && std::make_pair(old->i, old->j) < std::make_pair(i, j); ++old) merged.push_back(*old);
    if (old != kept.end() && old->i == i && old->j == j) continue;
    // The surfaces touched during this step. The damping rate of the first evaluation counts from
    // delta_old = 0 (physics.md §4a); the damping work counts from the true compression at the start
    // of the step (negative: a gap), the displacement the Verlet step applies.
    Contact created = make_contact(i, j, contact_distance - (position_old_m_[i] - position_old_m_[j]).norm());
    created.is_new = true;
    merged.push_back(created);
    ledger_of(i).dissipated_contact_J += contact_making_J(law_);  // the JKR hysteresis (physics.md §2.4)
  }
  merged.insert(merged.end(), old, kept.end());
  contacts_ = std::move(merged);
  check_capacity();
}

void ReferenceEngine::book_broken_contact(const Contact& c) {
  // The JKR potential at the pull-off point leaves with the contact (physics.md §2.4).
  const Vec3 separation = particles_.position_m[c.i] - particles_.position_m[c.j];
  const double compression = 2.0 * monomer_.radius_m - separation.norm();
  // The tangential springs vanish too (contact_interaction.hpp: broken_spring_loss).
  Contact at_end = c;
  const SpringEnergies springs = broken_spring_loss(c.springs_old, tangential(at_end, separation.normalized(), separation.norm(), false));
  add_breaking_energies(ledger_of(c.i), contact_breaking_J(law_),
                        broken_damping_work_J(c.damping_force_old_N, compression, c.compression_old_m), springs);
}

TangentialInteraction ReferenceEngine::tangential(Contact& c, const Vec3& normal, double distance_m,
                                                  bool first_evaluation) const {
  const Effects& fx = config_.effects;
  const SpinState spin{particles_.angular_velocity_rad_s[c.i], particles_.angular_velocity_rad_s[c.j],
                       torque_old_Nm_[c.i], torque_old_Nm_[c.j]};
  return tangential_interaction(law_, {fx.rolling, fx.sliding, fx.twisting}, monomer_.radius_m, monomer_.inertia_kg_m2,
                                config_.dt_s, particles_.orientation[c.i], particles_.orientation[c.j], spin,
                                c.normal_old, normal, distance_m, first_evaluation, c.tangential);
}

double ReferenceEngine::max_compression_m() const {
  return compression_m_.empty() ? 0.0 : *std::max_element(compression_m_.begin(), compression_m_.end());
}

void ReferenceEngine::compute_forces(bool first_evaluation) {
  const double r = monomer_.radius_m;
  std::fill(force_N_.begin(), force_N_.end(), Vec3::Zero());
  std::fill(torque_Nm_.begin(), torque_Nm_.end(), Vec3::Zero());
  compression_m_.resize(contacts_.size());
  for (EnergyLedger& ledger : ledgers_) ledger.clear_elastic();

  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    Contact& c = contacts_[k];
    const Vec3 separation = particles_.position_m[c.i] - particles_.position_m[c.j];
    const double distance = separation.norm();
    const Vec3 normal = separation / distance;
    const double compression = 2.0 * r - distance;
    compression_m_[k] = compression;
    peak_compression_m_ = std::max(peak_compression_m_, compression);

    // Normal force: JKR plus damping with the backward-difference compression rate (physics.md §4).
    const NormalInteraction nrm = normal_interaction(law_, config_.effects.damping, config_.dt_s, compression,
                                                     c.compression_old_m, c.is_new, c.damping_force_old_N);
    const TangentialInteraction t = tangential(c, normal, distance, first_evaluation);
    add_evaluation_energies(ledger_of(c.i), nrm.potential_J, nrm.damping_work_J, t.elastic, t.dissipated);

    const Vec3 force_i = nrm.force_N * normal + t.force_i;
    force_N_[c.i] += force_i;
    force_N_[c.j] -= force_i;
    torque_Nm_[c.i] += t.torque_i;
    torque_Nm_[c.j] += t.torque_j;

    c.normal_old = normal;
    c.compression_old_m = compression;
    c.is_new = false;
    c.damping_force_old_N = nrm.damping_N;
    c.springs_old = t.elastic;
  }
  compute_wall_forces(first_evaluation);
}

void ReferenceEngine::compute_wall_forces(bool first_evaluation) {
  const Effects& fx = config_.effects;
  const std::size_t walls = config_.walls.size();
  for (std::size_t p = 0; p < particles_.size(); ++p)
    for (std::size_t w = 0; w < walls; ++w) {
      const WallMotion motion{particles_.position_m[p], position_old_m_[p], particles_.orientation[p],
                              particles_.angular_velocity_rad_s[p], torque_old_Nm_[p]};
      const WallStepResult r = wall_contact_step(wall_law_, fx.damping, {fx.rolling, fx.sliding, fx.twisting},
                                                 monomer_.radius_m, monomer_.inertia_kg_m2, config_.dt_s,
                                                 config_.walls[w], motion, first_evaluation, wall_contacts_[p * walls + w]);
      force_N_[p] += r.force_N;
      torque_Nm_[p] += r.torque_Nm;
      add_wall_step_energies(ledger_of(static_cast<int>(p)), r);
    }
}

std::vector<EnergyLedger> ReferenceEngine::group_energies() const {
  std::vector<EnergyLedger> out = ledgers_;
  for (std::size_t p = 0; p < particles_.size(); ++p) {
    EnergyLedger& group = out[group_of(config_, p)];
    group.kinetic_translational_J += 0.5 * monomer_.mass_kg * particles_.velocity_m_s[p].squaredNorm();
    group.kinetic_rotational_J += 0.5 * monomer_.inertia_kg_m2 * particles_.angular_velocity_rad_s[p].squaredNorm();
  }
  return out;
}

std::vector<ContactSnapshot> ReferenceEngine::contacts() const {
  std::vector<ContactSnapshot> out;
  out.reserve(contacts_.size());
  for (std::size_t k = 0; k < contacts_.size(); ++k) out.push_back({contacts_[k].i, contacts_[k].j, compression_m_[k]});
  return out;
}

EngineState ReferenceEngine::state() const {
  EngineState s;
  s.step = step_count_;
  s.particles = particles_;
  s.force_N = force_N_;
  s.torque_Nm = torque_Nm_;
  s.ledgers = ledgers_;
  s.wall_contacts = wall_contacts_;
  for (const Contact& c : contacts_)
    s.contacts.push_back({c.i, c.j, c.tangential, c.normal_old, c.compression_old_m, c.damping_force_old_N, c.springs_old});
  return s;
}

void ReferenceEngine::restore(const EngineState& s) {
  if (s.particles.size() != particles_.size()) throw std::invalid_argument("state has a different number of particles");
  if (s.wall_contacts.size() != wall_contacts_.size())
    throw std::invalid_argument("state has a different number of monomer-wall pairs");
  check_ledgers(s, config_);
  wall_contacts_ = s.wall_contacts;
  step_count_ = s.step;
  particles_ = s.particles;
  force_N_ = s.force_N;
  torque_Nm_ = s.torque_Nm;
  ledgers_ = s.ledgers;
  contacts_.clear();
  compression_m_.clear();
  peak_compression_m_ = 0.0;  // the restored engine has made no evaluation yet
  for (const ContactRecord& r : s.contacts) {
    contacts_.push_back({r.i, r.j, r.tangential, r.normal_old, r.compression_m, false, r.damping_force_old_N, r.springs_old});
    compression_m_.push_back(r.compression_m);
  }
}

void ReferenceEngine::remove_particles(const std::vector<char>& keep) {
  const std::vector<int> index = kept_numbering(keep, particles_.size());
  std::size_t cut = 0;
  for (const Contact& c : contacts_) cut += (index[c.i] < 0) != (index[c.j] < 0);
  if (cut > 0) throw std::invalid_argument(cut_contacts_message(cut));
  const EngineState kept = select_particles(state(), keep, config_.walls.size());
  config_.particle_group = kept_entries(config_.particle_group, keep);
  // The per-particle storage at the new size (the old positions and forces are rewritten by each step).
  const std::size_t n = kept.particles.size();
  particles_ = kept.particles;
  wall_contacts_.resize(n * config_.walls.size());
  for (std::vector<Vec3>* v : {&force_old_N_, &torque_old_Nm_, &position_old_m_}) v->resize(n);
  restore(kept);
}

void ReferenceEngine::check_capacity() const {
  std::vector<int> count(particles_.size(), 0);
  for (const Contact& c : contacts_)
    for (int p : {c.i, c.j})
      if (++count[p] > config_.max_contacts_per_particle)
        throw std::runtime_error(fmt::format("contact capacity exceeded: particle {} has more than {} contacts at step {}",
                                             p, config_.max_contacts_per_particle, step_count_));
}

void ReferenceEngine::check_finite() const {
  for (std::size_t p = 0; p < particles_.size(); ++p)
    if (!particles_.position_m[p].allFinite() || !particles_.velocity_m_s[p].allFinite())
      throw NonFiniteState(p, step_count_);
}

}  // namespace dustagg::reference
