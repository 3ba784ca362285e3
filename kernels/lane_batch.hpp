// Host backends evaluate contacts lane_count at a time in SIMD lanes (core/physics/lanes.hpp) with the
// very formulas of the scalar path. This is how a batch of contacts is loaded into lanes.
#pragma once

#include <type_traits>

#include "views.hpp"

#include "physics/contact_interaction.hpp"

namespace dustagg::kernels {

#if defined(DUSTAGG_HOST_LANES)
// Contacts c0 ... c0 + lane_count - 1: a value of each contact, or a row of a view at an index the
// contact gives (itself, or one of its particles).
struct LaneBatch {
  int c0;
  template <class ValueOf>
  Lanes lanes(const ValueOf& value_of) const {
    return Lanes([&](auto l) { return double(value_of(c0 + int(l))); });
  }
  template <class Rows, class Index>
  Vector3<Lanes> vector(const Rows& v, const Index& index) const {
    return Vector3<Lanes>(lanes([&](int c) { return v(index(c), 0); }), lanes([&](int c) { return v(index(c), 1); }),
                          lanes([&](int c) { return v(index(c), 2); }));
  }
};
#endif

// Whether the backend of Space evaluates contacts (geometry and forces) in SIMD lanes: host spaces, host compilers.
template <class Space>
constexpr bool contacts_in_lanes() {
#if defined(DUSTAGG_HOST_LANES)
  return std::is_same<typename Space::memory_space, Kokkos::HostSpace>::value;
#else
  return false;
#endif
}

}  // namespace dustagg::kernels
