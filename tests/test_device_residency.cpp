// A step keeps its data where the engine keeps it (issue 15): Kokkos's tool hooks count every copy
// between the engine's views and a host mirror and every allocation while an engine steps, for a
// bombarded cake, an ensemble of two cakes in one engine, and an erosion launch between its checks.
// The engine makes its host copies through separate host views on every backend (kernels/host_copies.hpp),
// so a host backend shows the copies a GPU makes; each case also shows that a check's copies are seen,
// so the count can fail. Run on the build's last backend (the GPU in a device build).
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

#include "erosion/erosion_run.hpp"
#include "experiments/cake_walls.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "physics/characteristic.hpp"
#include "test_scenes.hpp"
#include "views.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();

// What the hooks saw since the counter was installed.
struct EventCounts {
  std::int64_t transfers = 0, transfer_bytes = 0;  // deep copies from or to a host mirror
  std::int64_t allocations = 0;                    // of anything, mirrors and the locality sorts' included
  std::int64_t live_bytes = 0;                     // allocated less freed
  std::int64_t reductions = 0;                     // parallel_reduce launches
  std::int64_t searches = 0;                       // of them, candidate searches everywhere
  std::int64_t searches_around_movers = 0;         // and around the movers
  std::int64_t predictor_passes = 0;               // and predictors (the correctors predict the next step)
  std::int64_t energy_bookings = 0;                // book_energies kernels (parallel_for)
};
EventCounts counted;

bool is_mirror(const char* label) {
  const std::size_t n = std::strlen(label), suffix = std::strlen("_mirror");
  return n >= suffix && std::strcmp(label + n - suffix, "_mirror") == 0;
}

void on_deep_copy(Kokkos_Profiling_SpaceHandle, const char* dst_label, const void*, Kokkos_Profiling_SpaceHandle,
                  const char* src_label, const void*, std::uint64_t bytes) {
  if (is_mirror(dst_label) || is_mirror(src_label)) ++counted.transfers, counted.transfer_bytes += static_cast<std::int64_t>(bytes);
}
void on_allocation(Kokkos_Profiling_SpaceHandle, const char*, const void*, std::uint64_t bytes) {
  ++counted.allocations;
  counted.live_bytes += static_cast<std::int64_t>(bytes);
}
void on_deallocation(Kokkos_Profiling_SpaceHandle, const char*, const void*, std::uint64_t bytes) {
  counted.live_bytes -= static_cast<std::int64_t>(bytes);
}
void on_reduction(const char* name, std::uint32_t, std::uint64_t* kernel_id) {
  *kernel_id = 0;
  ++counted.reductions;
  if (std::strcmp(name, "dustagg::candidate_pairs") == 0) ++counted.searches;
  if (std::strcmp(name, "dustagg::sort_candidates") == 0) ++counted.searches_around_movers;
  if (std::strcmp(name, "dustagg::predict") == 0) ++counted.predictor_passes;
}

void on_for(const char* name, std::uint32_t, std::uint64_t* kernel_id) {
  *kernel_id = 0;
  if (std::strcmp(name, "dustagg::book_energies") == 0) ++counted.energy_bookings;
}

// Installs the hooks for its lifetime.
class KokkosEventCounter {
 public:
  KokkosEventCounter() {
    counted = {};
    Kokkos::Tools::Experimental::set_begin_deep_copy_callback(on_deep_copy);
    Kokkos::Tools::Experimental::set_allocate_data_callback(on_allocation);
    Kokkos::Tools::Experimental::set_deallocate_data_callback(on_deallocation);
    Kokkos::Tools::Experimental::set_begin_parallel_reduce_callback(on_reduction);
    Kokkos::Tools::Experimental::set_begin_parallel_for_callback(on_for);
  }
  ~KokkosEventCounter() {
    Kokkos::Tools::Experimental::set_begin_deep_copy_callback(nullptr);
    Kokkos::Tools::Experimental::set_allocate_data_callback(nullptr);
    Kokkos::Tools::Experimental::set_deallocate_data_callback(nullptr);
    Kokkos::Tools::Experimental::set_begin_parallel_reduce_callback(nullptr);
    Kokkos::Tools::Experimental::set_begin_parallel_for_callback(nullptr);
  }
  KokkosEventCounter(const KokkosEventCounter&) = delete;
  KokkosEventCounter& operator=(const KokkosEventCounter&) = delete;
};

