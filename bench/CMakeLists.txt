# Benchmarks: each prints a table and writes JSON. bench/README.md records measured figures.
add_executable(dustagg_bench_pair pair_collisions.cpp)
target_link_libraries(dustagg_bench_pair PRIVATE dustagg_core dustagg_reference nlohmann_json::nlohmann_json)
add_executable(dustagg_bench_generators generators.cpp)
target_link_libraries(dustagg_bench_generators PRIVATE dustagg_core nlohmann_json::nlohmann_json)
find_package(benchmark REQUIRED)
add_executable(dustagg_bench_kernels kernels.cpp)
target_link_libraries(dustagg_bench_kernels PRIVATE dustagg_kernels dustagg_kokkos dustagg_reference benchmark::benchmark)
# A smoke run at the smallest size keeps the benchmark from rotting (label: bench, not in the default run).
add_test(NAME bench.kernels_smoke COMMAND dustagg_bench_kernels --benchmark_filter=/10000$ --benchmark_min_time=0.01)
set_tests_properties(bench.kernels_smoke PROPERTIES LABELS "bench;slow")
# What accuracy costs in time (docs/accuracy.md): dustagg_bench_accuracy --output DIR (about 15 min).
add_executable(dustagg_bench_accuracy accuracy.cpp)
target_link_libraries(dustagg_bench_accuracy PRIVATE dustagg_core dustagg_reference dustagg_kokkos nlohmann_json::nlohmann_json)
add_test(NAME bench.accuracy_quick COMMAND dustagg_bench_accuracy --quick --output ${CMAKE_CURRENT_BINARY_DIR}/accuracy_quick)
set_tests_properties(bench.accuracy_quick PROPERTIES LABELS "bench;slow")
# The one-shot GPU check (bench/gpu_check.sh): it refuses, saying what it lacks, where it cannot run, and
# leaves nothing behind; its quick form runs on a host backend (label bench: a smoke run of a few minutes).
add_test(NAME bench.gpu_check_refuses_an_absent_backend
         COMMAND ${PROJECT_SOURCE_DIR}/bench/gpu_check.sh --prebuilt ${CMAKE_BINARY_DIR} --backend kokkos-absent
                 --output ${CMAKE_CURRENT_BINARY_DIR}/gpu_check_refused)
set_tests_properties(bench.gpu_check_refuses_an_absent_backend PROPERTIES
                     PASS_REGULAR_EXPRESSION "cannot run: backend kokkos-absent is not in this build \\(backends: reference")
if(NOT "CUDA" IN_LIST Kokkos_DEVICES AND NOT "HIP" IN_LIST Kokkos_DEVICES)
  add_test(NAME bench.gpu_check_refuses_a_build_without_gpu
           COMMAND ${PROJECT_SOURCE_DIR}/bench/gpu_check.sh --prebuilt ${CMAKE_BINARY_DIR}
                   --output ${CMAKE_CURRENT_BINARY_DIR}/gpu_check_refused)
  set_tests_properties(bench.gpu_check_refuses_a_build_without_gpu PROPERTIES
                       PASS_REGULAR_EXPRESSION "cannot run: this build has no GPU backend")
endif()
set(gpu_check_quick ${CMAKE_CURRENT_BINARY_DIR}/gpu_check_quick)
add_test(NAME bench.gpu_check_quick_on_host
         COMMAND sh -c "rm -rf '${gpu_check_quick}' && '${PROJECT_SOURCE_DIR}/bench/gpu_check.sh' --prebuilt '${CMAKE_BINARY_DIR}' \
                        --backend kokkos-serial --quick --output '${gpu_check_quick}'")
set_tests_properties(bench.gpu_check_quick_on_host PROPERTIES LABELS "bench;slow")
# Kernel times by name, loaded into any program through Kokkos Tools (bench/kernel_times.cpp). Named
# dustagg_kernel_times.so (no lib prefix), so that ../shared/tools/pack-for-gpu.sh packs it with the
# programs and bench/gpu_check.sh finds it in the kit.
add_library(dustagg_kernel_times MODULE kernel_times.cpp)
set_target_properties(dustagg_kernel_times PROPERTIES PREFIX "")
add_test(NAME bench.kernel_times_count_the_steps
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_kernel_times.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}/examples
                 ${CMAKE_CURRENT_BINARY_DIR}/kernel_times_check)
