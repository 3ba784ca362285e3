// The Kokkos engine: the step of physics.md §5.1 as parallel kernels on structure-of-arrays views,
// templated on the execution space and on the effect set. It owns the storage and orders the passes,
// one file each:
//   integration.hpp       1, 2, 5: predictor with the exact rotation; corrector, finiteness check and the
//                         next predictor's move (so that a step waits twice for the device, not four times)
//   neighbour_search.hpp  3a: hashed cell grid, skin candidates, the new touching pairs
//   fast_movers.hpp       3a: when the skin candidates must be searched again
//   contact_update.hpp    3b: contact geometry, broken contacts, the list closed up, new contacts, slots
//   contact_forces.hpp    4: forces and torques per contact, energy channels
//   gather.hpp            4: per-particle sums in partner order
//   wall_forces.hpp       4: monomer-wall contacts of the particles listed near the walls
//   locality_sort.hpp     every 50 steps: Morton order of the particles, contacts by first particle
//   particle_removal.hpp  on request: the particles and contacts that stay (erosion freezing)
//   diagnostics.hpp       reductions read only on request
// The passes evaluate core/physics like the reference engine and sum every particle's contributions in
// the reference's order (by partner index), so host backends reproduce the reference to round-off.
// Effect switches are constexpr members of Fx: `if constexpr` in the helpers, and a plain `if` on the
// same constant inside device lambdas (nvcc rejects a lambda's first capture in a constexpr-if branch);
// either way the disabled branch is compiled out.
#pragma once

#include "kokkos_compat.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <stdexcept>
#include <string>

#include "contact_arrays.hpp"
#include "contact_forces.hpp"
#include "contact_update.hpp"
#include "diagnostics.hpp"
#include "effect_set.hpp"
#include "energy_channels.hpp"
#include "gather.hpp"
#include "host_copies.hpp"
#include "integration.hpp"
#include "locality_sort.hpp"
#include "neighbour_search.hpp"
#include "particle_removal.hpp"
#include "views.hpp"
#include "wall_forces.hpp"

#include "engine/engine.hpp"
#include "physics/characteristic.hpp"

namespace dustagg {

template <class Space, class Fx>
class KokkosEngine final : public Engine {
 public:
  template <class T>
  using View = kernels::ViewOf<Space, T>;
  static constexpr int slots_per_particle = kernels::slots_per_particle;
  using Search = kernels::NeighbourSearch<Space>;

  KokkosEngine(const EngineConfig& config, const Particles& initial, std::string name)
      : config_(config),
        name_(std::move(name)),
        law_(engine_sphere_law(config)),
        wall_law_(engine_wall_law(config)),
        monomer_(make_monomer(config.material)),
        n_(static_cast<int>(initial.size())),
        capacity_(std::max(1, n_ * slots_per_particle / 2)) {
    validate(config_, initial.size());
    if (config_.max_contacts_per_particle > slots_per_particle)
      throw std::invalid_argument(fmt::format("the Kokkos engine holds at most {} contacts per particle", slots_per_particle));
    if (config_.walls.size() > 31) throw std::invalid_argument("the Kokkos engine takes at most 31 walls (a bit each per particle)");
    try {  // the storage, and the first search's
      ledger_ = kernels::DeviceLedger<Space>(group_count(config_));
      allocate();
      upload(initial);
      find_touching_pairs();
      adopt_initial_contacts();
      sort_for_locality();
      compute_forces(true);
    } catch (const std::exception& e) {
      if (!kokkos_compat::is_allocation_failure(e)) throw;
      const std::size_t bytes = static_cast<std::size_t>(n_) * particle_bytes_with(static_cast<int>(config_.walls.size())) +
                                static_cast<std::size_t>(capacity_) * contact_bytes();
      throw EngineMemoryError(storage_failure_message(name_, initial.size(), bytes, kokkos_compat::allocation_failure_reason(e)), bytes);
    }
  }

  std::string name() const override { return name_; }
  double time_s() const override { return static_cast<double>(step_count_) * config_.dt_s; }
  std::int64_t step_count() const override { return step_count_; }