EventCounts operator-(const EventCounts& a, const EventCounts& b) {
  return {a.transfers - b.transfers,   a.transfer_bytes - b.transfer_bytes,
          a.allocations - b.allocations, a.live_bytes - b.live_bytes, a.reductions - b.reductions,
          a.searches - b.searches,       a.searches_around_movers - b.searches_around_movers,
          a.predictor_passes - b.predictor_passes, a.energy_bookings - b.energy_bookings};
}

// The first 60 steps include the first locality sort (step 50), which allocates its spare storage.
constexpr int warm_up_steps = 60, counted_steps = 200;

// Steps an engine past its warm-up, counts counted_steps more, then what an erosion check reads
// (observe()), the whole state and the energies.
void expect_resident_steps(Engine& engine, const std::string& what) {
  for (int k = 0; k < warm_up_steps; ++k) engine.step();
  const KokkosEventCounter counter;
  for (int k = 0; k < counted_steps; ++k) engine.step();
  const EventCounts steps = counted;
  EXPECT_EQ(steps.transfers, 0) << what << ": host copies in " << counted_steps << " steps";
  EXPECT_EQ(steps.allocations, 0) << what << ": allocations in " << counted_steps << " steps";
  // The last step's corrector predicted each step and measured its skin check (kernels/integration.hpp):
  // no predictor pass, and so no reduction into a host value (a wait on a device) for the check.
  EXPECT_EQ(steps.predictor_passes, 0) << what << ": predictor passes, each a wait for its skin check";
  // A step sums two passes (pair forces, walls) and more where contacts break or form; their sums wait
  // in the ledger's slots (kernels/energy_channels.hpp), so far fewer bookings than steps (two a step if
  // each pass booked its own).
  EXPECT_GT(steps.energy_bookings, 0) << what << ": the hooks did not see the bookings";
  EXPECT_LT(steps.energy_bookings, counted_steps / 2) << what << ": energy bookings in " << counted_steps << " steps";
  const Observation observed = engine.observe();
  const EventCounts check = counted - steps;
  const EngineState state = engine.state();
  const EventCounts whole = counted - steps - check;
  const EnergyLedger energies = engine.energies();
  EXPECT_GT(check.transfers, 0) << what << ": the hooks did not see the check's copies";
  EXPECT_GE(check.transfer_bytes, static_cast<std::int64_t>(observed.particles.size() * 13 * sizeof(double)))
      << what << ": a check reads at least positions, velocities, spins, orientations";
  EXPECT_LT(check.transfer_bytes, whole.transfer_bytes) << what << ": a check reads less than the whole state";
  // And it reads what the state holds.
  const Observation of_state = observation_of(state, state.wall_contacts.size() / state.particles.size());
  EXPECT_EQ(observed.contacts, of_state.contacts) << what;
  EXPECT_EQ(observed.wall_bits, of_state.wall_bits) << what;
  EXPECT_EQ(observed.particles.position_m, of_state.particles.position_m) << what;
  EXPECT_EQ(observed.particles.velocity_m_s, of_state.particles.velocity_m_s) << what;
  EXPECT_GT(std::count(observed.wall_bits.begin(), observed.wall_bits.end(), 0), 0) << what;
  std::printf("[ counted  ] %s (%s, %zu monomers, %zu contacts): %d steps: %lld host copies, %lld allocations, %.1f "
              "reductions and %.2f energy bookings a step, %lld candidate searches everywhere and %lld around the movers; a check: %lld host "
              "copies, %.2f MB; the whole state: %.2f MB (total energy %.3g J)\n",
              what.c_str(), engine.name().c_str(), state.particles.size(), state.contacts.size(), counted_steps,
              static_cast<long long>(steps.transfers), static_cast<long long>(steps.allocations),
              static_cast<double>(steps.reductions) / counted_steps, static_cast<double>(steps.energy_bookings) / counted_steps,
              static_cast<long long>(steps.searches),
              static_cast<long long>(steps.searches_around_movers),
              static_cast<long long>(check.transfers),
              static_cast<double>(check.transfer_bytes) / 1e6, static_cast<double>(whole.transfer_bytes) / 1e6, energies.total());
}

// The build's last backend: the device in a GPU build (bench/gpu_check.sh runs these tests there).
std::string backend() { return kokkos_backends().back(); }

