# End-to-end checks of the dd_opt tool: a short demo run with every documented output, a resume,
# clear errors for bad input, and a small bench with its table, JSON and plots.
add_test(NAME cli:simulate_outputs_and_errors
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT=$<TARGET_FILE:dd_opt_cli>"
    "-DSCENE=${PROJECT_SOURCE_DIR}/scenes/demo_bunny5K_tss.json"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake")
set_tests_properties(cli:simulate_outputs_and_errors PROPERTIES TIMEOUT 900 LABELS no-asan)

add_test(NAME cli:uv_outputs_and_errors
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT=$<TARGET_FILE:dd_opt_cli>"
    "-DMESH=${PROJECT_SOURCE_DIR}/data/cat_f1500.obj"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work_uv"
    "-DHAVE_RENDER=$<TARGET_EXISTS:dd_opt_render>"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/check_uv_cli.cmake")
set_tests_properties(cli:uv_outputs_and_errors PROPERTIES TIMEOUT 300)
