# cmake -DDD_OPT=... -DMESH=... -DWORK=... -P check_deform_bad_handles.cmake
# `dd_opt deform` with a handle file that lists a vertex twice exits with a non-zero status and
# names the file, the line and the earlier line.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

include("${CMAKE_CURRENT_LIST_DIR}/cli_checks.cmake")

file(WRITE "${WORK}/bad_handles.txt" "# a vertex twice\n1 0 0\n1 2 2\n")
run(FALSE "${DD_OPT}" deform "${MESH}" --handles "${WORK}/bad_handles.txt" -o "${WORK}/out" --quiet)
expect_output("bad_handles.txt:3: vertex 1 is listed twice (first on line 2)" "the duplicate vertex is not named with its lines")
message(STATUS "dd_opt deform bad-handle check passed")
