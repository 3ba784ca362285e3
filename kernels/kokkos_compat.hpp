// The one place where the differences between Kokkos 3.4 (Debian 12) and Kokkos 4.x are hidden.
// Include it before any core/physics header in a Kokkos translation unit: the physics headers then
// compile as KOKKOS_INLINE_FUNCTION with Kokkos's math, for host spaces and under nvcc/hipcc.
#pragma once

#include <Kokkos_Core.hpp>
#include <exception>
#include <new>
#include <string>

#define DUSTAGG_KOKKOS_COMPAT 1
#define DUSTAGG_KOKKOS_FUNCTION KOKKOS_INLINE_FUNCTION

namespace dustagg {

// Math functions: Kokkos::Experimental up to 3.6, Kokkos:: from 3.7 on.
namespace kokkos_math {
#if KOKKOS_VERSION >= 30700
namespace ns = ::Kokkos;
#else
namespace ns = ::Kokkos::Experimental;
#endif
using ns::cbrt;
using ns::cos;
using ns::fabs;
using ns::floor;
using ns::isfinite;
using ns::pow;
using ns::sin;
using ns::sqrt;
}  // namespace kokkos_math

namespace kokkos_compat {

// Labelled fences exist from Kokkos 3.6 on; older versions fence without a label.
inline void fence(const std::string& label) {
#if KOKKOS_VERSION >= 30600
  Kokkos::fence(label);
#else
  (void)label;
  Kokkos::fence();
#endif
}

// Initialises Kokkos with a thread count (0: Kokkos's default) and a device (-1: Kokkos's default), and
// nothing else from argv.
inline void initialize(int num_threads, int device_id) {
#if KOKKOS_VERSION >= 30700
  Kokkos::InitializationSettings settings;
  if (num_threads > 0) settings.set_num_threads(num_threads);
  if (device_id >= 0) settings.set_device_id(device_id);
  Kokkos::initialize(settings);
#else
  Kokkos::InitArguments arguments;
  if (num_threads > 0) arguments.num_threads = num_threads;
  if (device_id >= 0) arguments.device_id = device_id;
  Kokkos::initialize(arguments);
#endif
}

// Whether an exception is a full memory space. Kokkos 3.4 and 4.x alike report one as a
// std::runtime_error whose text says it "failed to allocate" (3.4 appends a traceback line); host
// containers throw std::bad_alloc. Its reason: the first line of the text.
inline bool is_allocation_failure(const std::exception& e) {
  return dynamic_cast<const std::bad_alloc*>(&e) != nullptr || std::string(e.what()).find("failed to allocate") != std::string::npos;
}
inline std::string allocation_failure_reason(const std::exception& e) {
  const std::string what = e.what();
  return what.substr(0, what.find('\n'));
}

// A hint that the cache line at `address` will be read soon: contact kernels read their partners'
// rows in an order the hardware prefetcher cannot follow. Host compilers only; a no-op on GPUs, which
// hide the latency with other warps instead.
// On x86-64 it is the instruction itself: g++ 12 drops a __builtin_prefetch in a loop of its own inside
// a kernel's loop (the gather's look ahead compiled to nothing), and an asm statement it must keep.
KOKKOS_INLINE_FUNCTION void prefetch(const void* address) {
#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__)
  (void)address;
#elif defined(__x86_64__) && defined(__GNUC__)
  asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(address)));
#else
  __builtin_prefetch(address);
#endif
}

}  // namespace kokkos_compat
}  // namespace dustagg

// printf from device code: Kokkos::printf from 4.2 on, the C printf (device-callable) before.
#if KOKKOS_VERSION >= 40200
#define DUSTAGG_DEVICE_PRINTF(...) Kokkos::printf(__VA_ARGS__)
#else
#define DUSTAGG_DEVICE_PRINTF(...) ::printf(__VA_ARGS__)
#endif
