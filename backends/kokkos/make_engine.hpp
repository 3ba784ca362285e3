// Maps a run's effects to one of the instantiated effect sets of the Kokkos engine, for one
// execution space. Included by the per-space files (serial.cpp, openmp.cpp, cuda.cpp, hip.cpp).
#pragma once

#include <memory>
#include <stdexcept>

#include "kokkos_engine.hpp"

namespace dustagg {

// The engine of the first set of the list whose effects are the run's (the engine of every set of the
// list is compiled in).
template <class Space, class... Sets>
std::unique_ptr<Engine> make_engine_of(EffectSetList<Sets...> list, const EngineConfig& config, const Particles& particles,
                                       const std::string& name) {
  std::unique_ptr<Engine> engine;
  ((!engine && Sets::matches(config.effects) ? (engine = std::make_unique<KokkosEngine<Space, Sets>>(config, particles, name), 0) : 0),
   ...);
  if (!engine)
    throw std::invalid_argument("this combination of effects is not compiled into the Kokkos engine; supported: " +
                                describe_effect_sets(list));
  return engine;
}

template <class Space>
std::unique_ptr<Engine> make_engine_for(const EngineConfig& config, const Particles& particles, const std::string& name) {
  return make_engine_of<Space>(SupportedEffectSets{}, config, particles, name);
}

}  // namespace dustagg
