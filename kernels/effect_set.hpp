// The effect sets the Kokkos engine is compiled for. A disabled effect compiles away with the
// per-contact state it would need: the history views of a disabled effect are allocated empty.
// SupportedEffectSets is the one list: the backends instantiate and dispatch over it, and the refusal
// of an unsupported combination lists it.
#pragma once

#include <string>

#include "engine/engine.hpp"

namespace dustagg {

template <DampingModel Damping, bool Tangential>
struct EffectSet {
  static constexpr DampingModel damping = Damping;
  static constexpr bool rolling = Tangential, sliding = Tangential, twisting = Tangential;
  static constexpr bool pointers = rolling || sliding;  // body-frame contact pointers are stored
  static constexpr bool damping_history = Damping != DampingModel::none;

  // Whether a run's effects are exactly this set.
  static bool matches(const Effects& fx) {
    return fx.damping == damping && fx.rolling == rolling && fx.sliding == sliding && fx.twisting == twisting;
  }
  static std::string describe() {
    return "{damping: " + name_of(damping) + ", rolling+sliding+twisting: " + (Tangential ? "on" : "off") + "}";
  }
};

template <class... Sets>
struct EffectSetList {};

using FullViscoelastic = EffectSet<DampingModel::viscoelastic, true>;
using FullConstant = EffectSet<DampingModel::constant, true>;
using FullUndamped = EffectSet<DampingModel::none, true>;
using NormalViscoelastic = EffectSet<DampingModel::viscoelastic, false>;
using NormalUndamped = EffectSet<DampingModel::none, false>;
using SupportedEffectSets = EffectSetList<FullViscoelastic, FullConstant, FullUndamped, NormalViscoelastic, NormalUndamped>;

// The supported combinations, for error messages.
template <class... Sets>
std::string describe_effect_sets(EffectSetList<Sets...>) {
  std::string out;
  ((out += (out.empty() ? "" : ", ") + Sets::describe()), ...);
  return out;
}
inline std::string supported_effect_sets() { return describe_effect_sets(SupportedEffectSets{}); }

}  // namespace dustagg
