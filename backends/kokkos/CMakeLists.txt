# Kokkos backends: one small file per execution space (compiled to nothing where this Kokkos lacks it),
# the registry that names them, and the build's Kokkos description for `dustagg info`.
add_library(dustagg_kokkos STATIC kokkos_info.cpp kokkos_engines.cpp serial.cpp openmp.cpp cuda.cpp hip.cpp)
target_include_directories(dustagg_kokkos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# PRIVATE: only these translation units see Kokkos (and, in CUDA builds, go through nvcc_wrapper).
target_link_libraries(dustagg_kokkos PUBLIC dustagg_core PRIVATE dustagg_kernels)