  void step() override {
    if (step_count_ > 0 && step_count_ % kernels::LocalitySort<Space>::interval == 0) sort_for_locality();
    // The current forces and positions become the old ones by exchanging views, not copying them: the
    // force evaluation writes every force, and the last corrector wrote this step's positions into
    // x_old's rows, which become x here (the predictor writes them where no corrector did).
    std::swap(p_.f_old, p_.f);
    std::swap(p_.t_old, p_.t);
    std::swap(p_.x_old, p_.x);
    geometry_valid_ = false;
    if (!predicted_) {
      search_.largest_move2 = kernels::predict<Space>(verlet(), n_, p_, search_.x_at_search);
      search_.block_moves_valid = false;  // (the predictor measures no blocks)
    } else {
      search_.largest_move2 = next_move2_;
    }
    std::swap(p_.q, p_.q_next);
    update_contacts(find_touching_pairs());
    // Where no pass adds to the gathered sums (no walls), the scalar corrector gathers them itself; the
    // corrector in lanes takes them from the gather's pass, which is faster there (bench/README.md).
    const bool corrector_gathers =
        !config_.numerics.atomic_accumulation && walls_.count == 0 && !kernels::particles_in_lanes<Space>();
    compute_forces(false, /*gather=*/!corrector_gathers);
    const auto correct = [&](const auto& loads) {
      return kernels::correct<Space>(verlet(), n_, p_, search_.x_at_search, loads, search_.block_move_m);
    };
    const kernels::Corrected corrected = corrector_gathers ? correct(kernels::GatheredLoads<Space>(slots_, loads_, p_))
                                                           : correct(kernels::StoredLoads<Space>{p_.f, p_.t});
    next_move2_ = corrected.next_move2, predicted_ = true;
    search_.block_moves_valid = corrected.moves_by_block;
    ++step_count_;
    host_valid_ = false;
    if (corrected.first_non_finite < n_) {
      auto id = kernels::host_copy(p_.id);
      throw NonFiniteState(static_cast<std::size_t>(id(corrected.first_non_finite)), step_count_);
    }
  }

  const Particles& particles() const override {
    if (!host_valid_) download();
    return host_;
  }

  std::vector<EnergyLedger> group_energies() const override {
    std::vector<EnergyLedger> out = ledger_.read();
    kernels::sum_kinetic_energies<Space>(n_, p_, monomer_.mass_kg, monomer_.inertia_kg_m2, ledger_);
    const std::vector<EnergyLedger> kinetic = ledger_.read_sums();
    for (std::size_t g = 0; g < out.size(); ++g) out[g] += kinetic[g];
    return out;
  }

  // As of the last evaluation.
  double max_compression_m() const override { return kernels::largest_value<Space>(n_contacts_, cur_.delta_old); }
  double peak_compression_m() const override { return kernels::host_copy(geometry_.peak_compression)(); }

