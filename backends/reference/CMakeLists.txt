add_library(dustagg_reference STATIC cell_list.cpp reference_engine.cpp)
target_include_directories(dustagg_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dustagg_reference PUBLIC dustagg_core)
