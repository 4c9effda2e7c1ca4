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
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bad_handles.txt" "# a vertex twice\n1 0 0\n1 2 2\n")
add_test(NAME cli:deform_bad_handles
  COMMAND dd_opt_cli deform "${PROJECT_SOURCE_DIR}/data/gecko.obj"
    --handles "${CMAKE_CURRENT_BINARY_DIR}/bad_handles.txt" -o "${CMAKE_CURRENT_BINARY_DIR}/work/deform_bad" --quiet)
set_tests_properties(cli:deform_bad_handles PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_handles.txt:3: vertex 1 is listed twice \\(first on line 2\\)")
set_tests_properties(cli:deform_gecko cli:deform_bar_twist PROPERTIES TIMEOUT 300 LABELS no-asan)
add_test(NAME cli:uv_outputs_and_errors
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT=$<TARGET_FILE:dd_opt_cli>"
    "-DMESH=${PROJECT_SOURCE_DIR}/data/cat_f1500.obj"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work_uv"
    "-DHAVE_RENDER=$<TARGET_EXISTS:dd_opt_render>"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/check_uv_cli.cmake")
set_tests_properties(cli:uv_outputs_and_errors PROPERTIES TIMEOUT 300)