TEST(DeviceResidency, ABombardedCakeStepsWithoutHostCopiesOrAllocations) {
  const Ensemble cake = bombarded_cake(mat);
  const EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  const auto engine = make_kokkos_engine(backend(), config, cake.particles);
  expect_resident_steps(*engine, "bombarded cake");
}

// The bytes an engine reports (bytes_per_particle and bytes_per_contact: run summaries, and the
// out-of-memory message's request) are the bytes it holds. Two cakes in their walls, of 1000 and 4000
// monomers, each past its first locality sort (step 50, which makes the sort's spare storage) and a
// search: what the engine holds grows by what the counts give for the 3000 more particles and their
// contact capacity (six contacts each, slots_per_particle / 2). What is neither per particle nor per
// contact (the ledgers, the walls, a few counts) is the same in both and drops out of the difference.
// What is left is 0.08 % (10 kB: the cell grid's bucket count is rounded); 0.25 % (about 11 B a
// monomer) fails on a forgotten row of three doubles (24 B, 0.55 %) or two ints.
TEST(DeviceResidency, AnEngineHoldsTheBytesItsCountsSay) {
  struct Held {
    std::int64_t bytes;
    std::size_t per_particle, per_contact;
  };
  const auto held_by = [](std::int64_t n) {
    const Sample cake = rbd_cake(mat, n, 12e-6);
    Particles particles;
    for (const Vec3& x : cake.position_m) particles.add(x, Vec3::Zero());
    const std::vector<Wall> walls = cake_walls(cake.position_m, *cake.floor_y_m, mat.radius_m, {}).walls;
    const EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, walls, {}};
    const KokkosEventCounter counter;
    const auto engine = make_kokkos_engine(backend(), config, particles);
    for (int k = 0; k < warm_up_steps; ++k) engine->step();
    return Held{counted.live_bytes, engine->bytes_per_particle(), engine->bytes_per_contact()};
  };
  const Held small = held_by(1000), large = held_by(4000);
  ASSERT_EQ(small.per_particle, large.per_particle);
  ASSERT_EQ(small.per_contact, large.per_contact);
  const double per_monomer_B = static_cast<double>(small.per_particle) + kernels::slots_per_particle / 2 * static_cast<double>(small.per_contact);
  const double predicted = 3000.0 * per_monomer_B;
  const double held = static_cast<double>(large.bytes - small.bytes);
  EXPECT_NEAR(held, predicted, 0.0025 * predicted) << "bytes held for 3000 more monomers, against "
                                                 << small.per_particle << " B per particle and " << small.per_contact << " B per contact";
  std::printf("[ counted  ] 3000 more monomers in walls hold %.0f B, the counts give %.0f B (%+.3f %%)\n", held, predicted,
              100.0 * (held - predicted) / predicted);
}

TEST(DeviceResidency, AnEnsembleOfTwoCakesStepsWithoutHostCopiesOrAllocations) {
  const Ensemble cake = bombarded_cake(mat);
  Particles both = cake.particles;
  for (std::size_t p = 0; p < cake.particles.size(); ++p) both.add(cake.particles.position_m[p], 0.5 * cake.particles.velocity_m_s[p]);
  EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  config.particle_group.assign(both.size(), 1);
  std::fill(config.particle_group.begin(), config.particle_group.begin() + cake.particles.size(), 0);
  const auto engine = make_kokkos_engine(backend(), config, both);
  expect_resident_steps(*engine, "two-member ensemble");
}

