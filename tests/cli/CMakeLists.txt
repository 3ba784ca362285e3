# Command-line behaviour. Each bad-input case must exit non-zero with a one-line error naming the
# problem and leave no output directory.
set(expect_error ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.sh)
set(out ${CMAKE_CURRENT_BINARY_DIR}/out)
set(bad_material ${CMAKE_CURRENT_SOURCE_DIR}/../data/incomplete_material.toml)

function(dustagg_cli_error name expected)
  add_test(NAME cli.${name} COMMAND ${expect_error} "${expected}" ${out}/${name} $<TARGET_FILE:dustagg> ${ARGN})
endfunction()

dustagg_cli_error(unknown_option "--sped" pair --sped 1 --output ${out}/unknown_option)
dustagg_cli_error(negative_speed "speed" pair --speed -1 --output ${out}/negative_speed)
dustagg_cli_error(nan_speed "speed" pair --speed nan --output ${out}/nan_speed)
dustagg_cli_error(infinite_speed "speed" pair --speed inf --output ${out}/infinite_speed)
dustagg_cli_error(offset_one "offset" pair --speed 1 --offset 1 --output ${out}/offset_one)
dustagg_cli_error(negative_offset "offset" pair --speed 1 --offset -0.1 --output ${out}/negative_offset)
dustagg_cli_error(dt_too_large "stability limit" pair --speed 1 --dt 4e-10 --output ${out}/dt_too_large)
dustagg_cli_error(unknown_damping "--damping" pair --speed 1 --damping sticky --output ${out}/unknown_damping)
dustagg_cli_error(no_speed "--speed" pair --output ${out}/no_speed)
dustagg_cli_error(missing_material "nonexistent.toml" pair --speed 1 --material ${out}/nonexistent.toml --output ${out}/missing_material)
dustagg_cli_error(incomplete_material "missing field 'youngs_modulus'" pair --speed 1 --material ${bad_material} --output ${out}/incomplete_material)
dustagg_cli_error(unknown_command "pear" pear --speed 1)

add_test(NAME cli.output_directory COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_output.sh $<TARGET_FILE:dustagg> ${out}/output_directory)
add_test(NAME cli.version COMMAND dustagg --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^dustagg [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli.info_lists_backends COMMAND dustagg info)
set_tests_properties(cli.info_lists_backends PROPERTIES PASS_REGULAR_EXPRESSION "backends: reference")
