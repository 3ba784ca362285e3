// The view types of the kernels and the access to one particle's or contact's row of them.
#pragma once

#include "kokkos_compat.hpp"

#include <string>
#include <type_traits>

#include "physics/portability.hpp"

namespace dustagg::kernels {

// Contact slots per particle: the kissing number of equal spheres.
inline constexpr int slots_per_particle = 12;

// A view in the memory of execution space Space.
template <class Space, class T>
using ViewOf = Kokkos::View<T, typename Space::memory_space>;

// Whether Space works in host memory (Serial, OpenMP): where the host kernels' choices apply.
template <class Space>
constexpr bool on_host() {
  return std::is_same<typename Space::memory_space, Kokkos::HostSpace>::value;
}

// The particles' rows in storage order (the locality sort permutes them; id maps back).
template <class Space>
struct ParticleViews {
  ViewOf<Space, double* [3]> x, v, w, f, t;  // position, velocity, angular velocity, force, torque
  ViewOf<Space, double* [3]> f_old, t_old, x_old;  // at the start of the step
  ViewOf<Space, double* [4]> q;       // orientation
  ViewOf<Space, double* [4]> q_next;  // the next step's, as predicted (integration.hpp)
  ViewOf<Space, int*> id;     // original index of each stored particle
  ViewOf<Space, int*> group;  // its ensemble group: particles of different groups never interact
};

template <class Rows>
KOKKOS_INLINE_FUNCTION Vec3 row(const Rows& a, int i) {
  return Vec3(a(i, 0), a(i, 1), a(i, 2));
}
template <class Rows>
KOKKOS_INLINE_FUNCTION void set_row(const Rows& a, int i, const Vec3& v) {
  a(i, 0) = v.x(), a(i, 1) = v.y(), a(i, 2) = v.z();
}
// Orientations are stored w, x, y, z.
template <class Rows>
KOKKOS_INLINE_FUNCTION Quat quat(const Rows& q, int i) {
  return Quat(q(i, 0), q(i, 1), q(i, 2), q(i, 3));
}
template <class Rows>
KOKKOS_INLINE_FUNCTION void set_quat(const Rows& q, int i, const Quat& v) {
  q(i, 0) = v.w(), q(i, 1) = v.x(), q(i, 2) = v.y(), q(i, 3) = v.z();
}

// A view allocated without being cleared, for storage whose rows are written before they are read. A
// clear writes every page: on a CPU that is a page fault and a memset per page of the whole capacity
// (the contact arrays hold six rows a particle, a porous sample uses about one: the clear was 15 % of a
// 600-step run of PCA 5e4), where an uncleared view faults in only the pages its rows reach.
template <class V, class... Extents>
V uncleared(const std::string& label, Extents... extents) {
  return V(Kokkos::view_alloc(Kokkos::WithoutInitializing, label), extents...);
}

// A view of `extent` rows, allocated (uncleared) only when it has another size: a step allocates
// nothing after the first (a fresh allocation costs page faults on a CPU, a synchronising cudaMalloc on
// a GPU).
template <class V>
void ensure_extent(V& view, const std::string& label, int extent) {
  if (static_cast<int>(view.extent(0)) != extent) view = uncleared<V>(label, extent);
}

// to(k) = from_rows(from(k)) for k < count (two overloads: nvcc rejects first captures in if constexpr).
template <class Space, class Row, class... Properties>
void gather_rows(const Kokkos::View<Row*, Properties...>& to, const Kokkos::View<Row*, Properties...>& from_rows,
                 const ViewOf<Space, int*>& from, int count) {
  Kokkos::parallel_for(
      "dustagg::gather_rows", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int k) { to(k) = from_rows(from(k)); });
}
template <class Space, int Columns, class... Properties>
void gather_rows(const Kokkos::View<double* [Columns], Properties...>& to, const Kokkos::View<double* [Columns], Properties...>& from_rows,
                 const ViewOf<Space, int*>& from, int count) {
  Kokkos::parallel_for(
      "dustagg::gather_rows", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int k) {
        for (int c = 0; c < Columns; ++c) to(k, c) = from_rows(from(k), c);
      });
}

// values(k) = to(values(k)) for k < count: indices renumbered after their rows moved.
template <class Space>
void map_through(int count, const ViewOf<Space, int*>& values, const ViewOf<Space, int*>& to) {
  Kokkos::parallel_for(
      "dustagg::map_through", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int k) { values(k) = to(values(k)); });
}

// view(k) = old view(from(k)) for k < count, written into `spare` (of the same shape) and swapped in, so
// that `spare` then holds the old storage for the next view of that shape; rows from count on are unused.
template <class Space, class View>
void permute_rows(View& view, View& spare, const ViewOf<Space, int*>& from, int count) {
  ensure_extent(spare, view.label(), static_cast<int>(view.extent(0)));
  gather_rows<Space>(spare, view, from, count);
  std::swap(view, spare);
}

}  // namespace dustagg::kernels
