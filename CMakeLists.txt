cmake_minimum_required(VERSION 3.22)
project(dd_opt VERSION 0.1.0 DESCRIPTION "Domain-decomposed quasi-Newton optimization on meshes" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DD_OPT_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(DD_OPT_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(DD_OPT_BUILD_APPS "Build the problems, the dd_opt command-line tool and the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DD_OPT_BUILD_BENCH "Build the benchmarks (needs DD_OPT_BUILD_APPS)" ON)
option(DD_OPT_WITH_CERES_TESTS "Build the Ceres reference checks" ON)
option(DD_OPT_WITH_PYTHON "Build the dd_opt Python module (pybind11; needs DD_OPT_BUILD_APPS)" ${PROJECT_IS_TOP_LEVEL})
option(DD_OPT_BUILD_FUZZERS "Build the libFuzzer targets of the input readers (clang only; see fuzz/)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(dd_optDependencies)
include(dd_optLibrary)

# ---- The generic library -------------------------------------------------------------------
# dd_opt::core (header-only): core/, diff/, energy/, objective/, assembly/, line_search/,
# stopping/, parallel/. Eigen for the types; TBB because assembly and the shared-memory backend
# use TBB's parallel_for and deterministic parallel reductions. Nothing reachable from these
# headers includes METIS, CHOLMOD, nlohmann/json or <dlfcn.h>. The finite-difference checks
# (diff/finite_difference.hpp) call dd_opt::linear's compiled symmetric_eigen.
add_library(dd_opt_core INTERFACE)
add_library(dd_opt::core ALIAS dd_opt_core)
set_target_properties(dd_opt_core PROPERTIES EXPORT_NAME core)
target_include_directories(dd_opt_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dd_opt_core INTERFACE cxx_std_20)
target_link_libraries(dd_opt_core INTERFACE Eigen3::Eigen TBB::tbb)

# dd_opt::linear (linear/, CHOLMOD private), dd_opt::decomposition (partitioners, METIS private)
# and dd_opt::json (JSON forms of summaries, nlohmann_json).
add_subdirectory(src)

# dd_opt::dd_opt: the umbrella, everything of include/dd_opt/. The solvers' headers (solvers/)
# are templates on top of core, linear and decomposition and include no JSON header; the
# registry's generic methods are compiled once in dd_opt::solvers; a summary's JSON form is
# dd_opt::json's.
add_library(dd_opt INTERFACE)
add_library(dd_opt::dd_opt ALIAS dd_opt)
target_link_libraries(dd_opt INTERFACE dd_opt_core dd_opt_linear dd_opt_decomposition dd_opt_solvers dd_opt_json)

if(DD_OPT_BUILD_TESTS)
  enable_testing()
  # The small meshes shipped in the repository (data/), and the larger shared data set (the
  # team's ../shared/data), which the tests that need it (C++ and Python) read from here.
  set(DD_OPT_PROJECT_DATA_DIR "${PROJECT_SOURCE_DIR}/data")
  set(DD_OPT_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Directory of the shared meshes and DOT scenes")
endif()

if(DD_OPT_BUILD_APPS)
  add_subdirectory(problems)
  add_subdirectory(apps)
  if(DD_OPT_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
endif()
# The Python module, before tests/ (whose install test imports it from the install).
if(DD_OPT_BUILD_APPS AND DD_OPT_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(DD_OPT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DD_OPT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DD_OPT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(dd_optInstall)
