# Helpers of the CLI checks (cmake -P scripts), included by check_cli.cmake and check_uv_cli.cmake.

# run(EXPECT_SUCCESS COMMAND...): runs the command; fails the check if it did not succeed (TRUE)
# or did not fail (FALSE). Sets `rc` and `out` (stdout and stderr) in the caller.
function(run expect_success)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(rc "${rc}" PARENT_SCOPE)
  set(out "${out}${err}" PARENT_SCOPE)
  if(expect_success AND NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}${err}")
  endif()
  if(NOT expect_success AND rc EQUAL 0)
    message(FATAL_ERROR "command should have failed: ${ARGN}\n${out}${err}")
  endif()
endfunction()

# expect_output(TEXT WHAT): the last run's output contains TEXT literally, else the check fails
# with "WHAT: <output>".
function(expect_output text what)
  string(FIND "${out}" "${text}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "${what}: ${out}")
  endif()
endfunction()

# expect_files(DIR FILE...): every FILE exists below DIR.
function(expect_files dir)
  foreach(f ${ARGN})
    if(NOT EXISTS "${dir}/${f}")
      message(FATAL_ERROR "missing output ${dir}/${f}")
    endif()
  endforeach()
endfunction()
