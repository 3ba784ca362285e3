// The Kokkos backends of this build, and the Kokkos runtime they need.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/engine.hpp"

namespace dustagg {

// "kokkos-serial", "kokkos-openmp", "kokkos-cuda", "kokkos-hip": those the Kokkos in use has.
std::vector<std::string> kokkos_backends();

// The GPUs this build's device backend can use (those visible to this process); 0 without one.
int kokkos_device_count();

// Throws std::invalid_argument for an unknown backend or an effect set that is not compiled in.
// Initialises Kokkos on first use unless the program already has (it is finalised at exit).
std::unique_ptr<Engine> make_kokkos_engine(const std::string& backend, const EngineConfig& config, const Particles& particles);

}  // namespace dustagg