  std::vector<ContactSnapshot> contacts() const override {
    auto ci = kernels::host_copy_rows(cur_.ci, n_contacts_);
    auto cj = kernels::host_copy_rows(cur_.cj, n_contacts_);
    auto delta = kernels::host_copy_rows(cur_.delta_old, n_contacts_);  // as of the last evaluation
    auto id = kernels::host_copy(p_.id);
    std::vector<ContactSnapshot> out;
    for (int c = 0; c < n_contacts_; ++c) out.push_back({id(ci(c)), id(cj(c)), delta(c)});
    std::sort(out.begin(), out.end(), [](const ContactSnapshot& a, const ContactSnapshot& b) {
      return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
    return out;
  }

  EngineState state() const override {
    EngineState s;
    s.step = step_count_;
    s.particles = particles();
    s.ledgers = ledger_.read();
    const int n_walls = walls_.count;
    auto wc = kernels::host_copy(walls_.contacts);
    auto wall_bits = kernels::host_copy(walls_.in_contact);  // a row holds a contact only where its bit is set
    auto wall_row = kernels::host_copy(walls_.row_of);
    s.wall_contacts.assign(static_cast<std::size_t>(n_) * n_walls, WallContact());
    auto f = kernels::host_copy(p_.f);
    auto t = kernels::host_copy(p_.t);
    const auto& id = host_id_;  // read with the particles
    s.force_N.assign(n_, Vec3::Zero());
    s.torque_Nm.assign(n_, Vec3::Zero());
    s.storage_order.assign(id.data(), id.data() + n_);
    for (int k = 0; k < n_; ++k) {
      s.force_N[id(k)] = Vec3(f(k, 0), f(k, 1), f(k, 2));
      s.torque_Nm[id(k)] = Vec3(t(k, 0), t(k, 1), t(k, 2));
      for (int w = 0; w < n_walls; ++w)
        if ((wall_bits(k) >> w) & 1) s.wall_contacts[static_cast<std::size_t>(id(k)) * n_walls + w] = wc(wall_row(k) * n_walls + w);
    }
    const auto in_use = [&](const auto& rows) { return kernels::host_copy_rows(rows, n_contacts_); };
    auto ci = in_use(cur_.ci), cj = in_use(cur_.cj);
    auto normal = in_use(cur_.normal_old);
    auto delta = in_use(cur_.delta_old);
    auto b1 = in_use(cur_.b1), b2 = in_use(cur_.b2);
    auto twist = in_use(cur_.twist), damping = in_use(cur_.damping_old);
    auto springs = in_use(cur_.springs_old);
    for (int c = 0; c < n_contacts_; ++c) {
      ContactRecord r{id(ci(c)), id(cj(c)), {Vec3::Zero(), Vec3::Zero(), 0.0}, Vec3(normal(c, 0), normal(c, 1), normal(c, 2)),
                      delta(c), 0.0, {}};
      if constexpr (Fx::pointers) {
        r.tangential.pointer_i_body = Vec3(b1(c, 0), b1(c, 1), b1(c, 2));
        r.tangential.pointer_j_body = Vec3(b2(c, 0), b2(c, 1), b2(c, 2));
      }
      if constexpr (Fx::twisting) r.tangential.twist_rad = twist(c);
      if constexpr (Fx::damping_history) r.damping_force_old_N = damping(c);
      if constexpr (Fx::pointers || Fx::twisting) r.springs_old = {springs(c, 0), springs(c, 1), springs(c, 2)};
      s.contacts.push_back(r);
    }
    return s;
  }

  // What an erosion check reads: the particles, the contacts' pairs (ints) and one int of wall bits per
  // particle, in place of the whole state's histories (tests/test_device_residency.cpp, bench erosion_check).
  Observation observe() const override {
    Observation o;
    o.step = step_count_;
    o.particles = particles();
    const auto& id = host_id_;  // read with the particles
    auto ci = kernels::host_copy_rows(cur_.ci, n_contacts_), cj = kernels::host_copy_rows(cur_.cj, n_contacts_);
    for (int c = 0; c < n_contacts_; ++c) o.contacts.emplace_back(id(ci(c)), id(cj(c)));  // as state() lists them
    o.wall_bits.assign(n_, 0);
    if (walls_.count > 0) {
      auto bits = kernels::host_copy(walls_.in_contact);
      for (int k = 0; k < n_; ++k) o.wall_bits[id(k)] = bits(k);
    }
    return o;
  }

  void restore(const EngineState& s) override {
    if (static_cast<int>(s.particles.size()) != n_) throw std::invalid_argument("state has a different number of particles");
    if (static_cast<int>(s.contacts.size()) > capacity_) throw std::runtime_error("contact capacity exceeded by the restored state");
    if (s.wall_contacts.size() != static_cast<std::size_t>(n_) * walls_.count)
      throw std::invalid_argument("state has a different number of monomer-wall pairs");
    check_ledgers(s, config_);
    upload(s.particles);  // stored in the original order: wall contacts go in as they are, at each particle's index
    auto wc = kernels::host_buffer(walls_.contacts);
    for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) wc(k) = s.wall_contacts[k];
    Kokkos::deep_copy(walls_.contacts, wc);
    kernels::refresh_wall_bits<Space>(n_, walls_);
    auto f = kernels::host_buffer(p_.f);
    auto t = kernels::host_buffer(p_.t);
    for (int p = 0; p < n_; ++p)
      for (int k = 0; k < 3; ++k) f(p, k) = s.force_N[p][k], t(p, k) = s.torque_Nm[p][k];
    Kokkos::deep_copy(p_.f, f);
    Kokkos::deep_copy(p_.t, t);
    using kernels::host_buffer;
    auto ci = host_buffer(cur_.ci), cj = host_buffer(cur_.cj), is_new = host_buffer(cur_.is_new);
    auto normal = host_buffer(cur_.normal_old);
    auto delta_old = host_buffer(cur_.delta_old);
    auto b1 = host_buffer(cur_.b1), b2 = host_buffer(cur_.b2);
    auto twist = host_buffer(cur_.twist), damping = host_buffer(cur_.damping_old);
    auto springs = host_buffer(cur_.springs_old);
    for (std::size_t c = 0; c < s.contacts.size(); ++c) {
      const ContactRecord& r = s.contacts[c];
      ci(c) = r.i, cj(c) = r.j, is_new(c) = 0;
      for (int k = 0; k < 3; ++k) normal(c, k) = r.normal_old[k];
      delta_old(c) = r.compression_m;
      if constexpr (Fx::pointers)
        for (int k = 0; k < 3; ++k) b1(c, k) = r.tangential.pointer_i_body[k], b2(c, k) = r.tangential.pointer_j_body[k];
      if constexpr (Fx::twisting) twist(c) = r.tangential.twist_rad;
      if constexpr (Fx::damping_history) damping(c) = r.damping_force_old_N;
      if constexpr (Fx::pointers || Fx::twisting)
        springs(c, 0) = r.springs_old.rolling_J, springs(c, 1) = r.springs_old.sliding_J, springs(c, 2) = r.springs_old.twisting_J;
    }
    Kokkos::deep_copy(cur_.ci, ci), Kokkos::deep_copy(cur_.cj, cj), Kokkos::deep_copy(cur_.is_new, is_new);
    Kokkos::deep_copy(cur_.normal_old, normal), Kokkos::deep_copy(cur_.delta_old, delta_old);
    Kokkos::deep_copy(cur_.b1, b1), Kokkos::deep_copy(cur_.b2, b2), Kokkos::deep_copy(cur_.twist, twist);
    Kokkos::deep_copy(cur_.damping_old, damping), Kokkos::deep_copy(cur_.springs_old, springs);
    n_contacts_ = static_cast<int>(s.contacts.size());
    if (!s.storage_order.empty()) restore_storage_order(s.storage_order);
    rebuild_slots();
    search_.forget();
    Kokkos::deep_copy(geometry_.peak_compression, 0.0);  // the restored engine has made no evaluation yet
    predicted_ = false;
    geometry_valid_ = false;
    if (ledger_.groups() != static_cast<int>(s.ledgers.size())) ledger_ = kernels::DeviceLedger<Space>(static_cast<int>(s.ledgers.size()));
    ledger_.write(s.ledgers);
    step_count_ = s.step;
    host_valid_ = false;
  }

  // The saved engine's storage order (state().storage_order, original indices), from the original order
  // that restore() uploads in; the contacts came in that engine's order already.
  void restore_storage_order(const std::vector<std::int64_t>& order) {
    if (static_cast<int>(order.size()) != n_) throw std::invalid_argument("state's storage order has a different number of particles");
    kernels::ensure_extent(locality_.from, "particle_order", n_), kernels::ensure_extent(locality_.to, "particle_inverse", n_);
    auto from = kernels::host_buffer(locality_.from);
    auto to = kernels::host_buffer(locality_.to);
    for (int k = 0; k < n_; ++k) to(k) = -1;
    for (int k = 0; k < n_; ++k) {
      const std::int64_t original = order[k];
      if (original < 0 || original >= n_ || to(original) >= 0)
        throw std::invalid_argument(fmt::format("state's storage order is not a permutation (index {} at {})", original, k));
      from(k) = static_cast<int>(original), to(original) = k;
    }
    Kokkos::deep_copy(locality_.from, from);
    Kokkos::deep_copy(locality_.to, to);
    reorder_particles();
  }

  std::size_t contact_count() const override { return static_cast<std::size_t>(n_contacts_); }
  std::size_t bytes_per_particle() const override { return particle_bytes_with(walls_.count); }
  std::size_t bytes_per_contact() const override { return contact_bytes(); }

  // Bytes the engine allocates per particle and per contact slot of its capacity (run summaries).
  // Per particle: 9 rows of 3 doubles (x, v, omega, force, torque and their old copies, x at the last
  // search), the orientation and the next step's, the free candidates' gap (walls add their contacts);
  // ints: contact slots with their partners, new touching partners, skin candidates and those not in
  // contact, 7 counters, indices, the group, the fast-mover flag, the slots' changed flag and whether a
  // mover is among the free candidates, and the cell buckets (2 per particle, start and fill); where the
  // corrector measures moves per block (host), the free candidates' two other blocks (the blocks' moves,
  // a double per 64 particles, are left out).
  static std::size_t particle_bytes() {
    return sizeof(double) * (9 * 3 + 2 * 4 + 1) +
           sizeof(int) * (3 * slots_per_particle + 2 * Search::candidates_per_particle + 10 + 2 * 2 + (kernels::particles_in_lanes<Space>() ? 2 : 0)) +
           locality_sort_bytes();
  }
  // Per contact: the history, double-buffered for the locality sort's permutation, plus the force results
  // (force and the two torques) for the gather, this evaluation's normal, distance and contact radius, and
  // the list of those the last update found broken.
  static std::size_t contact_bytes() {
    return 2 * kernels::ContactArrays<Space, Fx>::bytes_per_contact() + sizeof(double) * (9 + 3 + 1 + 1) + sizeof(int) +
           3 * sizeof(int);  // and the locality sort's: the contact order, the partners' ids, its sort's order
  }
  // And with n_walls walls: the contact bits, the place of the wall contacts, the list of particles near
  // the walls, the wall contacts and their spare.
  static std::size_t particle_bytes_with(int n_walls) {
    return particle_bytes() + (n_walls > 0 ? 3 * sizeof(int) + 2 * n_walls * sizeof(WallContact) : 0);
  }
  // What the locality sort keeps so that it allocates nothing: per particle the two orders, a spare row
  // of 3 and of 4 doubles, a spare int and a spare candidate list, the Morton key, and the counting
  // sorts' bins (start and fill of the particles' and of the contacts', the particles' order).
  static std::size_t locality_sort_bytes() {
    return sizeof(int) * (2 + 1 + Search::candidates_per_particle + 5) + sizeof(double) * (3 + 4) + sizeof(std::uint64_t);
  }

 // The passes of a step are public: the kernel benchmarks (bench/kernels.cpp) time them one by one.
  VerletFactors verlet() const { return verlet_factors(config_.dt_s, monomer_.mass_kg, monomer_.inertia_kg_m2); }
  kernels::PairPhysics pair_physics() const { return {law_, monomer_.radius_m, monomer_.inertia_kg_m2, config_.dt_s}; }
  double skin_m() const { return config_.numerics.skin_radii * monomer_.radius_m; }
  // A mover of the neighbour search crosses the skin in fewer than 100 steps (a 15 m/s projectile at the
  // default dt and skin does; resting and slowly deforming targets do not).
  double fast_mover_m_s() const { return skin_m() / (100.0 * config_.dt_s); }

  // ---- storage ---------------------------------------------------------------------------------
  void allocate() {
    allocate_particles(n_);
    cur_ = kernels::ContactArrays<Space, Fx>(capacity_), next_ = kernels::ContactArrays<Space, Fx>(capacity_);
    geometry_ = kernels::ContactGeometry<Space>(capacity_);
    loads_ = kernels::ContactLoads<Space>(capacity_);
    // Walls: nothing is allocated or launched without them.
    const int n_walls = static_cast<int>(config_.walls.size());
    walls_.walls = View<Wall*>("walls", n_walls);
    auto walls = kernels::host_buffer(walls_.walls);
    for (int w = 0; w < n_walls; ++w) walls(w) = config_.walls[w];
    Kokkos::deep_copy(walls_.walls, walls);
  }

  // Every per-particle view at n rows (the scratch views follow the first time they are used).
  void allocate_particles(int n) {
    p_.x = View<double* [3]>("x", n), p_.v = View<double* [3]>("v", n), p_.w = View<double* [3]>("omega", n);
    p_.q = View<double* [4]>("orientation", n), p_.q_next = View<double* [4]>("next_orientation", n);
    p_.id = View<int*>("original_id", n);
    p_.group = View<int*>("group", n);
    p_.f = View<double* [3]>("f", n), p_.t = View<double* [3]>("tau", n);
    p_.f_old = View<double* [3]>("f_old", n), p_.t_old = View<double* [3]>("tau_old", n);
    p_.x_old = View<double* [3]>("x_old", n);
    slots_ = kernels::ContactSlots<Space>(n);
    const int n_walls = static_cast<int>(config_.walls.size());
    walls_.count = n_walls;
    walls_.contacts = kernels::uncleared<View<WallContact*>>("wall_contacts", static_cast<std::size_t>(n) * n_walls);
    walls_.spare = kernels::uncleared<View<WallContact*>>("wall_contacts", static_cast<std::size_t>(n) * n_walls);
    walls_.in_contact = View<int*>("wall_in_contact", n_walls > 0 ? n : 0);
    walls_.row_of = View<int*>("wall_contact_row", n_walls > 0 ? n : 0);
  }

  // The particles that stay move, in their storage order, into storage of the new size; the contacts
  // between them keep their order and history; only the selection (one int per particle) is uploaded.
  void remove_particles(const std::vector<char>& keep) override {
    const std::vector<int> index = kept_numbering(keep, static_cast<std::size_t>(n_));
    const auto stays = std::count_if(index.begin(), index.end(), [](int i) { return i >= 0; });
    if (stays == n_) return;
    View<int*> new_id("new_original_id", n_);
    auto new_id_host = kernels::host_buffer(new_id);
    for (int p = 0; p < n_; ++p) new_id_host(p) = index[p];
    Kokkos::deep_copy(new_id, new_id_host);
    kernels::ensure_extent(locality_.from, "particle_order", n_), kernels::ensure_extent(locality_.to, "particle_inverse", n_);
    const View<int*> from = locality_.from, to = locality_.to;
    const int kept = kernels::order_kept_rows<Space>(n_, p_.id, new_id, from, to);
    const int cut = kernels::count_cut_contacts<Space>(n_contacts_, cur_.ci, cur_.cj, to);
    if (cut > 0) throw std::invalid_argument(cut_contacts_message(static_cast<std::size_t>(cut)));
    kernels::ensure_extent(locality_.contact_from, "contact_order", capacity_);
    n_contacts_ = kernels::order_kept_contacts<Space>(n_contacts_, cur_.ci, to, locality_.contact_from);
    cur_.permute(next_, locality_.contact_from, n_contacts_);
    kernels::renumber_contacts<Space>(n_contacts_, cur_.ci, cur_.cj, to);
    const kernels::ParticleViews<Space> old = p_;
    const kernels::WallViews<Space> old_walls = walls_;
    allocate_particles(kept);
    using Rows = kernels::ParticleViews<Space>;
    using RowsOf3 = View<double* [3]> Rows::*;
    for (const RowsOf3 rows : {&Rows::x, &Rows::v, &Rows::w, &Rows::f, &Rows::t}) kernels::gather_rows<Space>(p_.*rows, old.*rows, from, kept);
    kernels::gather_rows<Space>(p_.q, old.q, from, kept);
    kernels::gather_rows<Space>(p_.id, old.id, from, kept);
    kernels::gather_rows<Space>(p_.group, old.group, from, kept);
    kernels::map_through<Space>(kept, p_.id, new_id);
    kernels::gather_wall_rows<Space>(kept, walls_, old_walls, from);
    spare_ints_ = {}, spare_rows3_ = {}, spare_rows4_ = {}, spare_lists_ = {};  // sized anew when next used
    config_.particle_group = kept_entries(config_.particle_group, keep);
    n_ = kept;
    rebuild_slots();
    search_.forget();
    predicted_ = false;
    geometry_valid_ = false;
    host_valid_ = false;
  }

  void upload(const Particles& p) {
    auto x = kernels::host_buffer(p_.x);
    auto v = kernels::host_buffer(p_.v);
    auto w = kernels::host_buffer(p_.w);
    auto q = kernels::host_buffer(p_.q);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < 3; ++k) x(i, k) = p.position_m[i][k], v(i, k) = p.velocity_m_s[i][k], w(i, k) = p.angular_velocity_rad_s[i][k];
      q(i, 0) = p.orientation[i].w(), q(i, 1) = p.orientation[i].x(), q(i, 2) = p.orientation[i].y(), q(i, 3) = p.orientation[i].z();
    }
    Kokkos::deep_copy(p_.x, x), Kokkos::deep_copy(p_.v, v), Kokkos::deep_copy(p_.w, w), Kokkos::deep_copy(p_.q, q);
    Kokkos::deep_copy(p_.x_old, p_.x);
    auto id = kernels::host_buffer(p_.id);
    auto group = kernels::host_buffer(p_.group);
    for (int i = 0; i < n_; ++i) id(i) = i, group(i) = group_of(config_, i);  // original order until the next sort
    Kokkos::deep_copy(p_.id, id);
    Kokkos::deep_copy(p_.group, group);
  }

