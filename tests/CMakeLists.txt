include(GoogleTest)

# Scenes that several test programs run.
add_library(dustagg_test_scenes STATIC test_scenes.cpp)
target_link_libraries(dustagg_test_scenes PUBLIC dustagg_core)

# Host-only suites: physics formulas, materials, the reference engine, experiments and I/O.
add_executable(dustagg_tests
  test_constants.cpp
  test_jkr.cpp
  test_tangential.cpp
  test_verlet.cpp
  test_wall.cpp
  test_wall_contacts.cpp
  test_erosion.cpp
  test_stability.cpp
  test_input_fuzz.cpp
  test_atomic_output.cpp
  test_material_file.cpp
  test_cell_list.cpp
  test_pair_collisions.cpp
  test_energy_conservation.cpp
  test_energy_ledger.cpp
  test_h5md.cpp
  test_generators.cpp
  test_structure.cpp
  test_checkpoint.cpp
  test_ensemble.cpp
)
target_link_libraries(dustagg_tests PRIVATE dustagg_core dustagg_test_scenes dustagg_reference hdf5::hdf5 tomlplusplus::tomlplusplus GTest::gtest_main)
target_compile_definitions(dustagg_tests PRIVATE DUSTAGG_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                                 DUSTAGG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
# PRE_TEST: list the tests when ctest runs, not at build time (a CUDA build may lack a GPU to run on).
gtest_discover_tests(dustagg_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST)

# The physics headers compiled as Kokkos kernels, and every Kokkos backend against the reference.
add_executable(dustagg_kokkos_tests test_physics_in_kokkos.cpp host_flavour.cpp test_equivalence.cpp test_stability_kokkos.cpp
                                   test_neighbour_search.cpp test_counting_sort.cpp test_device_residency.cpp test_corrector_in_lanes.cpp
                                   test_contact_slots.cpp)
target_link_libraries(dustagg_kokkos_tests PRIVATE dustagg_kernels dustagg_kokkos dustagg_reference dustagg_test_scenes GTest::gtest)
# The engines allocate storage uncleared where a kernel writes a row before any reads it (kernels/views.hpp);
# glibc then fills each allocation with a byte pattern instead of leaving zeros, so that a pass reading
# a row nobody wrote fails here rather than passing on fresh, zeroed pages.
gtest_discover_tests(dustagg_kokkos_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT MALLOC_PERTURB_=165)
# The long versions of the hard cases (1e5 steps at rest, the whole 256-monomer impact): minutes.
add_test(NAME stability.long COMMAND dustagg_kokkos_tests --gtest_filter=StabilityKokkos.*)
set_tests_properties(stability.long PROPERTIES ENVIRONMENT DUSTAGG_LONG_STABILITY=1 LABELS slow)

# The command line: bad input gives a one-line error, a non-zero exit and no output left behind.
add_subdirectory(cli)
add_subdirectory(python)
