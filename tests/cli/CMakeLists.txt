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
# Valid numbers whose derived quantities overflow or underflow (tests/elastodynamics/
# test_bad_numbers.cpp, tests/mesh/test_bad_numbers.cpp, tests/deform/test_deform.cpp): each is
# an error naming the key, or the file, line and element, with exit status 1; never "converged".
# A density of 1e308 and a size of 1e100 used to end every frame line_search_failed (exit 2).
set(_bad_numbers "${CMAKE_CURRENT_BINARY_DIR}/bad_numbers")
set(_bad_numbers_run "\"$0\" \"$@\"; echo \"exit status $?\"")
file(WRITE "${_bad_numbers}/density_1e308.json"
  "{\"mesh\": {\"grid\": {\"resolution\": 20}}, \"material\": {\"density\": 1e308}, \"time\": {\"frames\": 2},\n"
  " \"script\": {\"name\": \"bend\"}, \"output\": {\"obj\": false, \"vtu\": false}}\n")
file(WRITE "${_bad_numbers}/size_1e100.json"
  "{\"mesh\": {\"grid\": {\"resolution\": 20}}, \"size\": 1e100, \"time\": {\"frames\": 2},\n"
  " \"script\": {\"name\": \"bend\"}, \"output\": {\"obj\": false, \"vtu\": false}}\n")
# A tet mesh of size 1e-105 (volumes 1.7e-316, subnormal) and a planar square of size 1e-155
# (areas 5e-311): they used to be read (deform then met infinite energies, exit 2) or called
# degenerate against a tolerance that had underflowed to 0.
file(WRITE "${_bad_numbers}/tiny_tets.msh"
  "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n5\n1 0 0 0\n2 1e-105 0 0\n3 0 1e-105 0\n4 0 0 1e-105\n"
  "5 1e-105 1e-105 1e-105\n$EndNodes\n$Elements\n2\n1 4 0 1 2 3 4\n2 4 0 2 5 3 4\n$EndElements\n")
file(WRITE "${_bad_numbers}/tiny_tets.json"
  "{\"mesh\": {\"path\": \"tiny_tets.msh\"}, \"time\": {\"frames\": 2}, \"solver\": {\"method\": \"pn\"},\n"
  " \"output\": {\"obj\": false, \"vtu\": false}}\n")
file(WRITE "${_bad_numbers}/tiny_square.obj" "v 0 0 0\nv 1e-155 0 0\nv 0 1e-155 0\nv 1e-155 1e-155 0\nf 1 2 3\nf 2 4 3\n")
file(WRITE "${_bad_numbers}/tiny_square.off" "OFF\n4 2 0\n0 0 0\n1e-155 0 0\n0 1e-155 0\n1e-155 1e-155 0\n3 0 1 2\n3 1 3 2\n")
add_test(NAME cli:simulate_density_overflow_message
  COMMAND sh -c "${_bad_numbers_run}" $<TARGET_FILE:dd_opt_cli> simulate "${_bad_numbers}/density_1e308.json"
    --out "${_bad_numbers}/work/density" --quiet --no-pictures)
set_tests_properties(cli:simulate_density_overflow_message PROPERTIES
  PASS_REGULAR_EXPRESSION "density_1e308.json: invalid scene:\n  /material/density = 1e\\+308 with /size = 1 and /time/dt = 0.025: the inertia energy scale density\\*size\\^2\\*\\(size/dt\\)\\^2/2 = inf \\(the kinetic energy of the body moving its own size in one time step\\) overflows\nexit status 1")
add_test(NAME cli:simulate_size_overflow_message
  COMMAND sh -c "${_bad_numbers_run}" $<TARGET_FILE:dd_opt_cli> simulate "${_bad_numbers}/size_1e100.json"
    --out "${_bad_numbers}/work/size" --quiet --no-pictures)
