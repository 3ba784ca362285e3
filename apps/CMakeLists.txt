add_subdirectory(dustagg)