  void download() const {
    auto x = kernels::host_copy(p_.x);
    auto v = kernels::host_copy(p_.v);
    auto w = kernels::host_copy(p_.w);
    auto q = kernels::host_copy(p_.q);
    host_id_ = kernels::host_copy(p_.id);
    const auto& id = host_id_;
    host_ = Particles();
    for (int i = 0; i < n_; ++i) host_.add(Vec3::Zero(), Vec3::Zero());
    for (int k = 0; k < n_; ++k) {
      const int i = id(k);  // reported in the original order
      host_.position_m[i] = Vec3(x(k, 0), x(k, 1), x(k, 2));
      host_.velocity_m_s[i] = Vec3(v(k, 0), v(k, 1), v(k, 2));
      host_.angular_velocity_rad_s[i] = Vec3(w(k, 0), w(k, 1), w(k, 2));
      host_.orientation[i] = Quat(q(k, 0), q(k, 1), q(k, 2), q(k, 3));
    }
    host_valid_ = true;
  }

  // ---- 3a: touching pairs --------------------------------------------------------------------------
  // The new touching pairs, and this step's geometry of every contact; returns how many contacts break.
  // The geometry pass leaves its count on the device, and the look for new pairs brings both home in one
  // wait.
  int find_touching_pairs() {
    const double contact_m = 2.0 * monomer_.radius_m;
    search_.renew(n_, p_, contact_m, skin_m(), fast_mover_m_s(), slots_, step_count_);
    measure_contacts();
    return search_.filter(n_, p_, contact_m, slots_, geometry_.broken, step_count_);
  }

