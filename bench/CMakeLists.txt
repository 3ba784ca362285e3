# Benchmarks: each prints a table and writes JSON. bench/README.md records measured figures.
add_executable(dustagg_bench_pair pair_collisions.cpp)
target_link_libraries(dustagg_bench_pair PRIVATE dustagg_core dustagg_reference nlohmann_json::nlohmann_json)
add_executable(dustagg_bench_generators generators.cpp)
target_link_libraries(dustagg_bench_generators PRIVATE dustagg_core nlohmann_json::nlohmann_json)
