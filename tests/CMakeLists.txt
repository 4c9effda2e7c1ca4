find_package(doctest REQUIRED)
include(doctest)

# DD_OPT_PROJECT_DATA_DIR and DD_OPT_SHARED_DATA_DIR: the top-level CMakeLists.txt.
add_library(dd_opt_test_main STATIC test_main.cpp)
target_link_libraries(dd_opt_test_main PUBLIC doctest::doctest dd_opt::dd_opt)
target_compile_definitions(dd_opt_test_main PUBLIC
  DD_OPT_PROJECT_DATA_DIR="${DD_OPT_PROJECT_DATA_DIR}"
  DD_OPT_SHARED_DATA_DIR="${DD_OPT_SHARED_DATA_DIR}")

# The sanitizer preset skips every test labelled `no-asan`; with this option it does not build
# their executables either (compile time is most of that preset's cost).
option(DD_OPT_SKIP_NO_ASAN_TESTS "Do not build the test executables whose tests are labelled no-asan" OFF)

# dd_opt_add_test(NAME [NO_ASAN] SOURCES a.cpp b.cpp LIBS lib...): one doctest executable, each
# TEST_CASE a ctest test. NO_ASAN labels the tests `no-asan`: too slow under the sanitizers, they
# run in the release preset only (CMakePresets.json). Callers that set more properties on the
# target check `if(TARGET NAME)`: with DD_OPT_SKIP_NO_ASAN_TESTS a NO_ASAN target is not made.
function(dd_opt_add_test name)
  cmake_parse_arguments(T "NO_ASAN" "" "SOURCES;LIBS" ${ARGN})
  if(T_NO_ASAN AND DD_OPT_SKIP_NO_ASAN_TESTS)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE dd_opt_test_main ${T_LIBS})
  # One translation unit per test executable: its sources check the same solvers, energies and
  # readers, and compiled together they instantiate each template (and parse each header) once,
  # not once per source (test_core: 106 s against 217 s for its five sources apart).
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
  set(properties TIMEOUT 900)
  if(T_NO_ASAN)
    list(APPEND properties LABELS no-asan)
  endif()
  doctest_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES ${properties})
endfunction()

add_subdirectory(core)
if(DD_OPT_BUILD_APPS)
  add_subdirectory(mesh)
  add_subdirectory(isotropic)
  add_subdirectory(elastodynamics)
  add_subdirectory(render)
  add_subdirectory(deform)
  add_subdirectory(cli)
  add_subdirectory(uv)
endif()
add_subdirectory(consumer)
add_subdirectory(structure)
if(DD_OPT_WITH_CERES_TESTS AND DD_OPT_BUILD_APPS)  # the Ceres checks use problems/ libraries
  add_subdirectory(ceres)
endif()
