#include "kokkos/kokkos_info.hpp"

#include "kokkos_compat.hpp"

namespace dustagg {

KokkosBuildInfo kokkos_build_info() {
  KokkosBuildInfo info;
  info.version = std::to_string(KOKKOS_VERSION / 10000) + "." + std::to_string(KOKKOS_VERSION / 100 % 100) + "." +
                 std::to_string(KOKKOS_VERSION % 100);
#if defined(KOKKOS_ENABLE_SERIAL)
  info.spaces.push_back("serial");
#endif
#if defined(KOKKOS_ENABLE_OPENMP)
  info.spaces.push_back("openmp");
#endif
#if defined(KOKKOS_ENABLE_CUDA)
  info.spaces.push_back("cuda");
#endif
#if defined(KOKKOS_ENABLE_HIP)
  info.spaces.push_back("hip");
#endif
  return info;
}

}  // namespace dustagg
