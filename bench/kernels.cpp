// Kernel benchmarks across backends (Google Benchmark): the full step, the force kernel alone and the
// contact rebuild alone, on PCA and BAM2 samples, with the backend and the effect set in each name; and
// the work of the erosion paper (issue 17): a porous RBD cake at the paper's density (1e5 monomers on
// 100 x 100 um), static without walls, static in its box of walls, and an erosion launch (walls and 100
// projectiles at 15 m/s, with what the driver reads at every check, as run_erosion_launch reads it), and
// that read alone beside a read of the whole state; and ensembles of 1, 16 and 128 members of a 1e4 sample in one launch. Device
// backends add 1e6 monomers.
// Counters: particle-steps/s and contact-updates/s (contacts evaluated per second), member-steps/s.
// Run: build/bench/dustagg_bench_kernels --benchmark_out=kernels.json --benchmark_out_format=json
#include "kokkos_compat.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <type_traits>

#include "erosion/erosion_run.hpp"
#include "erosion/placement.hpp"
#include "generators/generators.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "kokkos_engine.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

const Particles& sample(const std::string& kind, std::int64_t n) {
  static std::map<std::pair<std::string, std::int64_t>, Particles> cache;
  auto& p = cache[{kind, n}];
  if (p.size() == 0) {
    GeneratorOptions o;
    o.kind = kind;
    o.n = n;
    o.seed = 1;
    for (const Vec3& x : generate(o, silicate()).position_m) p.add(x, Vec3::Zero());
  }
  return p;
}

// An RBD cake of n monomers on a square base at the paper's areal density (1e5 on 100 x 100 um).
const Sample& cake(std::int64_t n) {
  static std::map<std::int64_t, Sample> cache;
  Sample& s = cache[n];
  if (s.position_m.empty()) {
    GeneratorOptions o;
    o.kind = "rbd";
    o.n = n;
    o.seed = 1;
    const double side_m = 1e-4 * std::sqrt(static_cast<double>(n) / 1e5);
    o.base_x_m = o.base_z_m = side_m;
    s = generate(o, silicate());
  }
  return s;
}

enum class CakeScene { static_cake, static_in_walls, erosion_launch };

// The paper's calibration barrage: 100 monomers at 15 m/s, normal incidence (the defaults).
ProjectileOptions calibration_barrage() { return ProjectileOptions(); }

// The cake alone, in its walls, or with the walls and the paper's 100 projectiles at 15 m/s.
std::pair<EngineConfig, Particles> cake_scene(std::int64_t n, CakeScene scene) {
  const Sample& s = cake(n);
  const TargetBody body{s.position_m, s.floor_y_m};
  EngineConfig config{silicate(), {}, characteristic_scales(silicate()).dt_default_s, 12, {}, {}};
  Particles p;
  for (const Vec3& x : s.position_m) p.add(x, Vec3::Zero());
  if (scene == CakeScene::static_cake) return {config, p};
  const ProjectileOptions options = calibration_barrage();
  config.walls = erosion_walls(body, silicate(), options).walls;
  if (scene == CakeScene::erosion_launch) {
    const Projectiles projectiles = place_projectiles(body, silicate(), options);
    for (std::size_t k = 0; k < projectiles.particles.size(); ++k)
      p.add(projectiles.particles.position_m[k], projectiles.particles.velocity_m_s[k]);
  }
  return {config, p};
}

EngineConfig full_model() { return {silicate(), {}, characteristic_scales(silicate()).dt_default_s, 12, {}, {}}; }

