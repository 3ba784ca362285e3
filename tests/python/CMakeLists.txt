# The Python package (apps/python/dustagg) under pytest: readers, figures, the third-party readers meshio
# and ASE on our files, and `dustagg plot`. The outputs they read are written in the test by the dustagg
# program built here. Needs a Python 3 with the modules below (Debian packages in .ci/debian-packages).
set(modules numpy h5py matplotlib pytest meshio ase)
string(REPLACE ";" ", " module_list "${modules}")
set(test_python "")
foreach(candidate "$ENV{DUSTAGG_PYTHON}" python3 /usr/bin/python3)  # as dustagg plot looks for one
  if(candidate STREQUAL "")
    continue()
  endif()
  execute_process(COMMAND ${candidate} -c "import sys, ${module_list}; print(sys.executable)"
                  RESULT_VARIABLE status OUTPUT_VARIABLE executable OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(status EQUAL 0)
    set(test_python ${executable})
    break()
  endif()
endforeach()

foreach(suite readers figures real_readers plot_command bad_samples sweep_outputs h5md_conformance workers slurm size_trend resume_energies)
  if(test_python)
    add_test(NAME python.${suite}
             COMMAND ${test_python} -m pytest -q -rs -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp_${suite}
                     ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py)
    set_tests_properties(python.${suite} PROPERTIES LABELS python
      ENVIRONMENT "DUSTAGG_EXE=$<TARGET_FILE:dustagg>;PYTHONPATH=${PROJECT_SOURCE_DIR}/apps/python;PYTHONDONTWRITEBYTECODE=1")
    if(suite STREQUAL "slurm")  # a real one-node Slurm (tests/python/local_slurm.py); skipped without slurm-wlm and munge
      set_tests_properties(python.slurm PROPERTIES LABELS "python;slurm" SKIP_REGULAR_EXPRESSION "Slurm is not installed")
    endif()
  else()
    add_test(NAME python.${suite} COMMAND ${CMAKE_COMMAND} -E echo "skipped: no Python 3 with ${module_list} (apt-get install python3-pytest python3-meshio python3-ase python3-matplotlib python3-h5py)")
    set_tests_properties(python.${suite} PROPERTIES LABELS python SKIP_REGULAR_EXPRESSION "skipped: ")
  endif()
endforeach()
if(NOT test_python)
  message(WARNING "the Python tests are skipped: no Python 3 with ${module_list}")
endif()