// An engine that counts what its inner engine's steps, checks (observe()) and whole-state reads make.
class CountedEngine final : public Engine {
 public:
  explicit CountedEngine(std::unique_ptr<Engine> inner) : inner_(std::move(inner)) { ++engines; }
  std::string name() const override { return inner_->name(); }
  void step() override {
    const EventCounts before = counted;
    inner_->step();
    const EventCounts made = counted - before;
    // The first steps of the engine and those after each removal (storage of the new size) make the
    // neighbour search's and the sort's storage: only transfers are judged there.
    in_steps.transfers += made.transfers;
    // Only the first step after the construction or a removal runs the predictor.
    if (own_steps_ > 0) in_steps.predictor_passes += made.predictor_passes;
    if (++own_steps_ > warm_up_steps) in_steps.allocations += made.allocations;
    ++steps;
  }
  const Particles& particles() const override { return inner_->particles(); }
  std::vector<EnergyLedger> group_energies() const override { return inner_->group_energies(); }
  std::vector<ContactSnapshot> contacts() const override { return inner_->contacts(); }
  std::size_t contact_count() const override { return inner_->contact_count(); }
  double max_compression_m() const override { return inner_->max_compression_m(); }
  double peak_compression_m() const override { return inner_->peak_compression_m(); }
  double time_s() const override { return inner_->time_s(); }
  std::int64_t step_count() const override { return inner_->step_count(); }
  std::size_t bytes_per_particle() const override { return inner_->bytes_per_particle(); }
  std::size_t bytes_per_contact() const override { return inner_->bytes_per_contact(); }
  EngineState state() const override {
    ++states;
    return inner_->state();
  }
  Observation observe() const override {
    const EventCounts before = counted;
    Observation o = inner_->observe();
    in_checks.transfers += (counted - before).transfers;
    ++checks;
    return o;
  }
  void restore(const EngineState& s) override { inner_->restore(s); }
  void remove_particles(const std::vector<char>& keep) override {
    const EventCounts before = counted;
    inner_->remove_particles(keep);
    in_removals.transfers += (counted - before).transfers;
    ++removals;
    own_steps_ = 0;
  }

  static inline EventCounts in_steps, in_checks, in_removals;
  static inline std::int64_t engines = 0, steps = 0, checks = 0, states = 0, removals = 0;

 private:
  std::unique_ptr<Engine> inner_;
  int own_steps_ = 0;
};

TEST(DeviceResidency, AnErosionLaunchCopiesOnlyAtItsChecksAndReadsItsWholeStateOnlyWhenAMemberEnds) {
  // Three falling monomers on three cakes in one launch; checks every 2e-8 s (about 100 steps). One engine
  // serves the whole launch: members that end leave it by remove_particles, which uploads the selection
  // alone (one int per particle).
  const std::vector<ErosionRunInput> inputs{falling_monomer(mat, 0.5), falling_monomer(mat, 2.0), falling_monomer(mat, 0.5)};
  StoppingRule rule;
  rule.max_duration_s = 1e-6, rule.quiet_time_s = 2e-7, rule.check_every_s = 2e-8;
  const StoppingRule shorter = [&rule] {
    StoppingRule r = rule;
    r.max_duration_s = 3e-7;  // ends at its maximum duration, before the others
    return r;
  }();
  const EngineFactory counted_engines = [](const EngineConfig& c, Particles x) -> std::unique_ptr<Engine> {
    return std::make_unique<CountedEngine>(make_kokkos_engine(backend(), c, x));
  };
  const KokkosEventCounter counter;
  const std::vector<ErosionRunResult> results = run_erosion_launch(inputs, counted_engines, {rule, shorter, rule});
  ASSERT_EQ(results.size(), 3u);
  ASSERT_GT(CountedEngine::checks, 10);
  EXPECT_EQ(CountedEngine::engines, 1) << "the launch built a new engine instead of removing particles";
  EXPECT_GE(CountedEngine::removals, 1) << "no member left the engine before the last: the test tests no removal";
  EXPECT_EQ(CountedEngine::in_steps.transfers, 0) << "host copies in " << CountedEngine::steps << " steps of the launch";
  EXPECT_EQ(CountedEngine::in_steps.allocations, 0) << "allocations in the launch's steps after each warm-up";
  EXPECT_EQ(CountedEngine::in_steps.predictor_passes, 0) << "predictor passes in steps not after a removal";
  EXPECT_GT(CountedEngine::in_checks.transfers, 0) << "the hooks did not see the checks' copies";
  EXPECT_EQ(CountedEngine::in_removals.transfers, CountedEngine::removals) << "a removal uploads its selection and nothing else";
  // The whole state is read only when members end, for their results (three members: at most three times).
  EXPECT_GE(CountedEngine::states, 1);
  EXPECT_LE(CountedEngine::states, 3);
  std::printf("[ counted  ] erosion launch of 3: %lld steps, %lld checks, one engine, %lld removals; no host copy in a step, "
              "%.1f host copies a check, the whole state read %lld times\n",
              static_cast<long long>(CountedEngine::steps), static_cast<long long>(CountedEngine::checks),
              static_cast<long long>(CountedEngine::removals),
              static_cast<double>(CountedEngine::in_checks.transfers) / CountedEngine::checks,
              static_cast<long long>(CountedEngine::states));
}

}  // namespace
}  // namespace dustagg
