// Host backends evaluate contacts and particles lane_count at a time in SIMD lanes (core/physics/lanes.hpp)
// with the very formulas of the scalar path. This is how a batch of them is loaded into lanes and stored.
#pragma once

#include <type_traits>

#include "views.hpp"

#include "physics/contact_interaction.hpp"

namespace dustagg::kernels {

#if defined(DUSTAGG_HOST_LANES)
// Contacts (or particles) c0 ... c0 + lane_count - 1: a value of each, or a row of a view at an index
// each gives (itself, or one of a contact's particles).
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
  // An orientation (stored w, x, y, z, as views.hpp's quat).
  template <class Rows, class Index>
  Eigen::Quaternion<Lanes> quaternion(const Rows& q, const Index& index) const {
    const auto component = [&](int d) { return lanes([&](int c) { return q(index(c), d); }); };
    return Eigen::Quaternion<Lanes>(component(0), component(1), component(2), component(3));
  }
};

// views.hpp's row access for a batch of consecutive particles, so that one formula serves a particle
// (index int) and a batch (index LaneBatch).
template <class Rows>
Vector3<Lanes> row(const Rows& a, const LaneBatch& b) {
  return b.vector(a, [](int k) { return k; });
}
template <class Rows>
void set_row(const Rows& a, const LaneBatch& b, const Vector3<Lanes>& v) {
  for (int l = 0; l < lane_count; ++l) a(b.c0 + l, 0) = v[0][l], a(b.c0 + l, 1) = v[1][l], a(b.c0 + l, 2) = v[2][l];
}
template <class Rows>
Eigen::Quaternion<Lanes> quat(const Rows& q, const LaneBatch& b) {
  return b.quaternion(q, [](int k) { return k; });
}
template <class Rows>
void set_quat(const Rows& q, const LaneBatch& b, const Eigen::Quaternion<Lanes>& v) {
  for (int l = 0; l < lane_count; ++l) q(b.c0 + l, 0) = v.w()[l], q(b.c0 + l, 1) = v.x()[l], q(b.c0 + l, 2) = v.y()[l], q(b.c0 + l, 3) = v.z()[l];
}
#endif

// Whether the backend of Space evaluates contacts (geometry and forces) in SIMD lanes: host spaces, host
// compilers.
template <class Space>
constexpr bool contacts_in_lanes() {
#if defined(DUSTAGG_HOST_LANES)
  return std::is_same<typename Space::memory_space, Kokkos::HostSpace>::value;
#else
  return false;
#endif
}

// Whether it evaluates particles (the corrector) in lanes too: only where a register holds four. A
// particle's rows are loaded into lanes and stored back one by one, and with SSE2's two lanes that costs
// more than the lanes save (a static PCA of 5e3, whole process against the scalar pass: 1.04 with two
// lanes, 0.83 with AVX2's four; bench/README.md).
template <class Space>
constexpr bool particles_in_lanes() {
#if defined(DUSTAGG_HOST_LANES)
  return contacts_in_lanes<Space>() && lane_count >= 4;
#else
  return false;
#endif
}

}  // namespace dustagg::kernels
