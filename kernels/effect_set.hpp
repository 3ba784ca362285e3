// The effect sets the Kokkos engine is compiled for. A disabled effect compiles away with the
// per-contact state it would need: the history views of a disabled effect are allocated empty.
#pragma once

#include <string>
#include <vector>

#include "engine/engine.hpp"

namespace dustagg {

template <DampingModel Damping, bool Tangential>
struct EffectSet {
  static constexpr DampingModel damping = Damping;
  static constexpr bool rolling = Tangential, sliding = Tangential, twisting = Tangential;
  static constexpr bool pointers = rolling || sliding;  // body-frame contact pointers are stored
  static constexpr bool damping_history = Damping != DampingModel::none;
};

using FullViscoelastic = EffectSet<DampingModel::viscoelastic, true>;
using FullConstant = EffectSet<DampingModel::constant, true>;
using FullUndamped = EffectSet<DampingModel::none, true>;
using NormalViscoelastic = EffectSet<DampingModel::viscoelastic, false>;
using NormalUndamped = EffectSet<DampingModel::none, false>;

// The supported combinations, for error messages: rolling, sliding and twisting go together.
inline std::string supported_effect_sets() {
  return "{damping: viscoelastic|constant|none, rolling+sliding+twisting: all on} or "
         "{damping: viscoelastic|none, rolling+sliding+twisting: all off}";
}

}  // namespace dustagg
