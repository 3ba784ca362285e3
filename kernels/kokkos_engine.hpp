// The Kokkos engine: the step of physics.md §5.1 as parallel kernels on structure-of-arrays views,
// templated on the execution space and on the effect set. It evaluates core/physics through
// contact_interaction.hpp, like the reference engine, and sums every particle's contributions in the
// reference's order (by partner index), so host backends reproduce the reference to round-off.
//
// Per step: predictor and exact rotation (particle-parallel); cell list by hashed counting sort;
// touching pairs not yet in contact (particle-parallel, one pass); contact update keeping every
// survivor's history and appending new contacts (contact-parallel, prefix sums); per-particle contact
// slots sorted by partner; contact-parallel forces with one JKR solve per contact; per-particle gather;
// corrector.
// Effect switches are constexpr members of Fx: `if constexpr` in the helpers, and a plain `if` on the
// same constant inside device lambdas (nvcc rejects a lambda's first capture in a constexpr-if branch);
// either way the disabled branch is compiled out.
#pragma once

#include "kokkos_compat.hpp"

#include <Kokkos_Sort.hpp>

#include <fmt/format.h>
#include <stdexcept>
#include <string>

#include "effect_set.hpp"
#include "engine/engine.hpp"
#include "physics/cell_index.hpp"
#include "physics/characteristic.hpp"
#include "physics/contact_interaction.hpp"

namespace dustagg {

template <class Space, class Fx>
class KokkosEngine final : public Engine {
 public:
  using memory_space = typename Space::memory_space;
  template <class T>
  using View = Kokkos::View<T, memory_space>;
  static constexpr int slots_per_particle = 12;  // kissing number of equal spheres
  enum Channel { e_normal, e_rolling, e_sliding, e_twisting, d_damping, d_rolling, d_sliding, d_twisting, n_channels };
  static constexpr int d_contact = n_channels, n_wall_channels = n_channels + 1;  // walls book creation and breaking here

  KokkosEngine(const EngineConfig& config, const Particles& initial, std::string name)
      : config_(config),
        name_(std::move(name)),
        law_(engine_sphere_law(config)),
        wall_law_(engine_wall_law(config)),
        monomer_(make_monomer(config.material)),
        n_(static_cast<int>(initial.size())),
        n_walls_(static_cast<int>(config.walls.size())),
        capacity_(std::max(1, n_ * slots_per_particle / 2)) {
    validate(config_, initial.size());
    if (config_.max_contacts_per_particle > slots_per_particle)
      throw std::invalid_argument(fmt::format("the Kokkos engine holds at most {} contacts per particle", slots_per_particle));
    if (n_walls_ > 31) throw std::invalid_argument("the Kokkos engine takes at most 31 walls (a bit each per particle)");
    allocate();
    upload(initial);
    find_touching_pairs();
    adopt_initial_contacts();
    sort_for_locality();
    compute_forces(true);
  }

  std::string name() const override { return name_; }
  double time_s() const override { return static_cast<double>(step_count_) * config_.dt_s; }
  std::int64_t step_count() const override { return step_count_; }

  void step() override {
    if (step_count_ > 0 && step_count_ % sort_interval == 0) sort_for_locality();
    // The current forces and positions become the old ones by exchanging views, not copying them: the
    // predictor writes every position from the old ones, the force evaluation every force.
    std::swap(f_old_, f_);
    std::swap(t_old_, t_);
    std::swap(x_old_, x_);
    predict();
    find_touching_pairs();
    update_contacts();
    compute_forces(false);
    const int first_non_finite = correct();
    ++step_count_;
    host_valid_ = false;
    if (first_non_finite < n_) {
      auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_);
      throw NonFiniteState(static_cast<std::size_t>(id(first_non_finite)), step_count_);
    }
  }

  const Particles& particles() const override {
    if (!host_valid_) download();
    return host_;
  }