  // ---- locality ------------------------------------------------------------------------------------
  // Rows move only where the order has changed in more than a few places (LocalitySort::tolerated_breaks):
  // in a resting sample, or one hit by a few projectiles, almost no sort moves anything, and then the
  // sort costs two reductions instead of moving every row and rebuilding the slots.
  void sort_for_locality() {
    using Sort = kernels::LocalitySort<Space>;
    const bool particles_move = locality_.order_particles(n_, p_.x, p_.id, 2.0 * monomer_.radius_m, Sort::tolerated_breaks(n_));
    if (particles_move) reorder_particles();
    const bool contacts_move =
        locality_.order_contacts(n_, n_contacts_, capacity_, cur_.ci, cur_.cj, p_.id, Sort::tolerated_breaks(n_contacts_));
    if (contacts_move) cur_.permute(next_, locality_.contact_from, n_contacts_);  // through the spare buffer
    if (!particles_move && !contacts_move) return;
    geometry_valid_ = false;
    rebuild_slots();
    if (!particles_move) return;
    search_.permute(n_, locality_.from, locality_.to, spare_lists_, spare_ints_);
    if (search_.searched()) kernels::permute_rows<Space>(search_.x_at_search, spare_rows3_, locality_.from, n_);
  }

  // Every particle row moves from locality_.from(k) to k, its wall contacts with it, and the contacts
  // are renumbered (their own order is left as it is).
  void reorder_particles() {
    const View<int*> from = locality_.from, to = locality_.to;
    for (View<double* [3]>* v : {&p_.x, &p_.x_old, &p_.v, &p_.w, &p_.f, &p_.t}) kernels::permute_rows<Space>(*v, spare_rows3_, from, n_);
    for (View<double* [4]>* q : {&p_.q, &p_.q_next}) kernels::permute_rows<Space>(*q, spare_rows4_, from, n_);
    kernels::permute_rows<Space>(p_.id, spare_ints_, from, n_);
    kernels::permute_rows<Space>(p_.group, spare_ints_, from, n_);
    kernels::permute_wall_contacts<Space>(n_, walls_, from, spare_ints_);
    kernels::renumber_contacts<Space>(n_contacts_, cur_.ci, cur_.cj, to);
  }