void set_counters(benchmark::State& state, std::size_t particles, std::size_t contacts) {
  state.counters["particles"] = static_cast<double>(particles);
  state.counters["contacts"] = static_cast<double>(contacts);
  state.counters["particle_steps_per_s"] = benchmark::Counter(static_cast<double>(particles), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["contact_updates_per_s"] = benchmark::Counter(static_cast<double>(contacts), benchmark::Counter::kIsIterationInvariantRate);
}

void reference_step(benchmark::State& state, const std::string& kind) {
  reference::ReferenceEngine engine(full_model(), sample(kind, state.range(0)));
  for (auto _ : state) engine.step();
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

template <class Space>
void kokkos_step(benchmark::State& state, const std::string& kind) {
  KokkosEngine<Space, FullViscoelastic> engine(full_model(), sample(kind, state.range(0)), "bench");
  for (auto _ : state) {
    engine.step();
    Kokkos::fence();
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

template <class Space>
void kokkos_forces(benchmark::State& state, const std::string& kind, bool atomics) {
  EngineConfig config = full_model();
  config.numerics.atomic_accumulation = atomics;
  KokkosEngine<Space, FullViscoelastic> engine(config, sample(kind, state.range(0)), "bench");
  engine.step();
  for (auto _ : state) {
    engine.measure_contacts();  // the geometry pass is part of the evaluation
    engine.compute_forces(false);
    Kokkos::fence();
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

template <class Space>
void kokkos_rebuild(benchmark::State& state, const std::string& kind) {
  KokkosEngine<Space, FullViscoelastic> engine(full_model(), sample(kind, state.range(0)), "bench");
  engine.step();
  for (auto _ : state) {
    engine.update_contacts(engine.find_touching_pairs());
    Kokkos::fence();
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

// Full steps on a cake; for the erosion launch also the driver's check (Engine::observe) every
// StoppingRule::check_every_s of simulated time, its cost spread over the steps between checks. The
// launch is timed from when its projectiles reach the cake: its flight (H_inj / v, 1700 steps) is stepped
// untimed first, because a run spends 0.3 % of its time (H_inj / v + 120 us) in flight, and the steps
// after the impacts cost more (at 1e4, 0.49 ms a step over the first 12 000 steps against 0.42 over the
// first 2400, most of them in flight, at 60197b1).
template <class Space>
void kokkos_cake(benchmark::State& state, CakeScene scene) {
  const auto [config, particles] = cake_scene(state.range(0), scene);
  KokkosEngine<Space, FullViscoelastic> engine(config, particles, "bench");
  const std::int64_t check_steps = std::llround(StoppingRule().check_every_s / config.dt_s);
  if (scene == CakeScene::erosion_launch) {
    const ProjectileOptions options = calibration_barrage();
    const auto flight_steps = static_cast<std::int64_t>(std::ceil(options.injection_m / options.speed_m_s / config.dt_s));
    for (std::int64_t k = 0; k < flight_steps; ++k) engine.step();
  }
  for (auto _ : state) {
    engine.step();
    if (scene == CakeScene::erosion_launch && engine.step_count() % check_steps == 0) benchmark::DoNotOptimize(engine.observe());
    Kokkos::fence();
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

// An erosion check's read alone (Engine::observe, as run_erosion_launch reads it at every check), or the
// whole state (read only when a member freezes or ends), on the erosion launch's cake, to set against a
// step of it (erosion_launch); each read follows a fresh step (not timed), so that no copy is cached.
template <class Space>
void kokkos_check(benchmark::State& state, bool whole_state) {
  const auto [config, particles] = cake_scene(state.range(0), CakeScene::erosion_launch);
  KokkosEngine<Space, FullViscoelastic> engine(config, particles, "bench");
  for (auto _ : state) {
    state.PauseTiming();
    engine.step();
    Kokkos::fence();
    state.ResumeTiming();
    if (whole_state) benchmark::DoNotOptimize(engine.state());
    else benchmark::DoNotOptimize(engine.observe());
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

// An ensemble of `members` copies of the 1e4-monomer PCA sample in one launch, each its own group (groups
// never interact, so the copies may overlap in space). Counter: member_steps_per_s.
template <class Space>
void kokkos_ensemble(benchmark::State& state) {
  const int members = static_cast<int>(state.range(0));
  const Particles& one = sample("pca", 10000);
  EngineConfig config = full_model();
  Particles all;
  for (int m = 0; m < members; ++m)
    for (std::size_t k = 0; k < one.size(); ++k) all.add(one.position_m[k], Vec3::Zero()), config.particle_group.push_back(m);
  KokkosEngine<Space, FullViscoelastic> engine(config, all, "bench");
  for (auto _ : state) {
    engine.step();
    Kokkos::fence();
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
  state.counters["members"] = members;
  state.counters["member_steps_per_s"] = benchmark::Counter(members, benchmark::Counter::kIsIterationInvariantRate);
}

// Sample sizes of issue 4's range, 1e4 to 1e5 monomers.
benchmark::internal::Benchmark* sized(benchmark::internal::Benchmark* b) {
  return b->Arg(10000)->Arg(50000)->Arg(100000)->Unit(benchmark::kMillisecond);
}
// Device backends also at 1e6 monomers, the size a GPU is for (bench/gpu_check.sh).
template <class Space>
benchmark::internal::Benchmark* sized_for(benchmark::internal::Benchmark* b) {
  if (!std::is_same<typename Space::memory_space, Kokkos::HostSpace>::value) b->Arg(1000000);
  return sized(b);
}

template <class Space>
void register_space(const std::string& space) {
  for (const std::string kind : {"pca", "bam2"}) {
    const std::string suffix = "/" + space + "/full_viscoelastic/" + kind;
    sized_for<Space>(benchmark::RegisterBenchmark(("step" + suffix).c_str(), kokkos_step<Space>, kind));
    sized_for<Space>(benchmark::RegisterBenchmark(("forces" + suffix).c_str(), kokkos_forces<Space>, kind, false));
    // The same with atomic adds into the particles instead of the ordered gather (measure and choose).
    sized_for<Space>(benchmark::RegisterBenchmark(("forces_atomics" + suffix).c_str(), kokkos_forces<Space>, kind, true));
    sized_for<Space>(benchmark::RegisterBenchmark(("rebuild" + suffix).c_str(), kokkos_rebuild<Space>, kind));
  }
  benchmark::RegisterBenchmark(("ensemble/" + space + "/full_viscoelastic/pca10000").c_str(), kokkos_ensemble<Space>)
      ->Arg(1)
      ->Arg(16)
      ->Arg(128)
      ->Unit(benchmark::kMillisecond);
  const std::string cake_suffix = "/" + space + "/full_viscoelastic/rbd";
  sized(benchmark::RegisterBenchmark(("cake_static" + cake_suffix).c_str(), kokkos_cake<Space>, CakeScene::static_cake));
  sized(benchmark::RegisterBenchmark(("cake_in_walls" + cake_suffix).c_str(), kokkos_cake<Space>, CakeScene::static_in_walls));
  sized(benchmark::RegisterBenchmark(("erosion_launch" + cake_suffix).c_str(), kokkos_cake<Space>, CakeScene::erosion_launch));
  sized(benchmark::RegisterBenchmark(("erosion_check" + cake_suffix).c_str(), kokkos_check<Space>, false));
  sized(benchmark::RegisterBenchmark(("erosion_state" + cake_suffix).c_str(), kokkos_check<Space>, true));
}

}  // namespace
}  // namespace dustagg

int main(int argc, char** argv) {
  dustagg::KokkosSession kokkos;
  kokkos.start();
  {
    for (const std::string kind : {"pca", "bam2"})
      dustagg::sized(benchmark::RegisterBenchmark(("step/reference/full_viscoelastic/" + kind).c_str(), dustagg::reference_step, kind));
#if defined(KOKKOS_ENABLE_SERIAL)
    dustagg::register_space<Kokkos::Serial>("kokkos-serial");
#endif
#if defined(KOKKOS_ENABLE_OPENMP)
    dustagg::register_space<Kokkos::OpenMP>("kokkos-openmp");
#endif
#if defined(KOKKOS_ENABLE_CUDA)
    dustagg::register_space<Kokkos::Cuda>("kokkos-cuda");
#endif
#if defined(KOKKOS_ENABLE_HIP)
    dustagg::register_space<Kokkos::HIP>("kokkos-hip");
#endif
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
  }
}
