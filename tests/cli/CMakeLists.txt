# End-to-end checks of the dd_opt tool: a short demo run with every documented output, a resume,
# clear errors for bad input, and a small bench with its table, JSON and plots.
add_test(NAME cli:simulate_outputs_and_errors
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT=$<TARGET_FILE:dd_opt_cli>"
    "-DSCENE=${PROJECT_SOURCE_DIR}/scenes/demo_bunny5K_tss.json"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake")
set_tests_properties(cli:simulate_outputs_and_errors PROPERTIES TIMEOUT 900 LABELS no-asan)

# dd_opt deform: the gecko runs to the CN target with no flipped triangle (exit status 0), a 3D
# bar twist likewise, and a bad handle file is an error naming its file and line.
add_test(NAME cli:deform_gecko
  COMMAND dd_opt_cli deform "${PROJECT_SOURCE_DIR}/data/gecko.obj"
    --handles "${PROJECT_SOURCE_DIR}/data/gecko_constraints.txt" -o "${CMAKE_CURRENT_BINARY_DIR}/work/deform_gecko"
    --method dot --quiet)
add_test(NAME cli:deform_bar_twist
  COMMAND dd_opt_cli deform box:12,3,3 --script twist --amount 180 -o "${CMAKE_CURRENT_BINARY_DIR}/work/deform_bar"
    --method pn --quiet)
add_test(NAME cli:deform_bad_handles
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT=$<TARGET_FILE:dd_opt_cli>"
    "-DMESH=${PROJECT_SOURCE_DIR}/data/gecko.obj"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work_deform_bad"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/check_deform_bad_handles.cmake")
set_tests_properties(cli:deform_gecko cli:deform_bar_twist PROPERTIES TIMEOUT 300 LABELS no-asan)
add_test(NAME cli:uv_outputs_and_errors
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT=$<TARGET_FILE:dd_opt_cli>"
    "-DMESH=${PROJECT_SOURCE_DIR}/data/cat_f1500.obj"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work_uv"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/check_uv_cli.cmake")
set_tests_properties(cli:uv_outputs_and_errors PROPERTIES TIMEOUT 300)

# The OBJ / VTU files of simulate, deform and uv read back and compared with library runs.
dd_opt_add_test(test_cli_outputs NO_ASAN SOURCES test_cli_outputs.cpp
  LIBS dd_opt_elastodynamics dd_opt_deform dd_opt::uv dd_opt_mesh)
if(TARGET test_cli_outputs)
  target_compile_definitions(test_cli_outputs PRIVATE
    DD_OPT_CLI="$<TARGET_FILE:dd_opt_cli>"
    DD_OPT_CLI_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/work_outputs")
  add_dependencies(test_cli_outputs dd_opt_cli)
endif()
# Runs of `dd_opt simulate` killed with SIGKILL (at random moments, inside its atomic writes) or
# whose writes fail (disk full, read-only folder): nothing half-written, resumes bit-identical.
dd_opt_add_test(test_cli_faults NO_ASAN SOURCES test_cli_faults.cpp)
if(TARGET test_cli_faults)
  target_compile_definitions(test_cli_faults PRIVATE
    DD_OPT_CLI="$<TARGET_FILE:dd_opt_cli>"
    DD_OPT_CLI_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/work_faults")
  add_dependencies(test_cli_faults dd_opt_cli)
endif()
# Non-finite numbers: a scene whose Young's modulus overflows the CN target is refused naming the
# key (exit 1, never "converged"); a valid scene whose energy overflows stops at frame 1 naming it.
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/young_1e300.json"
  "{\"mesh\": {\"grid\": {\"resolution\": 20}}, \"material\": {\"young\": 1e300}, \"time\": {\"frames\": 2},\n"
  " \"script\": {\"name\": \"bend\"}, \"output\": {\"obj\": false, \"vtu\": false}}\n")
add_test(NAME cli:simulate_young_overflow_message
  COMMAND "${CMAKE_COMMAND}" -E env sh -c "\"$0\" simulate \"$1\" --out \"$2\" --quiet --no-pictures; echo \"exit status $?\""
    $<TARGET_FILE:dd_opt_cli> "${CMAKE_CURRENT_BINARY_DIR}/young_1e300.json" "${CMAKE_CURRENT_BINARY_DIR}/work/young")
set_tests_properties(cli:simulate_young_overflow_message PROPERTIES
  PASS_REGULAR_EXPRESSION "young_1e300.json: invalid scene:\n  /material/young = 1e\\+300 with /material/poisson = 0.4: the rest tangent's \\|\\|C\\|\\|_F\\^2 of the characteristic-norm target is inf\nexit status 1")
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/gravity_1e308.json"
  "{\"mesh\": {\"grid\": {\"resolution\": 20}}, \"gravity\": {\"vector\": [0, -1e308, 0]}, \"time\": {\"frames\": 2},\n"
  " \"script\": {\"name\": \"bend\"}, \"solver\": {\"method\": \"pn\"}, \"output\": {\"obj\": false, \"vtu\": false}}\n")
add_test(NAME cli:simulate_energy_overflow_message
  COMMAND "${CMAKE_COMMAND}" -E env sh -c "\"$0\" simulate \"$1\" --out \"$2\" --quiet --no-pictures; echo \"exit status $?\""
    $<TARGET_FILE:dd_opt_cli> "${CMAKE_CURRENT_BINARY_DIR}/gravity_1e308.json" "${CMAKE_CURRENT_BINARY_DIR}/work/gravity")
set_tests_properties(cli:simulate_energy_overflow_message PROPERTIES
  PASS_REGULAR_EXPRESSION "gravity_1e308.json: frame 1 of 2: the pn solve hit a non-finite value \\(the energy at the starting point is not finite \\(inf\\)\\)[^\n]*\nexit status 1")