  // ---- 3b: contact update ------------------------------------------------------------------------
  // Initial contacts: every touching pair, zero displacement, delta_old = delta (physics.md §10.6).
  void adopt_initial_contacts() {
    n_contacts_ = 0;
    append_new_contacts(/*initial=*/true);
    rebuild_slots();
  }

  // broken: how many contacts this step's geometry (find_touching_pairs) stretched beyond breaking.
  void update_contacts(int broken) {
    if (broken > 0) {
      // The broken book their losses and leave; survivors keep their history and this step's geometry.
      const int n_broken = kernels::list_broken_contacts<Space>(pair_physics(), n_contacts_, geometry_);
      kernels::book_broken_contacts<Space, Fx>(pair_physics(), n_broken, p_, cur_, geometry_, ledger_);
      kernels::drop_broken_slots<Space, Fx>(n_broken, geometry_.broken_in_order, cur_, slots_);
      n_contacts_ = kernels::close_up_contacts<Space, Fx>(n_contacts_, n_broken, cur_, geometry_, slots_);
    }
    const int base = n_contacts_, added = append_new_contacts(/*initial=*/false);
    if (added > 0 && kernels::insert_new_slots<Space, Fx>(base, base + added, max_contacts(), cur_, slots_, p_.id) > 0) {
      rebuild_slots();  // a particle has more contacts than it may: the rebuild names it
      return;
    }
    if (broken > 0 || added > 0) search_.some_flagged = true;
  }

