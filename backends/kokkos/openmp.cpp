// The Kokkos::OpenMP backend: instantiates the engine's effect sets for this execution space.
#include "kokkos_compat.hpp"

#if defined(KOKKOS_ENABLE_OPENMP)
#include "make_engine.hpp"

namespace dustagg {
std::unique_ptr<Engine> make_kokkos_openmp_engine(const EngineConfig& config, const Particles& particles) {
  return make_engine_for<Kokkos::OpenMP>(config, particles, "kokkos-openmp");
}
}  // namespace dustagg
#endif