set_tests_properties(cli:simulate_size_overflow_message PROPERTIES
  PASS_REGULAR_EXPRESSION "size_1e100.json: invalid scene:\n  /material/density = 1000 with /size = 1e\\+100 and /time/dt = 0.025: the inertia energy scale density\\*size\\^2\\*\\(size/dt\\)\\^2/2 = inf [^\n]*overflows\nexit status 1")
add_test(NAME cli:simulate_subnormal_volumes_message
  COMMAND sh -c "${_bad_numbers_run}" $<TARGET_FILE:dd_opt_cli> simulate "${_bad_numbers}/tiny_tets.json"
    --out "${_bad_numbers}/work/tiny_tets" --quiet --no-pictures)
set_tests_properties(cli:simulate_subnormal_volumes_message PROPERTIES
  PASS_REGULAR_EXPRESSION "tiny_tets.msh:14: tetrahedron 0 \\(0-based\\) has a volume of 1.66667e-316, below the smallest normal double \\(2.22507e-308\\): its coordinates \\(bbox diagonal 1.73205e-105\\) are too small for double precision[^\n]*\nexit status 1")
add_test(NAME cli:deform_subnormal_areas_message
  COMMAND sh -c "${_bad_numbers_run}" $<TARGET_FILE:dd_opt_cli> deform "${_bad_numbers}/tiny_square.obj"
    --rule "x min 0.1" --rule "x max 0.1 translate 1e-156 0" -o "${_bad_numbers}/work/deform_tiny" --quiet --no-picture)
set_tests_properties(cli:deform_subnormal_areas_message PROPERTIES
  PASS_REGULAR_EXPRESSION "tiny_square.obj:5: triangle 0 \\(0-based\\) has an area of 5e-311, below the smallest normal double[^\n]*\nexit status 1")
add_test(NAME cli:uv_subnormal_areas_message
  COMMAND sh -c "${_bad_numbers_run}" $<TARGET_FILE:dd_opt_cli> uv "${_bad_numbers}/tiny_square.off"
    -o "${_bad_numbers}/work/uv_tiny/out.obj" --quiet)
set_tests_properties(cli:uv_subnormal_areas_message PROPERTIES
  PASS_REGULAR_EXPRESSION "tiny_square.off:7: face 0 \\(0-based\\) has an area of 5e-311, below the smallest normal double[^\n]*\nexit status 1")
# Handle targets 1e200 away that fold no tet: the energy overflows at the start; deform used to
# report "NOT converged" (exit 2) and now stops naming the increment and how far the targets are.
add_test(NAME cli:deform_far_handles_message
  COMMAND sh -c "${_bad_numbers_run}" $<TARGET_FILE:dd_opt_cli> deform box:8,2,2 --rule "x min 0.1"
    --rule "x max 0.1 translate 1e200 0 0" -o "${_bad_numbers}/work/deform_far" --method pn --quiet --no-picture)
set_tests_properties(cli:deform_far_handles_message PROPERTIES
  PASS_REGULAR_EXPRESSION "increment 1 \\(the handles 1 of the way to their targets\\): the pn solve hit a non-finite value \\(the energy at the starting point is not finite \\(inf\\)\\); the handle targets are up to 1e\\+200 from their rest positions[^\n]*\nexit status 1")
# dd_opt bench's memory floor: the bytes of an L-BFGS iteration from a summary, the bandwidth probe.
dd_opt_add_test(test_bench_floor SOURCES test_bench_floor.cpp "${PROJECT_SOURCE_DIR}/apps/dd_opt/bench_floor.cpp"
  "${PROJECT_SOURCE_DIR}/bench/memory_bandwidth.cpp" LIBS nlohmann_json::nlohmann_json Eigen3::Eigen)
if(TARGET test_bench_floor)
  target_include_directories(test_bench_floor PRIVATE "${PROJECT_SOURCE_DIR}/apps/dd_opt" "${PROJECT_SOURCE_DIR}/bench")
endif()
