# Kokkos kernels: header-only, templated on the execution space; they call core/physics only.
add_library(dustagg_kernels INTERFACE)
target_include_directories(dustagg_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dustagg_kernels INTERFACE dustagg_core Kokkos::kokkos dustagg_device_flags)