  EnergyLedger energies() const override {
    EnergyLedger out = ledger_;
    const double m = monomer_.mass_kg, inertia = monomer_.inertia_kg_m2;
    auto v = v_;
    auto w = w_;
    double kt = 0.0, kr = 0.0;
    Kokkos::parallel_reduce(
        "dustagg::kinetic_translational", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, double& sum) { sum += 0.5 * m * (v(p, 0) * v(p, 0) + v(p, 1) * v(p, 1) + v(p, 2) * v(p, 2)); },
        kt);
    Kokkos::parallel_reduce(
        "dustagg::kinetic_rotational", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, double& sum) { sum += 0.5 * inertia * (w(p, 0) * w(p, 0) + w(p, 1) * w(p, 1) + w(p, 2) * w(p, 2)); },
        kr);
    out.kinetic_translational_J = kt;
    out.kinetic_rotational_J = kr;
    return out;
  }

  double max_compression_m() const override {
    if (n_contacts_ == 0) return 0.0;
    auto delta = cur_.delta_old;  // as of the last evaluation
    double largest = 0.0;
    Kokkos::parallel_reduce(
        "dustagg::max_compression", Kokkos::RangePolicy<Space>(0, n_contacts_),
        KOKKOS_LAMBDA(const int c, double& most) {
          if (delta(c) > most) most = delta(c);
        },
        Kokkos::Max<double>(largest));
    return largest;
  }

  std::vector<ContactSnapshot> contacts() const override {
    auto ci = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cur_.ci);
    auto cj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cur_.cj);
    auto delta = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cur_.delta_old);  // as of the last evaluation
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_);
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
    s.ledger = ledger_;
    auto wc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), wall_contact_);
    s.wall_contacts.assign(static_cast<std::size_t>(n_) * n_walls_, WallContact());
    auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f_);
    auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), t_);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_);
    s.force_N.assign(n_, Vec3::Zero());
    s.torque_Nm.assign(n_, Vec3::Zero());
    s.storage_order.assign(id.data(), id.data() + n_);
    for (int k = 0; k < n_; ++k) {
      s.force_N[id(k)] = Vec3(f(k, 0), f(k, 1), f(k, 2));
      s.torque_Nm[id(k)] = Vec3(t(k, 0), t(k, 1), t(k, 2));
      for (int w = 0; w < n_walls_; ++w) s.wall_contacts[static_cast<std::size_t>(id(k)) * n_walls_ + w] = wc(k * n_walls_ + w);
    }
    const auto host = [](const auto& view) { return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view); };
    auto ci = host(cur_.ci), cj = host(cur_.cj);
    auto normal = host(cur_.normal_old);
    auto delta = host(cur_.delta_old);
    auto b1 = host(cur_.b1), b2 = host(cur_.b2);
    auto twist = host(cur_.twist), damping = host(cur_.damping_old);
    auto springs = host(cur_.springs_old);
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

  void restore(const EngineState& s) override {
    if (static_cast<int>(s.particles.size()) != n_) throw std::invalid_argument("state has a different number of particles");
    if (static_cast<int>(s.contacts.size()) > capacity_) throw std::runtime_error("contact capacity exceeded by the restored state");
    if (s.wall_contacts.size() != static_cast<std::size_t>(n_) * n_walls_)
      throw std::invalid_argument("state has a different number of monomer-wall pairs");
    upload(s.particles);  // stored in the original order: wall contacts go in as they are
    auto wc = Kokkos::create_mirror_view(wall_contact_);
    for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) wc(k) = s.wall_contacts[k];
    Kokkos::deep_copy(wall_contact_, wc);
    refresh_wall_bits();
    auto f = Kokkos::create_mirror_view(f_);
    auto t = Kokkos::create_mirror_view(t_);
    for (int p = 0; p < n_; ++p)
      for (int k = 0; k < 3; ++k) f(p, k) = s.force_N[p][k], t(p, k) = s.torque_Nm[p][k];
    Kokkos::deep_copy(f_, f);
    Kokkos::deep_copy(t_, t);
    const auto mirror = [](const auto& view) { return Kokkos::create_mirror_view(view); };
    auto ci = mirror(cur_.ci), cj = mirror(cur_.cj), is_new = mirror(cur_.is_new);
    auto normal = mirror(cur_.normal_old);
    auto delta_old = mirror(cur_.delta_old);
    auto b1 = mirror(cur_.b1), b2 = mirror(cur_.b2);
    auto twist = mirror(cur_.twist), damping = mirror(cur_.damping_old);
    auto springs = mirror(cur_.springs_old);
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
    candidate_count_ = View<int*>();  // positions changed wholesale: the next step searches afresh
    geometry_valid_ = false;
    ledger_ = s.ledger;
    step_count_ = s.step;
    host_valid_ = false;
  }

  // The saved engine's storage order (state().storage_order, original indices), from the original order
  // that restore() uploads in; the contacts came in that engine's order already.
  void restore_storage_order(const std::vector<std::int64_t>& order) {
    if (static_cast<int>(order.size()) != n_) throw std::invalid_argument("state's storage order has a different number of particles");
    ensure_extent(order_from_, "particle_order", n_), ensure_extent(order_to_, "particle_inverse", n_);
    auto from = Kokkos::create_mirror_view(order_from_);
    auto to = Kokkos::create_mirror_view(order_to_);
    for (int k = 0; k < n_; ++k) to(k) = -1;
    for (int k = 0; k < n_; ++k) {
      const std::int64_t original = order[k];
      if (original < 0 || original >= n_ || to(original) >= 0)
        throw std::invalid_argument(fmt::format("state's storage order is not a permutation (index {} at {})", original, k));
      from(k) = static_cast<int>(original), to(original) = k;
    }
    Kokkos::deep_copy(order_from_, from);
    Kokkos::deep_copy(order_to_, to);
    reorder_particles();
  }

  std::size_t contact_count() const override { return static_cast<std::size_t>(n_contacts_); }
  std::size_t bytes_per_particle() const override {
    return particle_bytes() + (n_walls_ > 0 ? sizeof(int) + 2 * n_walls_ * sizeof(WallContact) : 0);  // bits, contacts and spare
  }
  std::size_t bytes_per_contact() const override { return contact_bytes(); }

  // Bytes the engine allocates per particle and per contact slot of its capacity (run summaries).
  // Per particle: 9 rows of 3 doubles (x, v, omega, force, torque and their old copies, x at the last
  // search) and the orientation (walls add their contacts); ints: contact slots with their partners, new
  // touching partners, skin candidates and those not in contact, 7 counters, indices and the group, and
  // the cell buckets (2 per particle, start and fill).
  static std::size_t particle_bytes() {
    return sizeof(double) * (9 * 3 + 4) + sizeof(int) * (3 * slots_per_particle + 2 * candidates_per_particle + 7 + 2 * 2) +
           locality_sort_bytes();
  }
  // Per contact: the history, double-buffered for the survivors' copy (ids and new flag, previous normal,
  // compression, and what the effect set needs), plus the force results
  // (force and the two torques) for the gather and this evaluation's normal, distance and contact radius.
  static std::size_t contact_bytes() {
    const std::size_t history = sizeof(int) * 3 + sizeof(double) * (3 + 1) + (Fx::pointers ? sizeof(double) * 6 : 0) +
                                (Fx::twisting ? sizeof(double) : 0) + (Fx::damping_history ? sizeof(double) : 0) +
                                (Fx::pointers || Fx::twisting ? sizeof(double) * 3 : 0);
    return 2 * history + sizeof(double) * (9 + 3 + 1 + 1) + sizeof(int);  // and the sort's contact order
  }
  // What the locality sort keeps so that it allocates nothing: per particle the two orders, a spare row
  // of 3 and of 4 doubles, a spare int and a spare candidate list.
  static std::size_t locality_sort_bytes() { return sizeof(int) * (2 + 1 + candidates_per_particle) + sizeof(double) * (3 + 4); }

 // The steps below launch device lambdas; nvcc requires their enclosing member functions to be public.
  // ---- storage ---------------------------------------------------------------------------------
  void allocate() {
    const int n = n_, cap = capacity_;
    x_ = View<double* [3]>("x", n), v_ = View<double* [3]>("v", n), w_ = View<double* [3]>("omega", n);
    q_ = View<double* [4]>("orientation", n);
    id_ = View<int*>("original_id", n);
    group_ = View<int*>("group", n);
    f_ = View<double* [3]>("f", n), t_ = View<double* [3]>("tau", n);
    f_old_ = View<double* [3]>("f_old", n), t_old_ = View<double* [3]>("tau_old", n), x_old_ = View<double* [3]>("x_old", n);
    slot_ = View<int**>("slot", n, slots_per_particle), slot_count_ = View<int*>("slot_count", n);
    slot_partner_ = View<int**>("slot_partner", n, slots_per_particle);
    allocate_contacts(cap);
    // Walls: nothing is allocated or launched without them.
    walls_ = View<Wall*>("walls", n_walls_);
    auto walls = Kokkos::create_mirror_view(walls_);
    for (int w = 0; w < n_walls_; ++w) walls(w) = config_.walls[w];
    Kokkos::deep_copy(walls_, walls);
    wall_contact_ = View<WallContact*>("wall_contacts", static_cast<std::size_t>(n) * n_walls_);
    wall_contact_spare_ = View<WallContact*>("wall_contacts", static_cast<std::size_t>(n) * n_walls_);
    wall_in_contact_ = View<int*>("wall_in_contact", n_walls_ > 0 ? n : 0);
  }

  // The contact bits from the wall contacts themselves (after they were loaded).
  void refresh_wall_bits() {
    if (n_walls_ == 0) return;
    auto wc = wall_contact_;
    auto in_contact = wall_in_contact_;
    const int walls = n_walls_;
    Kokkos::parallel_for(
        "dustagg::wall_bits", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int p) {
          int bits = 0;
          for (int k = 0; k < walls; ++k) bits |= wc(p * walls + k).active << k;
          in_contact(p) = bits;
        });
  }

  struct ContactArrays {
    View<int*> ci, cj, is_new;
    View<double* [3]> normal_old, b1, b2;
    View<double*> delta_old, twist, damping_old;  // delta_old: the compression at the last evaluation
    View<double* [3]> springs_old;
  };

  void allocate_contacts(int cap) {
    for (ContactArrays* a : {&cur_, &next_}) {
      a->ci = View<int*>("ci", cap), a->cj = View<int*>("cj", cap), a->is_new = View<int*>("is_new", cap);
      a->normal_old = View<double* [3]>("normal_old", cap);
      a->delta_old = View<double*>("delta_old", cap);
      // History of disabled effects is not stored.
      a->b1 = View<double* [3]>("pointer_i", Fx::pointers ? cap : 0);
      a->b2 = View<double* [3]>("pointer_j", Fx::pointers ? cap : 0);
      a->twist = View<double*>("twist", Fx::twisting ? cap : 0);
      a->damping_old = View<double*>("damping_old", Fx::damping_history ? cap : 0);
      a->springs_old = View<double* [3]>("springs_old", Fx::pointers || Fx::twisting ? cap : 0);
    }
    cf_ = View<double* [3]>("contact_force", cap), cti_ = View<double* [3]>("contact_torque_i", cap);
    ctj_ = View<double* [3]>("contact_torque_j", cap);
    contact_normal_ = View<double* [3]>("contact_normal", cap);
    contact_distance_ = View<double*>("contact_distance", cap), contact_radius_ = View<double*>("contact_radius", cap);
  }

  void upload(const Particles& p) {
    auto x = Kokkos::create_mirror_view(x_);
    auto v = Kokkos::create_mirror_view(v_);
    auto w = Kokkos::create_mirror_view(w_);
    auto q = Kokkos::create_mirror_view(q_);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < 3; ++k) x(i, k) = p.position_m[i][k], v(i, k) = p.velocity_m_s[i][k], w(i, k) = p.angular_velocity_rad_s[i][k];
      q(i, 0) = p.orientation[i].w(), q(i, 1) = p.orientation[i].x(), q(i, 2) = p.orientation[i].y(), q(i, 3) = p.orientation[i].z();
    }
    Kokkos::deep_copy(x_, x), Kokkos::deep_copy(v_, v), Kokkos::deep_copy(w_, w), Kokkos::deep_copy(q_, q);
    Kokkos::deep_copy(x_old_, x_);
    auto id = Kokkos::create_mirror_view(id_);
    auto group = Kokkos::create_mirror_view(group_);
    for (int i = 0; i < n_; ++i) id(i) = i, group(i) = group_of(config_, i);  // original order until the next sort
    Kokkos::deep_copy(id_, id);
    Kokkos::deep_copy(group_, group);
  }

  void download() const {
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x_);
    auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v_);
    auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w_);
    auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), q_);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_);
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

  // ---- small device helpers ----------------------------------------------------------------------
  KOKKOS_INLINE_FUNCTION static Vec3 row(const View<double* [3]>& a, int i) { return Vec3(a(i, 0), a(i, 1), a(i, 2)); }
  KOKKOS_INLINE_FUNCTION static void set_row(const View<double* [3]>& a, int i, const Vec3& v) {
    a(i, 0) = v.x(), a(i, 1) = v.y(), a(i, 2) = v.z();
  }
  KOKKOS_INLINE_FUNCTION static Quat quat(const View<double* [4]>& q, int i) { return Quat(q(i, 0), q(i, 1), q(i, 2), q(i, 3)); }

  // ---- 1, 2: predictor and rotation ----------------------------------------------------------------
  // Also finds how far the particles have moved since the last candidate search (the skin check).
  void predict() {
    geometry_valid_ = false;
    const double dt = config_.dt_s, m = monomer_.mass_kg, inertia = monomer_.inertia_kg_m2;
    auto x = x_;
    auto x_old = x_old_;
    auto x_search = x_at_search_;
    auto v = v_;
    auto w = w_;
    auto f = f_old_;
    auto t = t_old_;
    auto q = q_;
    Kokkos::parallel_reduce(
        "dustagg::predict", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, typename LargestMove::value_type& largest) {
          const Vec3 moved = row(x_old, p) + (row(v, p) * dt + row(f, p) * (dt * dt / (2.0 * m)));  // the reference's association
          set_row(x, p, moved);
          const double d2 = (moved - row(x_search, p)).squaredNorm();
          if (!(d2 <= largest.val)) largest.val = d2, largest.loc = p;  // NaN propagates, forcing a new search
          const Vec3 spin = row(w, p) + row(t, p) * (dt / (2.0 * inertia));
          const double angle = spin.norm() * dt;
          if (angle > 0.0) {
            Quat turned = Quat(Eigen::AngleAxisd(angle, spin.normalized())) * quat(q, p);
            turned.normalize();
            q(p, 0) = turned.w(), q(p, 1) = turned.x(), q(p, 2) = turned.y(), q(p, 3) = turned.z();
          }
        },
        LargestMove(largest_move_));
  }

  // ---- 3a: cell list and touching pairs ----------------------------------------------------------
  KOKKOS_INLINE_FUNCTION static std::int64_t cell_of(double coordinate, double width) { return cell_index(coordinate, width); }
  // The x cell index of a particle of `group`: each group gets its own region of the cell grid, a
  // million cells apart (an odd stride, so the regions also land in different buckets of the hash), and
  // overlapping ensemble members rarely share a bucket.
  KOKKOS_INLINE_FUNCTION static std::int64_t group_cell(int group, double x, double width) {
    return cell_of(x, width) + static_cast<std::int64_t>(group) * 1000003;
  }
  // Linear cell hash, bucket = (ix A + iy B + iz) mod 2^k. A and B are chosen on the host so that
  // the 27 cells around any cell fall into 27 different buckets; a bucket may still hold far-away
  // cells, which the distance check rejects.
  struct CellHash {
    std::uint64_t a, b, mask;
    KOKKOS_INLINE_FUNCTION int operator()(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
      return static_cast<int>((static_cast<std::uint64_t>(ix) * a + static_cast<std::uint64_t>(iy) * b +
                               static_cast<std::uint64_t>(iz)) & mask);
    }
  };
  static CellHash make_cell_hash(int buckets) {
    const std::uint64_t mask = static_cast<std::uint64_t>(buckets) - 1;
    const auto neighbours_distinct = [mask](std::uint64_t a, std::uint64_t b) {
      // No difference of two neighbour offsets (each coordinate in -2..2) may vanish modulo 2^k.
      for (int dx = -2; dx <= 2; ++dx)
        for (int dy = -2; dy <= 2; ++dy)
          for (int dz = -2; dz <= 2; ++dz)
            if ((dx || dy || dz) && ((static_cast<std::uint64_t>(dx) * a + static_cast<std::uint64_t>(dy) * b +
                                      static_cast<std::uint64_t>(dz)) & mask) == 0)
              return false;
      return true;
    };
    // Large odd multipliers (golden-ratio fractions of 2^k) spread cells over the buckets; the first
    // pair that keeps neighbours apart wins. (25, 5) always does for 2^k >= 128, as a last resort.
    std::uint64_t a = static_cast<std::uint64_t>(0.618034 * buckets) | 1, b = static_cast<std::uint64_t>(0.381966 * buckets) | 1;
    for (int attempt = 0; attempt < 1000; ++attempt, a += 2, b += 4)
      if (neighbours_distinct(a, b)) return {a, b, mask};
    return {25, 5, mask};
  }

  // Verlet skin: the cell search collects candidate partners within 2r + skin and is repeated only when
  // some particle has moved more than skin/2 since (then no pair can have come from beyond 2r + skin to
  // within 2r unseen). Every step filters the candidates down to the touching pairs.
  static constexpr int candidates_per_particle = 32;
  double skin_m() const { return config_.numerics.skin_radii * monomer_.radius_m; }

  void find_touching_pairs() {
    if (!candidates_valid()) search_candidates();
    filter_candidates();
  }

  // A pair can have come from beyond 2r + skin to within 2r unseen only if the two together moved more
  // than the skin since the search: the largest move and the next largest bound that. The largest is
  // measured in predict(); the next is looked for only when the largest alone passes half the skin (one
  // fast projectile over a resting cake then waits twice as long for a new search).
  bool candidates_valid() const {
    if (candidate_count_.extent(0) == 0) return false;
    const double skin = skin_m(), largest2 = largest_move_.val;
    if (largest2 < 0.25 * skin * skin) return true;
    if (!(largest2 < skin * skin)) return false;  // also NaN
    auto x = x_;
    auto x_search = x_at_search_;
    const int mover = largest_move_.loc;
    double next2 = 0.0;
    Kokkos::parallel_reduce(
        "dustagg::next_largest_move", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, double& below) {
          const double d2 = (row(x, p) - row(x_search, p)).squaredNorm();
          if (p != mover && d2 > below) below = d2;
        },
        Kokkos::Max<double>(next2));
    return std::sqrt(largest2) + std::sqrt(std::max(0.0, next2)) < skin;
  }

  void search_candidates() {
    const double width = 2.0 * monomer_.radius_m + skin_m(), reach2 = width * width;
    int buckets = 128;
    while (buckets < 2 * n_) buckets *= 2;
    if (static_cast<int>(bucket_start_.extent(0)) != buckets + 1 || candidate_count_.extent(0) == 0) {
      bucket_start_ = View<int*>("bucket_start", buckets + 1);
      bucket_fill_ = View<int*>("bucket_fill", buckets);
      sorted_ = View<int*>("sorted", n_);
      new_pair_count_ = View<int*>("new_pair_count", n_ + 1);
      new_partners_ = View<int**>("new_partners", n_, slots_per_particle);
      candidates_ = View<int**>("candidates", n_, candidates_per_particle);
      candidate_count_ = View<int*>("candidate_count", n_);
      free_candidates_ = View<int**>("free_candidates", n_, candidates_per_particle);
      free_count_ = View<int*>("free_candidate_count", n_);
      x_at_search_ = View<double* [3]>("x_at_search", n_);
      cell_hash_ = make_cell_hash(buckets);
    }
    const CellHash hash = cell_hash_;
    auto x = x_;
    auto start = bucket_start_;
    auto fill = bucket_fill_;
    auto sorted = sorted_;
    auto candidates = candidates_;
    auto candidate_count = candidate_count_;
    auto id = id_;
    auto group = group_;
    Kokkos::deep_copy(start, 0);
    Kokkos::deep_copy(fill, 0);
    Kokkos::deep_copy(x_at_search_, x_);
    largest_move_.val = 0.0;
    const int n = n_;
    // Counting sort of particles by hashed cell.
    Kokkos::parallel_for(
        "dustagg::cell_count", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int p) {
          Kokkos::atomic_add(&start(hash(group_cell(group(p), x(p, 0), width), cell_of(x(p, 1), width), cell_of(x(p, 2), width)) + 1), 1);
        });
    Kokkos::parallel_scan(
        "dustagg::cell_offsets", Kokkos::RangePolicy<Space>(0, buckets + 1),
        KOKKOS_LAMBDA(const int b, int& sum, const bool final) {
          const int here = start(b);
          sum += here;
          if (final) start(b) = sum;
        });
    Kokkos::parallel_for(
        "dustagg::cell_fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int p) {
          const int b = hash(group_cell(group(p), x(p, 0), width), cell_of(x(p, 1), width), cell_of(x(p, 2), width));
          sorted(start(b) + Kokkos::atomic_fetch_add(&fill(b), 1)) = p;
        });
    // Candidates j > i within 2r + skin, each list sorted by j.
    int most = 0;
    Kokkos::parallel_reduce(
        "dustagg::candidate_pairs", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int i, int& largest) {
          const std::int64_t cx = group_cell(group(i), x(i, 0), width), cy = cell_of(x(i, 1), width), cz = cell_of(x(i, 2), width);
          int found = 0;
          for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dz = -1; dz <= 1; ++dz) {
                const int b = hash(cx + dx, cy + dy, cz + dz);
                for (int k = start(b); k < start(b + 1); ++k) {
                  const int j = sorted(k);
                  if (id(j) <= id(i)) continue;  // each pair once, the lower original id first
                  if (group(j) != group(i)) continue;  // a hash collision with another ensemble member
                  const double ddx = x(i, 0) - x(j, 0), ddy = x(i, 1) - x(j, 1), ddz = x(i, 2) - x(j, 2);
                  if (!(ddx * ddx + ddy * ddy + ddz * ddz < reach2)) continue;  // NaN is never a candidate
                  if (found < candidates_per_particle) {
                    int u = found;  // insertion into the sorted list
                    for (; u > 0 && id(candidates(i, u - 1)) > id(j); --u) candidates(i, u) = candidates(i, u - 1);
                    candidates(i, u) = j;
                  }
                  ++found;
                }
              }
          candidate_count(i) = found;
          if (found > largest) largest = found;
        },
        Kokkos::Max<int>(most));
    free_candidates_valid_ = false;
    if (most > candidates_per_particle)
      throw std::runtime_error(fmt::format("more than {} particles within 2r + skin of one particle at step {} (overlapping state?)",
                                           int(candidates_per_particle), step_count_));
  }

  // The touching pairs (j > i, d < 2r) among the candidates that are not contacts yet, per particle in
  // candidate (original id) order; a step in which nothing touches anew (most steps) ends here. Only
  // the free candidates are looked at: a contact's partner needs no distance check.
  void filter_candidates() {
    if (!free_candidates_valid_) list_free_candidates();
    const double touch2 = 4.0 * monomer_.radius_m * monomer_.radius_m;
    auto x = x_;
    auto free_candidates = free_candidates_;
    auto free_count = free_count_;
    auto count = new_pair_count_;
    auto partners = new_partners_;
    int overfull = 0;
    Kokkos::parallel_reduce(
        "dustagg::new_touching_pairs", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int i, int& found_total, int& overfull_particles) {
          int found = 0;
          for (int c = 0; c < free_count(i); ++c) {
            const int j = free_candidates(i, c);
            const double ddx = x(i, 0) - x(j, 0), ddy = x(i, 1) - x(j, 1), ddz = x(i, 2) - x(j, 2);
            if (!(ddx * ddx + ddy * ddy + ddz * ddz < touch2)) continue;  // NaN never touches
            if (found < slots_per_particle) partners(i, found) = j;
            ++found;
          }
          count(i) = found;
          found_total += found;
          if (found > slots_per_particle) ++overfull_particles;
        },
        n_new_pairs_, overfull);
    // More new touching partners than a particle has slots cannot all become contacts: a capacity error.
    if (overfull > 0)
      throw std::runtime_error(fmt::format("contact capacity exceeded: a particle touches more than {} others at step {}",
                                           int(slots_per_particle), step_count_));
  }

  // Each particle's candidates that are not its contacts (a contact is known when i's slots hold j as
  // a second particle), in candidate order. Listed anew after the candidates or the contacts changed.
  void list_free_candidates() {
    auto candidates = candidates_;
    auto candidate_count = candidate_count_;
    auto free_candidates = free_candidates_;
    auto free_count = free_count_;
    auto slot_partner = slot_partner_;
    auto slot_count = slot_count_;
    Kokkos::parallel_for(
        "dustagg::free_candidates", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int i) {
          int kept = 0;
          for (int c = 0; c < candidate_count(i) && c < candidates_per_particle; ++c) {
            const int j = candidates(i, c);
            bool known = false;
            for (int s = 0; s < slot_count(i); ++s) known = known || slot_partner(i, s) == j;
            if (!known) free_candidates(i, kept++) = j;
          }
          free_count(i) = kept;
        });
    free_candidates_valid_ = true;
  }

  // ---- locality -----------------------------------------------------------------------------------
  // Every sort_interval steps the particles are stored along a Morton curve of their cells, and the
  // contacts by their first particle, so that a kernel's neighbours sit close in memory (samples come in
  // growth order). Storage order changes no result: a contact keeps its lower original id first and
  // every particle sums its contacts in original-id order.
  static constexpr int sort_interval = 50;

  KOKKOS_INLINE_FUNCTION static std::uint64_t spread_bits(std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  }

  // The lowest cell index along each axis (the Morton curve starts there).
  void lowest_cells(std::int64_t lo[3]) const {
    const double width = 2.0 * monomer_.radius_m;
    auto x = x_;
    for (int a = 0; a < 3; ++a) {
      lo[a] = 0;
      Kokkos::parallel_reduce(
          "dustagg::lowest_cell", Kokkos::RangePolicy<Space>(0, n_),
          KOKKOS_LAMBDA(const int k, std::int64_t& low) {
            const std::int64_t c = cell_of(x(k, a), width);
            if (c < low) low = c;
          },
          Kokkos::Min<std::int64_t>(lo[a]));
    }
  }

  // Kokkos::BinSort's binning by key, with ties broken by an original id: the order it gives depends on
  // the keys and ids alone, not on the order the elements came in (a resumed run, whose engine starts in
  // the original order, then stores everything as the uninterrupted one does, and so sums its energies
  // in the same order).
  template <class KeyView>
  struct ThenById {
    Kokkos::BinOp1D<KeyView> bins;
    View<int*> tie;
    template <class Keys>
    KOKKOS_INLINE_FUNCTION int bin(Keys& keys, const int& i) const { return bins.bin(keys, i); }
    KOKKOS_INLINE_FUNCTION int max_bins() const { return bins.max_bins(); }
    template <class Keys, class I1, class I2>
    KOKKOS_INLINE_FUNCTION bool operator()(Keys& keys, I1& i1, I2& i2) const {
      return keys(i1) < keys(i2) || (keys(i1) == keys(i2) && tie(i1) < tie(i2));
    }
  };

  // Everything on the device: the Morton keys, their order (Kokkos::BinSort, ties by original id), and
  // the permutations; the contacts then by their first particle, ties by the partner's original id.
  void sort_for_locality() {
    const double width = 2.0 * monomer_.radius_m;
    std::int64_t lo[3];
    lowest_cells(lo);
    const std::int64_t lo_x = lo[0], lo_y = lo[1], lo_z = lo[2];
    ensure_extent(morton_keys_, "morton_keys", n_);
    auto keys = morton_keys_;
    auto x = x_;
    std::uint64_t largest_key = 0;
    Kokkos::parallel_reduce(
        "dustagg::morton_keys", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int k, std::uint64_t& largest) {
          const std::int64_t c[3] = {cell_of(x(k, 0), width) - lo_x, cell_of(x(k, 1), width) - lo_y, cell_of(x(k, 2), width) - lo_z};
          std::uint64_t key = 0;
          for (int a = 0; a < 3; ++a)
            key |= spread_bits(static_cast<std::uint64_t>(c[a] < 0x1fffff ? c[a] : 0x1fffff)) << a;
          keys(k) = key;
          if (key > largest) largest = key;
        },
        Kokkos::Max<std::uint64_t>(largest_key));
    using KeyView = View<std::uint64_t*>;
    Kokkos::BinSort<KeyView, ThenById<KeyView>> particle_sort(
        keys, ThenById<KeyView>{Kokkos::BinOp1D<KeyView>(n_, 0, std::max<std::uint64_t>(largest_key, 1)), id_}, /*sort_within_bins=*/true);
    particle_sort.create_permute_vector();
    ensure_extent(order_from_, "particle_order", n_), ensure_extent(order_to_, "particle_inverse", n_);
    const View<int*> from = order_from_, to = order_to_;
    const auto sorted = particle_sort.get_permute_vector();  // new position -> old position
    Kokkos::parallel_for(
        "dustagg::particle_order", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int k) {
          from(k) = static_cast<int>(sorted(k));
          to(static_cast<int>(sorted(k))) = k;
        });
    reorder_particles();
    // Contacts: ordered by their first particle's new position.
    ensure_extent(contact_order_, "contact_order", capacity_);
    const View<int*> cfrom = contact_order_;
    if (n_contacts_ > 0) {
      // One bin per first particle, its contacts in their partners' original order.
      const auto first = Kokkos::subview(cur_.ci, std::make_pair(0, n_contacts_));
      using FirstView = decltype(first);
      ensure_extent(contact_partner_id_, "contact_partner_id", capacity_);
      auto partner_id = contact_partner_id_;
      auto cj = cur_.cj;
      auto id = id_;
      Kokkos::parallel_for(
          "dustagg::partner_ids", Kokkos::RangePolicy<Space>(0, n_contacts_), KOKKOS_LAMBDA(const int c) { partner_id(c) = id(cj(c)); });
      Kokkos::BinSort<FirstView, ThenById<FirstView>> contact_sort(
          first, ThenById<FirstView>{Kokkos::BinOp1D<FirstView>(n_, 0, std::max(n_, 1)), partner_id}, /*sort_within_bins=*/true);
      contact_sort.create_permute_vector();
      const auto sorted = contact_sort.get_permute_vector();
      Kokkos::parallel_for(
          "dustagg::contact_order", Kokkos::RangePolicy<Space>(0, n_contacts_),
          KOKKOS_LAMBDA(const int c) { cfrom(c) = static_cast<int>(sorted(c)); });
    }
    // Into the survivors' buffer (scratch between steps), each array swapped back in.
    const int m = n_contacts_;
    permute_rows(cur_.ci, next_.ci, cfrom, m), permute_rows(cur_.cj, next_.cj, cfrom, m);
    permute_rows(cur_.is_new, next_.is_new, cfrom, m);
    permute_rows(cur_.normal_old, next_.normal_old, cfrom, m), permute_rows(cur_.delta_old, next_.delta_old, cfrom, m);
    if constexpr (Fx::pointers) permute_rows(cur_.b1, next_.b1, cfrom, m), permute_rows(cur_.b2, next_.b2, cfrom, m);
    if constexpr (Fx::twisting) permute_rows(cur_.twist, next_.twist, cfrom, m);
    if constexpr (Fx::damping_history) permute_rows(cur_.damping_old, next_.damping_old, cfrom, m);
    if constexpr (Fx::pointers || Fx::twisting) permute_rows(cur_.springs_old, next_.springs_old, cfrom, m);
    geometry_valid_ = false;
    rebuild_slots();
    permute_candidates(from, to);
  }

  // Every particle row moves from order_from_(k) to k (order_to_ the inverse), its wall contacts with it,
  // and the contacts are renumbered (their own order is left as it is).
  void reorder_particles() {
    const View<int*> from = order_from_, to = order_to_;
    for (View<double* [3]>* v : {&x_, &v_, &w_, &f_, &t_}) permute_rows(*v, spare_rows3_, from, n_);
    permute_rows(q_, spare_rows4_, from, n_);
    permute_rows(id_, spare_ints_, from, n_);
    permute_rows(group_, spare_ints_, from, n_);
    permute_wall_contacts(from);
    ContactArrays a = cur_;
    Kokkos::parallel_for(
        "dustagg::renumber_contacts", Kokkos::RangePolicy<Space>(0, n_contacts_), KOKKOS_LAMBDA(const int c) {
          a.ci(c) = to(a.ci(c));
          a.cj(c) = to(a.cj(c));
        });
  }

  // The skin candidates follow their particles, renumbered (each list stays sorted: it is ordered by
  // original id), so a reordering costs no new search.
  void permute_candidates(const View<int*>& from, const View<int*>& to) {
    if (candidate_count_.extent(0) == 0) return;
    if (spare_candidates_.extent(0) != candidates_.extent(0))
      spare_candidates_ = View<int**>(Kokkos::view_alloc(Kokkos::WithoutInitializing, candidates_.label()), n_, int(candidates_per_particle));
    ensure_extent(spare_ints_, candidate_count_.label(), n_);
    auto moved = spare_candidates_;
    auto moved_count = spare_ints_;
    auto source = candidates_;
    auto source_count = candidate_count_;
    Kokkos::parallel_for(
        "dustagg::permute_candidates", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int k) {
          const int old = from(k);
          moved_count(k) = source_count(old);
          for (int u = 0; u < source_count(old); ++u) moved(k, u) = to(source(old, u));
        });
    std::swap(candidates_, spare_candidates_);
    std::swap(candidate_count_, spare_ints_);
    free_candidates_valid_ = false;
    permute_rows(x_at_search_, spare_rows3_, from, n_);
  }

  // A particle's wall contacts move with it.
  void permute_wall_contacts(const View<int*>& from) {
    if (n_walls_ == 0) return;
    auto moved = wall_contact_spare_;
    auto source = wall_contact_;
    const int walls = n_walls_;
    Kokkos::parallel_for(
        "dustagg::permute_walls", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int k) {
          for (int w = 0; w < walls; ++w) moved(k * walls + w) = source(from(k) * walls + w);
        });
    std::swap(wall_contact_, wall_contact_spare_);
    permute_rows(wall_in_contact_, spare_ints_, from, n_);
  }

  // A view of `extent` rows, allocated (uninitialised) only when it has another size: a sort allocates
  // nothing after the first (a fresh allocation costs page faults and a clear on a CPU, a synchronising
  // cudaMalloc on a GPU).
  template <class V>
  static void ensure_extent(V& view, const std::string& label, int extent) {
    if (static_cast<int>(view.extent(0)) != extent) view = V(Kokkos::view_alloc(Kokkos::WithoutInitializing, label), extent);
  }

  // view(k) = old view(from(k)) for k < count, written into `spare` (of the same shape) and swapped in, so
  // that `spare` then holds the old storage for the next view of that shape; rows from count on are
  // unused (two overloads: nvcc rejects first captures in if constexpr).
  template <class Row>
  void permute_rows(View<Row*>& view, View<Row*>& spare, const View<int*>& from, int count) {
    ensure_extent(spare, view.label(), static_cast<int>(view.extent(0)));
    auto moved = spare;
    auto source = view;
    Kokkos::parallel_for(
        "dustagg::permute", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int k) { moved(k) = source(from(k)); });
    std::swap(view, spare);
  }
  template <int Columns>
  void permute_rows(View<double* [Columns]>& view, View<double* [Columns]>& spare, const View<int*>& from, int count) {
    ensure_extent(spare, view.label(), static_cast<int>(view.extent(0)));
    auto moved = spare;
    auto source = view;
    Kokkos::parallel_for(
        "dustagg::permute", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int k) {
          for (int c = 0; c < Columns; ++c) moved(k, c) = source(from(k), c);
        });
    std::swap(view, spare);
  }

  // ---- 3b: contact update ------------------------------------------------------------------------
  // Initial contacts: every touching pair, zero displacement, delta_old = delta (physics.md §10.6).
  void adopt_initial_contacts() {
    n_contacts_ = 0;
    append_new_contacts(/*initial=*/true);
    rebuild_slots();
  }

  void update_contacts() {
    const double r = monomer_.radius_m;
    const ContactLaw law = law_;
    const double inertia = monomer_.inertia_kg_m2, dt = config_.dt_s;
    const TangentialSwitches fx{Fx::rolling, Fx::sliding, Fx::twisting};
    ContactArrays a = cur_, b = next_;
    auto q = q_;
    auto w = w_;
    auto t_old = t_old_;
    auto normal_now = contact_normal_;
    auto distance = contact_distance_;
    // This step's geometry of every contact, which also tells how many break.
    const int broken = measure_contacts();
    if (broken == 0) {
      if (append_new_contacts(/*initial=*/false) > 0) rebuild_slots();  // unchanged contacts keep their slots
      return;
    }
    // Broken contacts: book their losses (physics.md §2.4, contact_interaction.hpp) and drop them.
    double lost_contact = 0, lost_damping = 0, lost_rolling = 0, lost_sliding = 0, lost_twisting = 0;
    const double potential_at_break = jkr_potential(law, law.a_break_m);
    Kokkos::parallel_reduce(
        "dustagg::broken_contacts", Kokkos::RangePolicy<Space>(0, n_contacts_),
        KOKKOS_LAMBDA(const int c, double& contact, double& damping, double& rolling, double& sliding, double& twisting) {
          const int i = a.ci(c), j = a.cj(c);
          const double compression = 2.0 * r - distance(c);  // as measured above
          if (!jkr_contact_breaks(law, compression)) return;
          contact += potential_at_break;
          if (Fx::damping_history) damping += 0.5 * a.damping_old(c) * (compression - a.delta_old(c));
          if (Fx::pointers || Fx::twisting) {
            TangentialHistory h = history(a, c);
            const SpinState spin{row(w, i), row(w, j), row(t_old, i), row(t_old, j)};
            const TangentialInteraction end = tangential_interaction(law, fx, r, inertia, dt, quat(q, i), quat(q, j), spin,
                                                                     row(a.normal_old, c), row(normal_now, c),
                                                                     distance(c), false, h);
            const SpringEnergies last{a.springs_old(c, 0), a.springs_old(c, 1), a.springs_old(c, 2)};
            const SpringEnergies lost = broken_spring_loss(last, end);
            rolling += lost.rolling_J, sliding += lost.sliding_J, twisting += lost.twisting_J;
          }
        },
        lost_contact, lost_damping, lost_rolling, lost_sliding, lost_twisting);
    ledger_.dissipated_contact_J += lost_contact;
    ledger_.dissipated_damping_J += lost_damping;
    ledger_.dissipated_rolling_J += lost_rolling;
    ledger_.dissipated_sliding_J += lost_sliding;
    ledger_.dissipated_twisting_J += lost_twisting;
    // Survivors keep their order and history; their geometry is measured again before the forces.
    int kept = 0;
    Kokkos::parallel_scan(
        "dustagg::keep_contacts", Kokkos::RangePolicy<Space>(0, n_contacts_),
        KOKKOS_LAMBDA(const int c, int& position, const bool final) {
          if (jkr_contact_breaks(law, 2.0 * r - distance(c))) return;
          if (final) copy_contact(a, c, b, position);
          ++position;
        },
        kept);
    std::swap(cur_, next_);
    n_contacts_ = kept;
    geometry_valid_ = false;
    append_new_contacts(/*initial=*/false);
    rebuild_slots();
  }

  // This evaluation's normal, distance and contact radius of contact c (of i and j), in contact_normal_,
  // contact_distance_ and contact_radius_; returns its compression.
  KOKKOS_INLINE_FUNCTION static double measure(const View<double* [3]>& x, int i, int j, int c, const View<double* [3]>& normal,
                                               const View<double*>& distance, const View<double*>& radius,
                                               const ContactLaw& law, double r) {
    const Vec3 separation = row(x, i) - row(x, j);
    const double d = separation.norm();
    set_row(normal, c, separation / d);
    distance(c) = d;
    radius(c) = jkr_contact_radius(law, 2.0 * r - d);
    return 2.0 * r - d;
  }

  // Every contact's geometry at the current positions, in a loop of its own: its short body lets a core
  // overlap the chains of divisions and square roots (distance, normal, Newton iterations) of
  // consecutive contacts, which the long force kernel cannot, and the force kernel then reads no
  // partner positions. Returns how many contacts are stretched beyond breaking.
  int measure_contacts() {
    const double r = monomer_.radius_m;
    const ContactLaw law = law_;
    ContactArrays a = cur_;
    auto x = x_;
    auto normal = contact_normal_;
    auto distance = contact_distance_;
    auto radius = contact_radius_;
    int broken = 0;
    if (contacts_in_lanes()) {
      broken = measure_contacts_by_batch(x, a, normal, distance, radius, law, r);
    } else {
      Kokkos::parallel_reduce(
          "dustagg::contact_geometry", Kokkos::RangePolicy<Space>(0, n_contacts_),
          KOKKOS_LAMBDA(const int c, int& count) {
            if (jkr_contact_breaks(law, measure(x, a.ci(c), a.cj(c), c, normal, distance, radius, law, r))) ++count;
          },
          broken);
    }
    geometry_valid_ = true;
    return broken;
  }

  // The host form of measure_contacts: batches of lane_count contacts in SIMD lanes, the last,
  // incomplete one contact by contact.
  int measure_contacts_by_batch(const View<double* [3]>& x, const ContactArrays& a, const View<double* [3]>& normal,
                                const View<double*>& distance, const View<double*>& radius, const ContactLaw& law,
                                double r) {
    int broken = 0;
#if defined(DUSTAGG_HOST_LANES)
    const int n_contacts = n_contacts_, batches = (n_contacts + lane_count - 1) / lane_count;
    Kokkos::parallel_reduce(
        "dustagg::contact_geometry_in_lanes", Kokkos::RangePolicy<Space>(0, batches),
        [=](const int b, int& count) {
          const int c0 = b * lane_count;
          if (c0 + lane_count <= n_contacts) {
            count += measure_in_lanes(x, a, c0, normal, distance, radius, law, r);
            return;
          }
          for (int c = c0; c < n_contacts; ++c)
            if (jkr_contact_breaks(law, measure(x, a.ci(c), a.cj(c), c, normal, distance, radius, law, r))) ++count;
        },
        broken);
#else
    (void)x, (void)a, (void)normal, (void)distance, (void)radius, (void)law, (void)r;
#endif
    return broken;
  }

  KOKKOS_INLINE_FUNCTION static TangentialHistory history(const ContactArrays& a, int c) {
    TangentialHistory h{Vec3::Zero(), Vec3::Zero(), 0.0};
    if constexpr (Fx::pointers) h.pointer_i_body = row(a.b1, c), h.pointer_j_body = row(a.b2, c);
    if constexpr (Fx::twisting) h.twist_rad = a.twist(c);
    return h;
  }
  KOKKOS_INLINE_FUNCTION static void store_pointers(const ContactArrays& a, int c, const TangentialHistory& h) {
    if constexpr (Fx::pointers) set_row(a.b1, c, h.pointer_i_body), set_row(a.b2, c, h.pointer_j_body);
  }
  KOKKOS_INLINE_FUNCTION static void store_history(const ContactArrays& a, int c, const TangentialHistory& h) {
    store_pointers(a, c, h);
    if constexpr (Fx::twisting) a.twist(c) = h.twist_rad;
  }
  KOKKOS_INLINE_FUNCTION static void copy_contact(const ContactArrays& from, int c, const ContactArrays& to, int d) {
    to.ci(d) = from.ci(c), to.cj(d) = from.cj(c), to.is_new(d) = from.is_new(c);
    set_row(to.normal_old, d, row(from.normal_old, c));
    to.delta_old(d) = from.delta_old(c);
    store_history(to, d, history(from, c));
    if constexpr (Fx::damping_history) to.damping_old(d) = from.damping_old(c);
    if constexpr (Fx::pointers || Fx::twisting)
      for (int k = 0; k < 3; ++k) to.springs_old(d, k) = from.springs_old(c, k);
  }

  // New contacts for the new touching pairs of filter_candidates, appended in (i, j) order; returns how many.
  int append_new_contacts(bool initial) {
    const double r = monomer_.radius_m;
    const int added = n_new_pairs_, base = n_contacts_;
    if (added == 0) return 0;
    if (base + added > capacity_) throw std::runtime_error("contact capacity exceeded");
    const ContactLaw law = law_;
    ContactArrays a = cur_;
    auto x = x_;
    auto x_old = x_old_;
    auto q = q_;
    auto count = new_pair_count_;
    auto partners = new_partners_;
    auto normal_now = contact_normal_;
    auto distance = contact_distance_;
    auto radius = contact_radius_;
    const int n = n_;
    Kokkos::parallel_scan(
        "dustagg::new_offsets", Kokkos::RangePolicy<Space>(0, n + 1),
        KOKKOS_LAMBDA(const int i, int& sum, const bool final) {
          const int here = i < n ? count(i) : 0;
          if (final) count(i) = sum;
          sum += here;
        });
    Kokkos::parallel_for(
        "dustagg::create_contacts", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int i) {
          for (int k = count(i); k < count(i + 1); ++k) {
            const int j = partners(i, k - count(i)), c = base + k;
            const double compression = measure(x, i, j, c, normal_now, distance, radius, law, r);
            const Vec3 normal = row(normal_now, c);
            a.ci(c) = i, a.cj(c) = j;
            set_row(a.normal_old, c, normal);
            // Loaded samples start at delta_old = delta; contacts made in a step from the true
            // compression at the step's start, with the damping rate counted from 0 (physics.md §4a).
            a.delta_old(c) = initial ? compression : 2.0 * r - (row(x_old, i) - row(x_old, j)).norm();
            a.is_new(c) = initial ? 0 : 1;
            store_history(a, c, {quat(q, i).conjugate() * (-normal), quat(q, j).conjugate() * normal, 0.0});
            if (Fx::damping_history) a.damping_old(c) = 0.0;
          }
        });
    if (!initial) ledger_.dissipated_contact_J -= added * jkr_potential(law_, jkr_contact_radius(law_, 0.0));
    n_contacts_ = base + added;
    return added;
  }

  // Per-particle contact slots, sorted by partner index: the gather then adds contributions in the
  // reference engine's order. Beside each slot its partner's stored index, encoded -1 - index where the
  // particle is the contact's second: the gather reads its role there, the search for new pairs its
  // known partners.
  void rebuild_slots() {
    free_candidates_valid_ = false;
    ContactArrays a = cur_;
    auto slot = slot_;
    auto slot_partner = slot_partner_;
    auto slot_count = slot_count_;
    auto id = id_;
    const int capacity = std::min(config_.max_contacts_per_particle, int(slots_per_particle));
    Kokkos::deep_copy(slot_count, 0);
    Kokkos::parallel_for(
        "dustagg::slots", Kokkos::RangePolicy<Space>(0, n_contacts_), KOKKOS_LAMBDA(const int c) {
          const int si = Kokkos::atomic_fetch_add(&slot_count(a.ci(c)), 1);
          if (si < slots_per_particle) slot(a.ci(c), si) = c;
          const int sj = Kokkos::atomic_fetch_add(&slot_count(a.cj(c)), 1);
          if (sj < slots_per_particle) slot(a.cj(c), sj) = c;
        });
    int most = 0;
    Kokkos::parallel_reduce(
        "dustagg::slot_overflow", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, int& largest) {
          if (slot_count(p) > largest) largest = slot_count(p);
        },
        Kokkos::Max<int>(most));
    if (most > capacity) {
      // Name the lowest offending particle, as the reference engine does.
      auto counts = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), slot_count_);
      auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_);
      int first = n_;
      for (int k = 0; k < n_; ++k)
        if (counts(k) > capacity) first = std::min(first, ids(k));
      throw std::runtime_error(fmt::format("contact capacity exceeded: particle {} has more than {} contacts at step {}",
                                           first, capacity, step_count_));
    }
    Kokkos::parallel_for(
        "dustagg::sort_slots", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int p) {
          const auto partner = [&](int c) { return id(a.ci(c) == p ? a.cj(c) : a.ci(c)); };  // original id
          for (int s = 1; s < slot_count(p); ++s)
            for (int u = s; u > 0 && partner(slot(p, u - 1)) > partner(slot(p, u)); --u) {
              const int tmp = slot(p, u);
              slot(p, u) = slot(p, u - 1), slot(p, u - 1) = tmp;
            }
          for (int s = 0; s < slot_count(p); ++s) {
            const int c = slot(p, s);
            slot_partner(p, s) = a.ci(c) == p ? a.cj(c) : -1 - a.ci(c);
          }
        });
  }

  // ---- 4: forces -----------------------------------------------------------------------------------
  // The eight energy channels of one evaluation, reduced in the force kernel.
  struct Channels {
    double &e_n, &e_r, &e_s, &e_t, &d_d, &d_r, &d_s, &d_t;
  };

  // What the force kernel reads and writes. contact_force evaluates one contact on any backend;
  // contact_forces_in_lanes (host compilers) evaluates a batch in SIMD lanes with the same formulas.
  struct ForceKernel {
    ContactArrays a;
    View<double* [4]> q;
    View<double* [3]> w, t_old, cf, cti, ctj, f, t, normal_now;
    View<double*> distance_now, radius;
    ContactLaw law;
    TangentialSwitches fx;
    double r, dt, inertia;
    bool first_evaluation, atomics;
    int n_contacts;
  };

  // How far ahead the force kernel prefetches partner rows on host backends: 16 contacts (about
  // five particles) measured best on a 5e4 BAM2 aggregate, 16.2 -> 14.5 ms (4 and 8: 15 ms).
  static constexpr int prefetch_distance = 16;

  KOKKOS_INLINE_FUNCTION static void prefetch_partner(const ForceKernel& k, int c) {
    // Partner j's rows, a few contacts ahead: j jumps about in storage, i walks through it in order.
    if (c + prefetch_distance < k.n_contacts) {
      const int ahead = k.a.cj(c + prefetch_distance);
      kokkos_compat::prefetch(&k.q(ahead, 0)), kokkos_compat::prefetch(&k.w(ahead, 0));
      kokkos_compat::prefetch(&k.t_old(ahead, 0));
    }
  }

  // The history a contact keeps from this evaluation for the next one.
  KOKKOS_INLINE_FUNCTION static void keep_evaluation(const ForceKernel& k, int c, const Vec3& normal, double compression,
                                                     double damping_N) {
    set_row(k.a.normal_old, c, normal);
    k.a.delta_old(c) = compression;
    if (k.a.is_new(c)) k.a.is_new(c) = 0;
    if (Fx::damping_history) k.a.damping_old(c) = damping_N;
  }

  KOKKOS_INLINE_FUNCTION static void contact_force(const ForceKernel& k, int c, const Channels& s) {
    prefetch_partner(k, c);
    const ContactArrays& a = k.a;
    const int i = a.ci(c), j = a.cj(c);
    const double distance = k.distance_now(c);
    const Vec3 normal = row(k.normal_now, c);
    const double compression = 2.0 * k.r - distance;
    const double damping_old = Fx::damping_history ? a.damping_old(c) : 0.0;
    const NormalInteraction nrm = normal_interaction_at(k.law, Fx::damping, k.dt, k.radius(c), compression, a.delta_old(c),
                                                        a.is_new(c) != 0, damping_old);
    Vec3 force = nrm.force_N * normal, torque_i = Vec3::Zero(), torque_j = Vec3::Zero();
    SpringEnergies elastic, dissipated;
    if (Fx::pointers || Fx::twisting) {
      TangentialHistory h = history(a, c);
      const SpinState spin{row(k.w, i), row(k.w, j), row(k.t_old, i), row(k.t_old, j)};
      const TangentialInteraction t = tangential_interaction(k.law, k.fx, k.r, k.inertia, k.dt, quat(k.q, i), quat(k.q, j),
                                                             spin, row(a.normal_old, c), normal, distance,
                                                             k.first_evaluation, h);
      // Only what changed is written back: the pointers move only in an inelastic correction.
      if (t.pointers_moved) store_pointers(a, c, h);
      if (Fx::twisting) a.twist(c) = h.twist_rad;
      force += t.force_i, torque_i = t.torque_i, torque_j = t.torque_j;
      elastic = t.elastic, dissipated = t.dissipated;
      a.springs_old(c, 0) = elastic.rolling_J, a.springs_old(c, 1) = elastic.sliding_J, a.springs_old(c, 2) = elastic.twisting_J;
    }
    if (k.atomics) {
      for (int d = 0; d < 3; ++d) {
        Kokkos::atomic_add(&k.f(i, d), force[d]), Kokkos::atomic_add(&k.f(j, d), -force[d]);
        Kokkos::atomic_add(&k.t(i, d), torque_i[d]), Kokkos::atomic_add(&k.t(j, d), torque_j[d]);
      }
    } else {
      set_row(k.cf, c, force), set_row(k.cti, c, torque_i), set_row(k.ctj, c, torque_j);
    }
    s.e_n += nrm.potential_J, s.e_r += elastic.rolling_J, s.e_s += elastic.sliding_J, s.e_t += elastic.twisting_J;
    s.d_d += nrm.damping_work_J, s.d_r += dissipated.rolling_J, s.d_s += dissipated.sliding_J, s.d_t += dissipated.twisting_J;
    keep_evaluation(k, c, normal, compression, nrm.damping_N);
  }

