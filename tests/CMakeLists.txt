find_package(doctest REQUIRED)
include(doctest)

# Directory with the small meshes shipped in the repository (data/).
set(DD_OPT_PROJECT_DATA_DIR "${PROJECT_SOURCE_DIR}/data")
# The larger shared data set (the team's ../shared/data); tests that need it read it from here.
set(DD_OPT_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Directory of the shared meshes and DOT scenes")

add_library(dd_opt_test_main STATIC test_main.cpp)
target_link_libraries(dd_opt_test_main PUBLIC doctest::doctest dd_opt::dd_opt)
target_compile_definitions(dd_opt_test_main PUBLIC
  DD_OPT_PROJECT_DATA_DIR="${DD_OPT_PROJECT_DATA_DIR}"
  DD_OPT_SHARED_DATA_DIR="${DD_OPT_SHARED_DATA_DIR}")

# dd_opt_add_test(NAME [NO_ASAN] SOURCES a.cpp b.cpp LIBS lib...): one doctest executable, each
# TEST_CASE a ctest test. NO_ASAN labels the tests `no-asan`: too slow under the sanitizers, they
# run in the release preset only (CMakePresets.json).
function(dd_opt_add_test name)
  cmake_parse_arguments(T "NO_ASAN" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE dd_opt_test_main ${T_LIBS})
  set(labels "")
  if(T_NO_ASAN)
    set(labels no-asan)
  endif()
  doctest_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 900 LABELS "${labels}")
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
if(DD_OPT_WITH_CERES_TESTS AND DD_OPT_BUILD_APPS)  # the Ceres checks use problems/ libraries
  add_subdirectory(ceres)
endif()
