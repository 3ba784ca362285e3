# Kokkos backends: initialisation and device queries here; the per-space engines join them with the
# kernels issue, each a small file and an entry below.
add_library(dustagg_kokkos STATIC kokkos_info.cpp)
target_include_directories(dustagg_kokkos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# PRIVATE: only these translation units see Kokkos (and, in CUDA builds, go through nvcc_wrapper).
target_link_libraries(dustagg_kokkos PRIVATE dustagg_kernels)