#if defined(DUSTAGG_HOST_LANES)
  // Contacts c0 ... c0 + lane_count - 1 loaded into lanes: a value of each contact, or a row of a view
  // at an index the contact gives (itself, or one of its particles).
  struct LaneBatch {
    int c0;
    template <class ValueOf>
    Lanes lanes(const ValueOf& value_of) const {
      return Lanes([&](auto l) { return double(value_of(c0 + int(l))); });
    }
    template <class Index>
    Vector3<Lanes> vector(const View<double* [3]>& v, const Index& index) const {
      return Vector3<Lanes>(lanes([&](int c) { return v(index(c), 0); }), lanes([&](int c) { return v(index(c), 1); }),
                            lanes([&](int c) { return v(index(c), 2); }));
    }
  };

  // The geometry of measure() for a batch of contacts in lanes (the contact-radius solve stops lane
  // by lane where the scalar one stops); returns how many of them are stretched beyond breaking.
  __attribute__((flatten)) static int measure_in_lanes(const View<double* [3]>& x, const ContactArrays& a, int c0,
                                                       const View<double* [3]>& normal, const View<double*>& distance,
                                                       const View<double*>& radius, const ContactLaw& law, double r) {
    const LaneBatch batch{c0};
    const Vector3<Lanes> separation =
        batch.vector(x, [&](int c) { return a.ci(c); }) - batch.vector(x, [&](int c) { return a.cj(c); });
    const Lanes d = math::sqrt(squared_norm(separation));
    const Vector3<Lanes> unit = separation / d;
    const Lanes compression = 2.0 * r - d;
    const Lanes contact_radius = jkr_contact_radius(law, compression);
    int broken = 0;
    for (int l = 0; l < lane_count; ++l) {
      const int c = c0 + l;
      for (int k = 0; k < 3; ++k) normal(c, k) = unit[k][l];
      distance(c) = d[l], radius(c) = contact_radius[l];
      broken += jkr_contact_breaks(law, compression[l]);
    }
    return broken;
  }

  // Contacts c0 ... c0 + lane_count - 1 in the lanes of one register, with stored forces (no atomics) and
  // after the first evaluation. Each lane computes what contact_force computes, to the bit, and the
  // energies are added lane by lane in contact order, as contact_force adds them. Returns false, having
  // written nothing, when a spring of the batch slips: the inelastic corrections run per contact.
  // Everything it calls is inlined (flatten): the lanes then stay in registers instead of passing
  // through the stack between the helpers (forces of a 5e4 BAM2 aggregate 10.5 -> 9.4 ms on one core).
  __attribute__((flatten)) static bool contact_forces_in_lanes(const ForceKernel& k, int c0, const Channels& s) {
    const ContactArrays& a = k.a;
    const LaneBatch batch{c0};
    const auto contact = [](int c) { return c; };
    const auto first = [&](int c) { return a.ci(c); };
    const auto second = [&](int c) { return a.cj(c); };
    const auto orientation = [&](const auto& index) {
      const auto component = [&](int d) { return batch.lanes([&](int c) { return k.q(index(c), d); }); };
      return Eigen::Quaternion<Lanes>(component(0), component(1), component(2), component(3));
    };
    for (int l = 0; l < lane_count; ++l) prefetch_partner(k, c0 + l);
    const Vector3<Lanes> normal = batch.vector(k.normal_now, contact);
    const Lanes distance = batch.lanes([&](int c) { return k.distance_now(c); });
    TangentialInteractionOf<Lanes> tan;
    Lanes twist(0.0);
    if constexpr (Fx::pointers || Fx::twisting) {
      SpringStretch<Lanes> stretch{Vector3<Lanes>::Zero(), Vector3<Lanes>::Zero()};
      if constexpr (Fx::pointers) {
        stretch = spring_stretch(k.law, k.fx, k.r, rotate(orientation(first), batch.vector(a.b1, contact)),
                                 rotate(orientation(second), batch.vector(a.b2, contact)), normal);
        if (any(slips(k.law, stretch))) return false;
      }
      if constexpr (Fx::twisting) twist = batch.lanes([&](int c) { return a.twist(c); });
      const SpinStateOf<Lanes> spin{batch.vector(k.w, first), batch.vector(k.w, second), batch.vector(k.t_old, first),
                                    batch.vector(k.t_old, second)};
      add_spring_forces(k.law, k.fx, k.r, k.inertia, k.dt, spin, batch.vector(a.normal_old, contact), normal, distance, false,
                        stretch, twist, tan);
    }
    const Lanes compression = 2.0 * k.r - distance;
    const Lanes damping_old = Fx::damping_history ? batch.lanes([&](int c) { return a.damping_old(c); }) : Lanes(0.0);
    const LaneMask is_new = batch.lanes([&](int c) { return a.is_new(c); }) != 0.0;
    const NormalInteractionOf<Lanes> nrm =
        normal_interaction_at(k.law, Fx::damping, k.dt, batch.lanes([&](int c) { return k.radius(c); }), compression,
                              batch.lanes([&](int c) { return a.delta_old(c); }), is_new, damping_old);
    const Vector3<Lanes> force = nrm.force_N * normal + tan.force_i;
    for (int l = 0; l < lane_count; ++l) {
      const int c = c0 + l;
      for (int d = 0; d < 3; ++d) k.cf(c, d) = force[d][l], k.cti(c, d) = tan.torque_i[d][l], k.ctj(c, d) = tan.torque_j[d][l];
      if constexpr (Fx::twisting) a.twist(c) = twist[l];
      if constexpr (Fx::pointers || Fx::twisting) {
        a.springs_old(c, 0) = tan.elastic.rolling_J[l], a.springs_old(c, 1) = tan.elastic.sliding_J[l];
        a.springs_old(c, 2) = tan.elastic.twisting_J[l];
      }
      s.e_n += nrm.potential_J[l], s.e_r += tan.elastic.rolling_J[l], s.e_s += tan.elastic.sliding_J[l];
      s.e_t += tan.elastic.twisting_J[l], s.d_d += nrm.damping_work_J[l], s.d_r += tan.dissipated.rolling_J[l];
      s.d_s += tan.dissipated.sliding_J[l], s.d_t += tan.dissipated.twisting_J[l];
      keep_evaluation(k, c, Vec3(normal[0][l], normal[1][l], normal[2][l]), compression[l], nrm.damping_N[l]);
    }
    return true;
  }
