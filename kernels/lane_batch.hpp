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

// A batch's consecutive rows where they lie one after the other in memory (host views: LayoutRight, a
// row's `width` doubles contiguous): the batch's lane_count x width doubles are read as `width` whole
// registers and transposed by shuffles into one register of lanes per component (and back for stores),
// instead of one load and one insert (or extract and store) per element. Only data moves: the same bits.
// Written for AVX's four lanes; with SSE2's two the rows move element by element.
#if defined(__AVX__)
namespace consecutive_rows {
static_assert(lane_count == 4, "AVX gives four lanes (core/physics/lanes.hpp)");
template <class Rows, class = void>
struct LaidOutRight : std::false_type {};
template <class Rows>
struct LaidOutRight<Rows, std::void_t<typename Rows::array_layout>>
    : std::bool_constant<std::is_same<typename Rows::array_layout, Kokkos::LayoutRight>::value> {};

// Whether the rows of Rows lie one after the other, `width` doubles each (a view double*[width] on the host).
template <class Rows, int width>
constexpr bool contiguous() {
  if constexpr (LaidOutRight<Rows>::value) return std::is_same<typename Rows::data_type, double* [width]>::value;
  return false;
}

using Register = double __attribute__((vector_size(4 * sizeof(double))));
inline Register load(const double* p) {
  Register r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}
inline void store(double* p, const Register& r) { __builtin_memcpy(p, &r, sizeof r); }

// Four rows (x y z) from `first` on: r0 = x0 y0 z0 x1, r1 = y1 z1 x2 y2, r2 = z2 x3 y3 z3.
inline Vector3<Lanes> vector_from(const double* first) {
  const Register r0 = load(first), r1 = load(first + 4), r2 = load(first + 8);
  const Register x0y0x2y2 = __builtin_shufflevector(r0, r1, 0, 1, 6, 7), z0x1z2x3 = __builtin_shufflevector(r0, r2, 2, 3, 4, 5),
                 y1z1y3z3 = __builtin_shufflevector(r1, r2, 0, 1, 6, 7);
  return Vector3<Lanes>(Lanes(__builtin_shufflevector(x0y0x2y2, z0x1z2x3, 0, 5, 2, 7)),
                        Lanes(__builtin_shufflevector(x0y0x2y2, y1z1y3z3, 1, 4, 3, 6)),
                        Lanes(__builtin_shufflevector(z0x1z2x3, y1z1y3z3, 0, 5, 2, 7)));
}
inline void store_vector(double* first, const Vector3<Lanes>& v) {
  const Register x = static_cast<Register>(v[0]), y = static_cast<Register>(v[1]), z = static_cast<Register>(v[2]);
  const Register x0y0x2y2 = __builtin_shufflevector(x, y, 0, 4, 2, 6), z0x1z2x3 = __builtin_shufflevector(z, x, 0, 5, 2, 7),
                 y1z1y3z3 = __builtin_shufflevector(y, z, 1, 5, 3, 7);
  store(first, __builtin_shufflevector(x0y0x2y2, z0x1z2x3, 0, 1, 4, 5));
  store(first + 4, __builtin_shufflevector(y1z1y3z3, x0y0x2y2, 0, 1, 6, 7));
  store(first + 8, __builtin_shufflevector(z0x1z2x3, y1z1y3z3, 2, 3, 6, 7));
}

// Four rows of four (w x y z): a 4 x 4 transpose, its own inverse.
inline void transpose(Register& a, Register& b, Register& c, Register& d) {
  const Register a0b0a2b2 = __builtin_shufflevector(a, b, 0, 4, 2, 6), a1b1a3b3 = __builtin_shufflevector(a, b, 1, 5, 3, 7),
                 c0d0c2d2 = __builtin_shufflevector(c, d, 0, 4, 2, 6), c1d1c3d3 = __builtin_shufflevector(c, d, 1, 5, 3, 7);
  a = __builtin_shufflevector(a0b0a2b2, c0d0c2d2, 0, 1, 4, 5), b = __builtin_shufflevector(a1b1a3b3, c1d1c3d3, 0, 1, 4, 5);
  c = __builtin_shufflevector(a0b0a2b2, c0d0c2d2, 2, 3, 6, 7), d = __builtin_shufflevector(a1b1a3b3, c1d1c3d3, 2, 3, 6, 7);
}
inline Eigen::Quaternion<Lanes> quaternion_from(const double* first) {
  Register w = load(first), x = load(first + 4), y = load(first + 8), z = load(first + 12);
  transpose(w, x, y, z);
  return Eigen::Quaternion<Lanes>(Lanes(w), Lanes(x), Lanes(y), Lanes(z));
}
inline void store_quaternion(double* first, const Eigen::Quaternion<Lanes>& q) {
  Register w = static_cast<Register>(q.w()), x = static_cast<Register>(q.x()), y = static_cast<Register>(q.y()),
           z = static_cast<Register>(q.z());
  transpose(w, x, y, z);
  store(first, w), store(first + 4, x), store(first + 8, y), store(first + 12, z);
}
}  // namespace consecutive_rows
#endif

// A batch's values of a view of doubles, consecutive: one load or one store.
template <class Values>
Lanes values(const Values& v, const LaneBatch& b) {
  return Lanes(&v(b.c0), std::experimental::element_aligned);
}
template <class Values>
void set_values(const Values& v, const LaneBatch& b, const Lanes& batch_values) {
  batch_values.copy_to(&v(b.c0), std::experimental::element_aligned);
}

// views.hpp's row access for a batch of consecutive particles (or contacts), so that one formula serves
// a particle (index int) and a batch (index LaneBatch).
template <class Rows>
Vector3<Lanes> row(const Rows& a, const LaneBatch& b) {
#if defined(__AVX__)
  if constexpr (consecutive_rows::contiguous<Rows, 3>()) return consecutive_rows::vector_from(&a(b.c0, 0));
#endif
  return b.vector(a, [](int k) { return k; });
}
template <class Rows>
void set_row(const Rows& a, const LaneBatch& b, const Vector3<Lanes>& v) {
#if defined(__AVX__)
  if constexpr (consecutive_rows::contiguous<Rows, 3>()) return consecutive_rows::store_vector(&a(b.c0, 0), v);
#endif
  for (int l = 0; l < lane_count; ++l) a(b.c0 + l, 0) = v[0][l], a(b.c0 + l, 1) = v[1][l], a(b.c0 + l, 2) = v[2][l];
}
template <class Rows>
Eigen::Quaternion<Lanes> quat(const Rows& q, const LaneBatch& b) {
#if defined(__AVX__)
  if constexpr (consecutive_rows::contiguous<Rows, 4>()) return consecutive_rows::quaternion_from(&q(b.c0, 0));
#endif
  return b.quaternion(q, [](int k) { return k; });
}
template <class Rows>
void set_quat(const Rows& q, const LaneBatch& b, const Eigen::Quaternion<Lanes>& v) {
#if defined(__AVX__)
  if constexpr (consecutive_rows::contiguous<Rows, 4>()) return consecutive_rows::store_quaternion(&q(b.c0, 0), v);
#endif
  for (int l = 0; l < lane_count; ++l) q(b.c0 + l, 0) = v.w()[l], q(b.c0 + l, 1) = v.x()[l], q(b.c0 + l, 2) = v.y()[l], q(b.c0 + l, 3) = v.z()[l];
}
#endif

// Whether the backend of Space evaluates contacts (geometry and forces) in SIMD lanes: host spaces, host
// compilers.
template <class Space>
constexpr bool contacts_in_lanes() {
#if defined(DUSTAGG_HOST_LANES)
  return on_host<Space>();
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