  void measure_contacts() {
    kernels::measure_contacts<Space, Fx>(pair_physics(), n_contacts_, p_.x, cur_, geometry_);
    geometry_valid_ = true;
  }

  // New contacts for the search's new touching pairs, appended in (i, j) order; returns how many. Each
  // contact made in a step books the JKR hysteresis of its making (physics.md §2.4).
  int append_new_contacts(bool initial) {
    const int added = search_.n_new_pairs, base = n_contacts_;
    if (added == 0) return 0;
    if (base + added > capacity_) throw std::runtime_error("contact capacity exceeded");
    kernels::append_new_contacts<Space, Fx>(pair_physics(), n_, base, p_, search_, cur_, geometry_, initial);
    if (!initial) kernels::book_made_contacts<Space>(contact_making_J(law_), base, base + added, cur_.ci, p_.group, ledger_);
    n_contacts_ = base + added;
    return added;
  }

  void rebuild_slots() {
    search_.free_valid = false;
    kernels::rebuild_slots<Space, Fx>(n_, n_contacts_, max_contacts(), cur_, slots_, p_.id, step_count_);
  }
  int max_contacts() const { return std::min(config_.max_contacts_per_particle, slots_per_particle); }

  // ---- 4: forces -----------------------------------------------------------------------------------
  // gather: sum the contacts' loads into f and t here (false: the corrector does, kernels::GatheredLoads).
  void compute_forces(bool first_evaluation, bool gather = true) {
    const bool atomics = config_.numerics.atomic_accumulation;
    if (atomics) Kokkos::deep_copy(p_.f, 0.0), Kokkos::deep_copy(p_.t, 0.0);
    if (!geometry_valid_) measure_contacts();
    const kernels::ForceKernel<Space, Fx> k{cur_, p_.q, p_.w, p_.t_old, p_.f, p_.t, p_.group, loads_, geometry_, law_, monomer_.radius_m,
                                            config_.dt_s, monomer_.inertia_kg_m2, first_evaluation, atomics, n_contacts_};
    // The energy channels are summed in the kernel (one pass, no per-contact energy terms stored).
    kernels::contact_forces<Space, Fx>(k, ledger_);
    if (!atomics && gather)
      kernels::gather<Space>(n_, kernels::GatheredLoads<Space>(slots_, loads_, p_), kernels::gather_looks_ahead<Space>(n_, n_contacts_));
    if (walls_.near_for != search_.version)
      kernels::list_particles_near_walls<Space>(n_, walls_, search_.x_at_search, search_.version, monomer_.radius_m, skin_m());
    kernels::wall_forces<Space, Fx>({wall_law_, monomer_.radius_m, monomer_.inertia_kg_m2, config_.dt_s}, p_, walls_,
                                    first_evaluation, ledger_);
  }