#endif

  // Whether this backend evaluates contacts (geometry and forces) in SIMD lanes: host spaces, host compilers.
  static constexpr bool contacts_in_lanes() {
#if defined(DUSTAGG_HOST_LANES)
    return std::is_same<memory_space, Kokkos::HostSpace>::value;
#else
    return false;
#endif
  }

  void compute_forces(bool first_evaluation) {
    const bool atomics = config_.numerics.atomic_accumulation;
    if (atomics) Kokkos::deep_copy(f_, 0.0), Kokkos::deep_copy(t_, 0.0);
    if (!geometry_valid_) measure_contacts();
    const ForceKernel k{cur_, q_, w_, t_old_, cf_, cti_, ctj_, f_, t_, contact_normal_, contact_distance_, contact_radius_,
                        law_, TangentialSwitches{Fx::rolling, Fx::sliding, Fx::twisting}, monomer_.radius_m, config_.dt_s,
                        monomer_.inertia_kg_m2, first_evaluation, atomics, n_contacts_};
    // The energy channels are summed in the kernel (one pass, no per-contact energy terms stored).
    double sums[n_wall_channels] = {};
    if (contacts_in_lanes() && !atomics && !first_evaluation) {
      contact_forces_by_batch(k, sums);
    } else {
      Kokkos::parallel_reduce(
          "dustagg::contact_forces", Kokkos::RangePolicy<Space>(0, n_contacts_),
          KOKKOS_LAMBDA(const int c, double& e_n, double& e_r, double& e_s, double& e_t, double& d_d, double& d_r,
                        double& d_s, double& d_t) { contact_force(k, c, Channels{e_n, e_r, e_s, e_t, d_d, d_r, d_s, d_t}); },
          sums[e_normal], sums[e_rolling], sums[e_sliding], sums[e_twisting], sums[d_damping], sums[d_rolling],
          sums[d_sliding], sums[d_twisting]);
    }
    if (!atomics) gather();
    ledger_.elastic_normal_J = ledger_.elastic_rolling_J = ledger_.elastic_sliding_J = ledger_.elastic_twisting_J = 0.0;
    book(sums, 0.0);
    compute_wall_forces(first_evaluation);
  }

  // The host force kernel: batches of lane_count contacts, each in SIMD lanes unless it is the last,
  // incomplete one or a spring in it slips (then contact by contact).
  void contact_forces_by_batch(const ForceKernel& k, double* sums) {
#if defined(DUSTAGG_HOST_LANES)
    const int batches = (k.n_contacts + lane_count - 1) / lane_count;
    Kokkos::parallel_reduce(
        "dustagg::contact_forces_in_lanes", Kokkos::RangePolicy<Space>(0, batches),
        [=](const int b, double& e_n, double& e_r, double& e_s, double& e_t, double& d_d, double& d_r, double& d_s,
            double& d_t) {
          const Channels channels{e_n, e_r, e_s, e_t, d_d, d_r, d_s, d_t};
          const int c0 = b * lane_count, c_end = c0 + lane_count < k.n_contacts ? c0 + lane_count : k.n_contacts;
          if (c_end - c0 == lane_count && contact_forces_in_lanes(k, c0, channels)) return;
          for (int c = c0; c < c_end; ++c) contact_force(k, c, channels);
        },
        sums[e_normal], sums[e_rolling], sums[e_sliding], sums[e_twisting], sums[d_damping], sums[d_rolling], sums[d_sliding],
        sums[d_twisting]);
#else
    (void)k, (void)sums;
#endif
  }

  // Adds one evaluation's energy terms to the ledger: elastic ones describe the state, dissipated ones accumulate.
  void book(const double* sums, double contact_J) {
    ledger_.elastic_normal_J += sums[e_normal];
    ledger_.elastic_rolling_J += sums[e_rolling];
    ledger_.elastic_sliding_J += sums[e_sliding];
    ledger_.elastic_twisting_J += sums[e_twisting];
    ledger_.dissipated_damping_J += sums[d_damping];
    ledger_.dissipated_rolling_J += sums[d_rolling];
    ledger_.dissipated_sliding_J += sums[d_sliding];
    ledger_.dissipated_twisting_J += sums[d_twisting];
    ledger_.dissipated_contact_J += contact_J;
  }

  // Monomer-wall contacts, particle-parallel (each particle owns its wall contacts): added to the
  // particle's force after its pair contributions, wall by wall, as the reference engine does.
  void compute_wall_forces(bool first_evaluation) {
    if (n_walls_ == 0) return;
    const double r = monomer_.radius_m, dt = config_.dt_s, inertia = monomer_.inertia_kg_m2;
    const ContactLaw law = wall_law_;
    const TangentialSwitches fx{Fx::rolling, Fx::sliding, Fx::twisting};
    const int walls = n_walls_;
    auto wall = walls_;
    auto wc = wall_contact_;
    auto in_contact = wall_in_contact_;
    auto x = x_;
    auto x_old = x_old_;
    auto q = q_;
    auto w = w_;
    auto t_old = t_old_;
    auto f = f_;
    auto t = t_;
    double sums[n_wall_channels] = {};
    Kokkos::parallel_reduce(
        "dustagg::wall_forces", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, double& e_n, double& e_r, double& e_s, double& e_t, double& d_d, double& d_r, double& d_s,
                      double& d_t, double& d_c) {
          // A wall step that can do nothing is skipped (it would add zeros): the particle's contact bits
          // and its position decide, without reading its wall contacts.
          const Vec3 xp = row(x, p);
          const int contacts = in_contact(p);
          bool any = contacts != 0;
          for (int k = 0; k < walls && !any; ++k) any = wall_contact_may_act(r, wall(k), xp, false);
          if (!any) return;
          const WallMotion motion{xp, row(x_old, p), quat(q, p), row(w, p), row(t_old, p)};
          Vec3 force = row(f, p), torque = row(t, p);
          int now_in_contact = 0;
          for (int k = 0; k < walls; ++k) {
            if (!wall_contact_may_act(r, wall(k), xp, (contacts >> k) & 1)) continue;
            WallContact& c = wc(p * walls + k);
            const WallStepResult res = wall_contact_step(law, Fx::damping, fx, r, inertia, dt, wall(k), motion, first_evaluation, c);
            now_in_contact |= c.active << k;
            force += res.force_N, torque += res.torque_Nm;
            e_n += res.potential_J, e_r += res.elastic.rolling_J, e_s += res.elastic.sliding_J, e_t += res.elastic.twisting_J;
            d_d += res.damping_work_J, d_r += res.dissipated.rolling_J, d_s += res.dissipated.sliding_J;
            d_t += res.dissipated.twisting_J, d_c += res.contact_J;
          }
          in_contact(p) = now_in_contact;
          set_row(f, p, force), set_row(t, p, torque);
        },
        sums[e_normal], sums[e_rolling], sums[e_sliding], sums[e_twisting], sums[d_damping], sums[d_rolling], sums[d_sliding],
        sums[d_twisting], sums[d_contact]);
    book(sums, sums[d_contact]);
  }

  // Each particle sums its contacts' contributions in partner order (deterministic, no atomics).
  void gather() {
    auto f = f_;
    auto t = t_;
    auto cf = cf_;
    auto cti = cti_;
    auto ctj = ctj_;
    auto slot = slot_;
    auto slot_partner = slot_partner_;
    auto slot_count = slot_count_;
    Kokkos::parallel_for(
        "dustagg::gather", Kokkos::RangePolicy<Space>(0, n_), KOKKOS_LAMBDA(const int p) {
          Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
          for (int s = 0; s < slot_count(p); ++s) {
            const int c = slot(p, s);
            if (slot_partner(p, s) >= 0) force += row(cf, c), torque += row(cti, c);  // p is the first particle
            else force -= row(cf, c), torque += row(ctj, c);
          }
          set_row(f, p, force), set_row(t, p, torque);
        });
  }

  // ---- 5: corrector, and the check that the state is finite ------------------------------------------
  // Returns the lowest stored index of a particle whose position or velocity is not finite (n_: none).
  int correct() {
    const double dt = config_.dt_s, m = monomer_.mass_kg, inertia = monomer_.inertia_kg_m2;
    auto x = x_;
    auto v = v_;
    auto w = w_;
    auto f = f_;
    auto t = t_;
    auto f_old = f_old_;
    auto t_old = t_old_;
    int first_bad = n_;
    Kokkos::parallel_reduce(
        "dustagg::correct", Kokkos::RangePolicy<Space>(0, n_),
        KOKKOS_LAMBDA(const int p, int& lowest) {
          set_row(v, p, row(v, p) + (row(f_old, p) + row(f, p)) * (dt / (2.0 * m)));
          set_row(w, p, row(w, p) + (row(t_old, p) + row(t, p)) * (dt / (2.0 * inertia)));
          bool finite = true;
          for (int k = 0; k < 3; ++k) finite = finite && kokkos_math::isfinite(x(p, k)) && kokkos_math::isfinite(v(p, k));
          if (!finite && p < lowest) lowest = p;
        },
        Kokkos::Min<int>(first_bad));
    return first_bad;
  }

 private:
  EngineConfig config_;
  std::string name_;
  ContactLaw law_, wall_law_;
  Monomer monomer_;
  int n_, n_walls_, capacity_;
  View<Wall*> walls_;
  View<WallContact*> wall_contact_;  // [stored particle * walls + wall]
  View<WallContact*> wall_contact_spare_;  // the permutation's target, swapped with wall_contact_
  View<int*> wall_in_contact_;       // per stored particle: bit k set while it is in contact with wall k
  // The locality sort's orders and the spare storage its permutations write into (one per shape).
  View<int*> order_from_, order_to_, contact_order_, spare_ints_;
  View<std::uint64_t*> morton_keys_;
  View<int*> contact_partner_id_;
  View<double* [3]> spare_rows3_;
  View<double* [4]> spare_rows4_;
  View<int**> spare_candidates_;
  View<double* [3]> x_, v_, w_, f_, t_, f_old_, t_old_, x_old_;
  View<double* [4]> q_;
  View<int*> id_;     // original index of each stored particle
  View<int*> group_;  // its ensemble group: particles of different groups never interact
  ContactArrays cur_, next_;
  View<double* [3]> cf_, cti_, ctj_;
  View<double* [3]> contact_normal_;             // this evaluation's geometry, from measure_contacts
  View<double*> contact_distance_, contact_radius_;
  View<int**> slot_, slot_partner_, new_partners_, candidates_, free_candidates_;
  View<int*> candidate_count_, free_count_;
  bool free_candidates_valid_ = false;  // free_candidates_ agree with the candidates and the slots
  // The largest squared displacement since the last search (m^2) and the stored index that moved it.
  using LargestMove = Kokkos::MaxLoc<double, int>;
  typename LargestMove::value_type largest_move_{};
  bool geometry_valid_ = false;  // contact_normal_, contact_distance_ and contact_radius_ hold the current positions' values
  View<double* [3]> x_at_search_;
  CellHash cell_hash_{};
  View<int*> slot_count_, bucket_start_, bucket_fill_, sorted_, new_pair_count_;
  int n_new_pairs_ = 0, n_contacts_ = 0;
  EnergyLedger ledger_;
  std::int64_t step_count_ = 0;
  mutable Particles host_;
  mutable bool host_valid_ = false;
};

}  // namespace dustagg
