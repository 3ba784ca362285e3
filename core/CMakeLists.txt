configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

add_library(dustagg_core STATIC
  analysis/structure.cpp
  generators/aggregation.cpp
  generators/bcca.cpp
  generators/generators.cpp
  generators/rbd.cpp
  generators/spatial_hash.cpp
  engine/engine.cpp
  erosion/counting.cpp
  erosion/erosion_run.cpp
  erosion/experiment.cpp
  erosion/fits.cpp
  erosion/launch_plan.cpp
  erosion/launch_records.cpp
  erosion/results.cpp
  erosion/placement.cpp
  erosion/sweep.cpp
  experiments/cake_walls.cpp
  experiments/pair_collision.cpp
  io/atomic_output.cpp
  io/checkpoint.cpp
  io/h5md_writer.cpp
  io/sample_io.cpp
  io/xdmf.cpp
  material/material_file.cpp
  render/sphere_renderer.cpp
  scene/scene.cpp
)
target_include_directories(dustagg_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(dustagg_core PUBLIC Eigen3::Eigen fmt::fmt PRIVATE tomlplusplus::tomlplusplus hdf5::hdf5 PNG::PNG nlohmann_json::nlohmann_json)
