# Finds Kokkos and gives the imported target Kokkos::kokkos a usable include path.
#
# Debian 12 ships Kokkos 3.4.1 inside Trilinos (libtrilinos-kokkos-dev). Its KokkosConfig.cmake
# points Kokkos::kokkos at <prefix>/include, but the headers live in ${Kokkos_INCLUDE_DIRS}
# (<prefix>/include/trilinos). A user's Kokkos 4.x, selected with -DKokkos_ROOT=..., needs no fix.
find_package(Kokkos REQUIRED)

if(Kokkos_VERSION VERSION_LESS 3.5)
  set_target_properties(Kokkos::kokkos PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${Kokkos_INCLUDE_DIRS}")
  # The Trilinos export names its libraries without a path; point the linker at them.
  set_property(TARGET Kokkos::kokkos APPEND PROPERTY INTERFACE_LINK_DIRECTORIES "${Kokkos_LIBRARY_DIRS}")
endif()

message(STATUS "dustagg: Kokkos ${Kokkos_VERSION} from ${Kokkos_DIR} (devices: ${Kokkos_DEVICES})")

# The presets for a backend (CMakePresets.json) refuse a Kokkos without it, rather than build without it.
set(DUSTAGG_REQUIRE_KOKKOS_DEVICE "" CACHE STRING "Fail unless the Kokkos found has this device (OPENMP, CUDA, HIP)")
if(DUSTAGG_REQUIRE_KOKKOS_DEVICE AND NOT DUSTAGG_REQUIRE_KOKKOS_DEVICE IN_LIST Kokkos_DEVICES)
  message(FATAL_ERROR "dustagg: this build needs a Kokkos with ${DUSTAGG_REQUIRE_KOKKOS_DEVICE}, but the Kokkos "
                      "${Kokkos_VERSION} found in ${Kokkos_DIR} has only ${Kokkos_DEVICES}: point -DKokkos_ROOT (or the "
                      "environment variable Kokkos_ROOT) at one built with it")
endif()

add_library(dustagg_device_flags INTERFACE)
# Device builds: nvcc only warns about host calls from device code and implicit captures of this;
# make both errors, and let Eigen's fixed-size types run on the device.
if("CUDA" IN_LIST Kokkos_DEVICES)
  target_compile_options(dustagg_device_flags INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-Werror=cross-execution-space-call,ext-lambda-captures-this --expt-relaxed-constexpr>)
endif()
# HIP builds use hipcc as the C++ compiler, which compiles every file as HIP source; HIP's __noinline__
# macro then breaks toml++. Plain C++ everywhere, and HIP again for the Kokkos translation units (their
# -xhip comes after the directory's -xc++ on the command line, and the last one counts).
if("HIP" IN_LIST Kokkos_DEVICES)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-xc++>)
  target_compile_options(dustagg_device_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-xhip>)
endif()
