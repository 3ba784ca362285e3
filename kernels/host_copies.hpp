// Copies between the engine's views and the host, made only for outputs, checks and restores. They
// always go through a host view of their own (Kokkos::create_mirror), never through an alias of a
// host-accessible view, so that every backend makes the same copies and Kokkos's deep-copy hook sees
// each of them (tests/test_device_residency.cpp counts them).
#pragma once

#include "kokkos_compat.hpp"

namespace dustagg::kernels {

// A host copy of view.
template <class V>
auto host_copy(const V& view) {
  auto host = Kokkos::create_mirror(view);
  Kokkos::deep_copy(host, view);
  return host;
}

// A host view shaped like view, to fill and then copy in with Kokkos::deep_copy(view, buffer).
template <class V>
auto host_buffer(const V& view) {
  return Kokkos::create_mirror(view);
}

}  // namespace dustagg::kernels
