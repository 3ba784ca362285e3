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
dustagg_cli_error(zero_threads "--threads: Value 0" --threads 0 pair --speed 1 --output ${out}/zero_threads)
dustagg_cli_error(negative_device "--device: Value -2" pair --speed 1 --device -2 --output ${out}/negative_device)
# The Kokkos options before or after the command; Kokkos starts with the first Kokkos engine.
add_test(NAME cli.kokkos_options COMMAND dustagg pair --speed 1 --backend kokkos-serial --threads 1 --device 0)
set_tests_properties(cli.kokkos_options PROPERTIES PASS_REGULAR_EXPRESSION "kinetic_translational")

add_test(NAME cli.output_directory COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_output.sh $<TARGET_FILE:dustagg> ${out}/output_directory)
add_test(NAME cli.version COMMAND dustagg --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^dustagg [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli.info_lists_backends COMMAND dustagg info)
set_tests_properties(cli.info_lists_backends PROPERTIES PASS_REGULAR_EXPRESSION "backends: reference")
# The build's instruction set, on a CPU without it (under QEMU): a clear stop, or a normal run if generic.
add_test(NAME cli.cpu_target COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_cpu.sh $<TARGET_FILE:dustagg> ${DUSTAGG_CPU_TARGET} ${out}/cpu_target)

# Samples: generate, analyze, render, export.
set(foreign ${CMAKE_CURRENT_SOURCE_DIR}/../data/incomplete_material.toml)
dustagg_cli_error(generate_unknown_kind "dla" generate dla --n 10 --output ${out}/generate_unknown_kind)
dustagg_cli_error(generate_zero_n "--n" generate pca --n 0 --output ${out}/generate_zero_n)
dustagg_cli_error(generate_negative_n "--n" generate pca --n -5 --output ${out}/generate_negative_n)
dustagg_cli_error(generate_tiny_base "base" generate rbd --n 10 --base-um 0.5 0.5 --output ${out}/generate_tiny_base)
dustagg_cli_error(generate_bcca_not_power_of_two "power of two" generate bcca --n 1000 --output ${out}/generate_bcca_not_power_of_two)
dustagg_cli_error(generate_unwritable "not writable" generate pca --n 10 --output /nonexistent/dir/sample.h5)
dustagg_cli_error(analyze_missing "no such file" analyze ${out}/missing.h5)
dustagg_cli_error(analyze_foreign "not an HDF5 file" analyze ${foreign})
dustagg_cli_error(render_foreign "not an HDF5 file" render ${foreign} --output ${out}/render_foreign)
dustagg_cli_error(export_foreign "not an HDF5 file" export ${foreign} --output ${out}/export_foreign)
add_test(NAME cli.samples COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_samples.sh $<TARGET_FILE:dustagg> ${out}/samples)

# Scenes: every example runs (shortened), and bad scenes are refused naming the key.
set(examples ${PROJECT_SOURCE_DIR}/examples)
foreach(example cake_bombardment aggregate_at_rest)
  add_test(NAME cli.example_${example}
           COMMAND dustagg run ${examples}/${example}.toml --set run.steps=20 --set run.output_every=10
                   --output ${out}/example_${example} --overwrite)
endforeach()
dustagg_cli_error(scene_missing "no such file" run ${out}/missing.toml --output ${out}/scene_missing)
dustagg_cli_error(scene_unknown_key "unknown key 'run.stpes'" run ${examples}/cake_bombardment.toml --set run.stpes=5 --output ${out}/scene_unknown_key)
dustagg_cli_error(scene_wrong_type "'run.steps' must be an integer" run ${examples}/cake_bombardment.toml --set run.steps=\"many\" --output ${out}/scene_wrong_type)
dustagg_cli_error(scene_negative_speed "projectiles.speed_m_s" run ${examples}/cake_bombardment.toml --set projectiles.speed_m_s=-15 --output ${out}/scene_negative_speed)
dustagg_cli_error(scene_nan_dt "run.dt_s" run ${examples}/cake_bombardment.toml --set run.dt_s=nan --output ${out}/scene_nan_dt)
dustagg_cli_error(scene_dt_too_large "run.dt_s" run ${examples}/cake_bombardment.toml --set run.dt_s=1e-9 --output ${out}/scene_dt_too_large)
dustagg_cli_error(scene_bad_damping "effects.damping" run ${examples}/cake_bombardment.toml --set effects.damping=\"sticky\" --output ${out}/scene_bad_damping)
dustagg_cli_error(scene_unknown_backend "unknown backend 'gpu9000'" run ${examples}/cake_bombardment.toml --backend gpu9000 --output ${out}/scene_unknown_backend)
dustagg_cli_error(scene_missing_sample_file "sample.file" run ${examples}/cake_bombardment.toml --set sample.file=\"nothere.h5\" --output ${out}/scene_missing_sample_file)
dustagg_cli_error(scene_bad_set "KEY=VALUE" run ${examples}/cake_bombardment.toml --set runsteps --output ${out}/scene_bad_set)
add_test(NAME cli.run_outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_run.sh $<TARGET_FILE:dustagg> ${out}/run_outputs ${examples})
add_test(NAME cli.resume_is_bit_identical COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_resume.sh $<TARGET_FILE:dustagg> ${out}/resume ${examples}/cake_bombardment.toml)

# Erosion sweeps: a sweep interrupted and resumed gives the same table as an uninterrupted one; the
# figures are made; bad sweeps are refused before any run starts.
set(sweeps ${CMAKE_CURRENT_SOURCE_DIR}/../data/sweeps)
add_test(NAME cli.erode_resume_gives_the_same_table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_erode.sh $<TARGET_FILE:dustagg> ${out}/erode ${sweeps}/tiny.toml)
# Runs sharing one engine (cakes on one target with its walls; free aggregates in a passivation series)
# give the table of the runs alone.
add_test(NAME cli.erode_launch_cake_gives_the_same_table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_launch.sh $<TARGET_FILE:dustagg> ${out}/launch_cake ${sweeps}/launch_cake.toml 3)
add_test(NAME cli.erode_launch_aggregate_gives_the_same_table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_launch.sh $<TARGET_FILE:dustagg> ${out}/launch_aggregate ${sweeps}/launch_aggregate.toml 2)
file(GLOB erosion_examples ${examples}/erosion/*.toml)
foreach(sweep ${erosion_examples})
  get_filename_component(sweep_name ${sweep} NAME_WE)
  add_test(NAME cli.erode_example_${sweep_name} COMMAND dustagg erode ${sweep} --dry-run)
  set_tests_properties(cli.erode_example_${sweep_name} PROPERTIES PASS_REGULAR_EXPRESSION " runs \\(")
endforeach()
dustagg_cli_error(erode_missing_target "no such file" erode ${sweeps}/missing_target.toml --output ${out}/erode_missing_target)
dustagg_cli_error(erode_empty_velocities "'velocities_m_s' is empty" erode ${sweeps}/empty_velocities.toml --output ${out}/erode_empty_velocities)
dustagg_cli_error(erode_projectile_too_large "larger than 10 %" erode ${sweeps}/large_projectile.toml --output ${out}/erode_projectile_too_large)
dustagg_cli_error(erode_zero_speed "'velocities_m_s' holds 0" erode ${sweeps}/zero_speed.toml --output ${out}/erode_zero_speed)
dustagg_cli_error(erode_unknown_key "unknown key 'targets[0].size'" erode ${sweeps}/unknown_target_key.toml --output ${out}/erode_unknown_key)
dustagg_cli_error(erode_cake_protocol_on_aggregate "needs a cake" erode ${sweeps}/cake_protocol_on_aggregate.toml --output ${out}/erode_cake_protocol_on_aggregate)
dustagg_cli_error(plot_not_a_sweep "not the output of dustagg erode" plot ${out}/nothing-here)
add_test(NAME cli.nan_stops_the_run_and_keeps_the_checkpoint
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_nan.sh $<TARGET_FILE:dustagg> ${out}/nan ${examples}/cake_bombardment.toml)
add_test(NAME cli.out_of_memory_names_the_bytes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_out_of_memory.sh $<TARGET_FILE:dustagg> ${out}/out_of_memory ${examples}/cake_bombardment.toml)
add_test(NAME cli.killed_run_resumes_bit_identically
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_kill.sh $<TARGET_FILE:dustagg> ${out}/kill ${examples}/cake_bombardment.toml)
# --overwrite never destroys what dustagg did not write; failed runs leave nothing that blocks the next.
add_test(NAME cli.overwrite_replaces_only_dustagg_outputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_overwrite.sh $<TARGET_FILE:dustagg> ${out}/overwrite
                 ${examples}/aggregate_at_rest.toml ${sweeps}/tiny.toml)
# Values out of range are refused with the range in words, whatever the option's type.
dustagg_cli_error(dt_zero "dt must lie in [P_s/1e4, 0.05 P_s]" pair --speed 1 --dt 0 --output ${out}/dt_zero)
dustagg_cli_error(dt_negative "dt must lie in" pair --speed 1 --dt -1e-10 --output ${out}/dt_negative)
dustagg_cli_error(dt_nan "dt must lie in" pair --speed 1 --dt nan --output ${out}/dt_nan)
dustagg_cli_error(dt_endless "dt must lie in" pair --speed 1 --dt 1e-18 --output ${out}/dt_endless)
dustagg_cli_error(output_every_zero "--output-every: must be a whole number >= 1, got '0'" pair --speed 1 --output-every 0 --output ${out}/output_every_zero)
dustagg_cli_error(seed_negative "--seed: must be a whole number >= 0, got '-1'" generate pca --n 10 --seed -1 --output ${out}/seed_negative.h5)
dustagg_cli_error(unwritable_sample "cannot write '/proc/dustagg-test.h5'" generate pca --n 10 --output /proc/dustagg-test.h5)
# Generator options are checked as given: each error names the option.
dustagg_cli_error(generate_zero_height "--height-um must be positive when given" generate rbd --height-um 0 --output ${out}/zero_height.h5)
dustagg_cli_error(generate_n_and_height "--height-um is a second size" generate rbd --n 100 --height-um 5 --output ${out}/n_and_height.h5)
dustagg_cli_error(generate_unused_base "--base-um is not used by the pca generator" generate pca --n 100 --base-um 5 5 --output ${out}/unused_base.h5)
dustagg_cli_error(generate_unused_migration "--migration is not used by the pca generator" generate pca --n 100 --migration closest --output ${out}/unused_migration.h5)
dustagg_cli_error(generate_zero_cut "--cut-sphere-um must be positive when given" generate pca --n 100 --cut-sphere-um 0 --output ${out}/zero_cut.h5)
dustagg_cli_error(generate_bcca_not_power "--n must be a power of two for bcca" generate bcca --n 100 --output ${out}/bcca.h5)
dustagg_cli_error(scene_unused_generator_key "'sample.base_um' is not used by the pca generator" run ${examples}/aggregate_at_rest.toml --set "sample.base_um=[5, 5]" --output ${out}/scene_unused_key)
dustagg_cli_error(sweep_bcca_not_power "'targets[0].n' must be a power of two for bcca" erode ${sweeps}/bcca_not_power.toml --output ${out}/sweep_bcca)
# Speeds the model cannot resolve are refused; under-resolved collisions are reported, not hidden.
dustagg_cli_error(pair_speed_too_high "more than a tenth of the radius" pair --speed 1e9 --output ${out}/pair_speed_too_high)
add_test(NAME cli.pair_under_resolved_warns COMMAND dustagg pair --speed 250 --json)
set_tests_properties(cli.pair_under_resolved_warns PROPERTIES
  PASS_REGULAR_EXPRESSION "\"warnings\":\\[\"under-resolved: 9 steps in contact \\(fewer than 10\\); lower --dt\"\\]")
add_test(NAME cli.pair_resolved_has_no_warning COMMAND dustagg pair --speed 1 --json)
set_tests_properties(cli.pair_resolved_has_no_warning PROPERTIES PASS_REGULAR_EXPRESSION "\"warnings\":\\[\\]" FAIL_REGULAR_EXPRESSION "warning:")
# What only the target sample can tell is checked by the dry run too, and by the real run before any run.
dustagg_cli_error(erode_dry_run_cut_to_nothing "target 'speck' (seed 1) keeps" erode ${sweeps}/cut_to_nothing.toml --dry-run)
dustagg_cli_error(erode_cut_to_nothing "within its cut_sphere_um = 0.3" erode ${sweeps}/cut_to_nothing.toml --output ${out}/erode_cut_to_nothing)
