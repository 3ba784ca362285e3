// Kernel benchmarks across backends (Google Benchmark): the full step, the force kernel alone and the
// contact rebuild alone, on PCA and BAM2 samples, with the backend and the effect set in each name.
// Counters: particle-steps/s and contact-updates/s (contacts evaluated per second).
// Run: build/bench/dustagg_bench_kernels --benchmark_out=kernels.json --benchmark_out_format=json
#include "kokkos_compat.hpp"

#include <benchmark/benchmark.h>

#include <map>

#include "generators/generators.hpp"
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
    engine.find_touching_pairs();
    engine.update_contacts();
    Kokkos::fence();
  }
  set_counters(state, engine.particles().size(), engine.contacts().size());
}

// Sample sizes of issue 4's range, 1e4 to 1e5 monomers.
benchmark::internal::Benchmark* sized(benchmark::internal::Benchmark* b) {
  return b->Arg(10000)->Arg(50000)->Arg(100000)->Unit(benchmark::kMillisecond);
}

template <class Space>
void register_space(const std::string& space) {
  for (const std::string kind : {"pca", "bam2"}) {
    const std::string suffix = "/" + space + "/full_viscoelastic/" + kind;
    sized(benchmark::RegisterBenchmark(("step" + suffix).c_str(), kokkos_step<Space>, kind));
    sized(benchmark::RegisterBenchmark(("forces" + suffix).c_str(), kokkos_forces<Space>, kind, false));
    // The same with atomic adds into the particles instead of the ordered gather (measure and choose).
    sized(benchmark::RegisterBenchmark(("forces_atomics" + suffix).c_str(), kokkos_forces<Space>, kind, true));
    sized(benchmark::RegisterBenchmark(("rebuild" + suffix).c_str(), kokkos_rebuild<Space>, kind));
  }
}

}  // namespace
}  // namespace dustagg

int main(int argc, char** argv) {
  dustagg::kokkos_compat::initialize(0);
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
  Kokkos::finalize();
}
