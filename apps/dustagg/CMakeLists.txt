add_executable(dustagg main.cpp cpu_check.cpp analysis_report.cpp cmd_analyze.cpp cmd_export.cpp cmd_generate.cpp cmd_render.cpp cmd_run.cpp cmd_erode.cpp erode_interim.cpp erode_slurm.cpp erode_status.cpp erode_work.cpp erode_workers.cpp cmd_plot.cpp cmd_info.cpp cmd_pair.cpp engines.cpp output_files.cpp python_tool.cpp)
target_link_libraries(dustagg PRIVATE dustagg_core dustagg_reference dustagg_kokkos CLI11::CLI11 nlohmann_json::nlohmann_json)
# The figures' Python package in this checkout (used while it exists; else an installed one).
target_compile_definitions(dustagg PRIVATE DUSTAGG_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}/apps/python")
