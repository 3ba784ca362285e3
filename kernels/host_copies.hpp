// Copies between the engine's views and the host, made only for outputs, checks and restores. They
// always go through a host view of their own (labelled as Kokkos::create_mirror labels it), never through
// an alias of a host-accessible view, so that every backend makes the same copies and Kokkos's deep-copy
// hook sees each of them (tests/test_device_residency.cpp counts them).
#pragma once

#include <algorithm>
#include <utility>

#include "kokkos_compat.hpp"

namespace dustagg::kernels {

// A host view shaped like view, to fill and then copy in with Kokkos::deep_copy(view, buffer). Uncleared,
// unlike Kokkos::create_mirror's: a copy overwrites every element, a filling every row the engine reads
// (a restore's contacts, the first of the capacity's rows).
template <class V>
typename V::HostMirror host_buffer(const V& view) {
  return typename V::HostMirror(Kokkos::view_alloc(Kokkos::WithoutInitializing, view.label() + "_mirror"), view.layout());
}

// A host copy of view.
template <class V>
typename V::HostMirror host_copy(const V& view) {
  auto host = host_buffer(view);
  Kokkos::deep_copy(host, view);
  return host;
}

// A host copy of the first `rows` rows of a view of rank 1 or 2 (the contacts in use of arrays sized
// for the capacity), or of all of them where it has fewer (the empty history of an effect a set lacks).
template <class V>
auto host_copy_rows(const V& view, int rows) {
  static_assert(V::rank == 1 || V::rank == 2, "rows of a view of rank 1 or 2");
  const auto used = std::make_pair(0, std::min(rows, static_cast<int>(view.extent(0))));
  if constexpr (V::rank == 1) return host_copy(Kokkos::subview(view, used));
  else return host_copy(Kokkos::subview(view, used, Kokkos::ALL));
}

}  // namespace dustagg::kernels
