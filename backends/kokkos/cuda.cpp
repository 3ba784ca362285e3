// The Kokkos::Cuda backend: instantiates the engine's effect sets for this execution space.
#include "kokkos_compat.hpp"

#if defined(KOKKOS_ENABLE_CUDA)
#include "make_engine.hpp"

namespace dustagg {
std::unique_ptr<Engine> make_kokkos_cuda_engine(const EngineConfig& config, const Particles& particles) {
  return make_engine_for<Kokkos::Cuda>(config, particles, "kokkos-cuda");
}
}  // namespace dustagg
#endif
