// The Kokkos::Serial backend: instantiates the engine's effect sets for this execution space.
#include "kokkos_compat.hpp"

#if defined(KOKKOS_ENABLE_SERIAL)
#include "make_engine.hpp"

namespace dustagg {
std::unique_ptr<Engine> make_kokkos_serial_engine(const EngineConfig& config, const Particles& particles) {
  return make_engine_for<Kokkos::Serial>(config, particles, "kokkos-serial");
}
}  // namespace dustagg
#endif
