// The Kokkos::HIP backend: instantiates the engine's effect sets for this execution space.
#include "kokkos_compat.hpp"

#if defined(KOKKOS_ENABLE_HIP)
#include "make_engine.hpp"

namespace dustagg {
std::unique_ptr<Engine> make_kokkos_hip_engine(const EngineConfig& config, const Particles& particles) {
  return make_engine_for<Kokkos::HIP>(config, particles, "kokkos-hip");
}
}  // namespace dustagg
#endif