 private:
  EngineConfig config_;
  std::string name_;
  ContactLaw law_, wall_law_;
  Monomer monomer_;
  int n_, capacity_;
  kernels::ParticleViews<Space> p_;
  kernels::WallViews<Space> walls_;
  kernels::ContactArrays<Space, Fx> cur_, next_;  // next_: the permutations' spare rows
  kernels::ContactGeometry<Space> geometry_;
  bool geometry_valid_ = false;  // geometry_ holds the current positions' values
  kernels::ContactLoads<Space> loads_;
  kernels::ContactSlots<Space> slots_;
  Search search_;
  kernels::LocalitySort<Space> locality_;
  // The spare storage the permutations write into (one per shape), swapped with the permuted views.
  View<int*> spare_ints_;
  View<double* [3]> spare_rows3_;
  View<double* [4]> spare_rows4_;
  View<int**> spare_lists_;
  int n_contacts_ = 0;
  // Whether the last corrector predicted the next step (positions in x_old's rows, orientations in
  // q_next) and the largest squared move since the search it makes; not after a restore or a removal
  // (the predictor then predicts and measures).
  double next_move2_ = 0.0;
  bool predicted_ = false;
  kernels::DeviceLedger<Space> ledger_;  // one per group; read only by group_energies() and state()
  std::int64_t step_count_ = 0;
  mutable Particles host_;
  mutable typename View<int*>::HostMirror host_id_;  // the ids as of host_ (state() and observe() map with them)
  mutable bool host_valid_ = false;
};

}  // namespace dustagg
