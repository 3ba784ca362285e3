// Maps a run's effects to one of the instantiated effect sets of the Kokkos engine, for one
// execution space. Included by the per-space files (serial.cpp, openmp.cpp, cuda.cpp, hip.cpp).
#pragma once

#include <memory>

#include "kokkos_engine.hpp"

namespace dustagg {

template <class Space>
std::unique_ptr<Engine> make_engine_for(const EngineConfig& config, const Particles& particles, const std::string& name) {
  const Effects& fx = config.effects;
  const bool all_tangential = fx.rolling && fx.sliding && fx.twisting;
  const bool no_tangential = !fx.rolling && !fx.sliding && !fx.twisting;
  if (all_tangential) {
    switch (fx.damping) {
      case DampingModel::viscoelastic: return std::make_unique<KokkosEngine<Space, FullViscoelastic>>(config, particles, name);
      case DampingModel::constant: return std::make_unique<KokkosEngine<Space, FullConstant>>(config, particles, name);
      case DampingModel::none: return std::make_unique<KokkosEngine<Space, FullUndamped>>(config, particles, name);
    }
  }
  if (no_tangential && fx.damping == DampingModel::viscoelastic)
    return std::make_unique<KokkosEngine<Space, NormalViscoelastic>>(config, particles, name);
  if (no_tangential && fx.damping == DampingModel::none)
    return std::make_unique<KokkosEngine<Space, NormalUndamped>>(config, particles, name);
  throw std::invalid_argument("this combination of effects is not compiled into the Kokkos engine; supported: " +
                              supported_effect_sets());
}

}  // namespace dustagg
