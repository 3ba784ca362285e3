// What the Kokkos in this build offers: its version and the execution spaces compiled in.
#pragma once

#include <string>
#include <vector>

namespace dustagg {

struct KokkosBuildInfo {
  std::string version;              // e.g. "3.4.1"
  std::vector<std::string> spaces;  // e.g. {"serial", "openmp"}
};

KokkosBuildInfo kokkos_build_info();

}  // namespace dustagg
