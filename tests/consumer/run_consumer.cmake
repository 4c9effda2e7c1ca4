# cmake -P driver of the ctest test "install:consumer" (registered in CMakeLists.txt beside this):
#   1. `cmake --install` the dd_opt build tree into a staging prefix inside the build tree, check
#      that every installed file is under it and that the package files are there, and move the
#      prefix elsewhere (the package must be relocatable);
#   2. configure project/ (an outside project: find_package(dd_opt CONFIG REQUIRED)) in a fresh
#      build folder with -DCMAKE_PREFIX_PATH=<prefix>, with the same compiler, flags and
#      generator as the build under test, and check that it found dd_opt in that prefix;
#   3. build it; 4. run it.
# Inputs (-D): DD_OPT_BUILD_DIR, CONSUMER_SOURCE_DIR, WORK_DIR, GENERATOR, MAKE_PROGRAM,
#              CXX_COMPILER, BUILD_TYPE, CXX_FLAGS, CXX_FLAGS_CONFIG, EXE_LINKER_FLAGS.
cmake_minimum_required(VERSION 3.22)

foreach(var DD_OPT_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run step)
  message(STATUS "[consumer] ${step}: ${ARGN}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "[consumer] ${step} failed (${rc})")
  endif()
endfunction()

set(staged "${WORK_DIR}/staged")
set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# ---- 1. install ---------------------------------------------------------------------------------
set(config_args)
if(BUILD_TYPE)
  set(config_args --config "${BUILD_TYPE}")
endif()
run(install "${CMAKE_COMMAND}" --install "${DD_OPT_BUILD_DIR}" --prefix "${staged}" ${config_args})

file(STRINGS "${DD_OPT_BUILD_DIR}/install_manifest.txt" installed)
foreach(f IN LISTS installed)
  string(FIND "${f}" "${staged}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "[consumer] installed outside the prefix (absolute DESTINATION?): ${f}")
  endif()
endforeach()

file(GLOB_RECURSE config_files "${staged}/*/dd_optConfig.cmake")
list(LENGTH config_files n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "[consumer] expected one dd_optConfig.cmake under ${staged}, found: ${config_files}")
endif()
get_filename_component(config_dir "${config_files}" DIRECTORY)
foreach(f dd_optConfigVersion.cmake dd_optTargets.cmake FindCHOLMOD.cmake FindMETIS.cmake)
  if(NOT EXISTS "${config_dir}/${f}")
    message(FATAL_ERROR "[consumer] ${f} is not installed beside ${config_files}")
  endif()
endforeach()
foreach(h assembly/element_objective.hpp energy/nodal_quadratic.hpp core/types.hpp)
  if(NOT EXISTS "${staged}/include/dd_opt/${h}")
    message(FATAL_ERROR "[consumer] header dd_opt/${h} is not installed under ${staged}/include")
  endif()
endforeach()
file(RENAME "${staged}" "${prefix}")   # relocatable: nothing may refer to the staging path

# ---- 2. configure the outside project -----------------------------------------------------------
set(configure_args
  -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}")
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(BUILD_TYPE)
  string(TOUPPER "${BUILD_TYPE}" bt)
  list(APPEND configure_args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_CXX_FLAGS_${bt}=${CXX_FLAGS_CONFIG}")
endif()
run(configure "${CMAKE_COMMAND}" ${configure_args})

file(STRINGS "${build}/CMakeCache.txt" found REGEX "^dd_opt_DIR:")
string(REGEX REPLACE "^dd_opt_DIR:[A-Z]+=" "" found "${found}")
string(FIND "${found}" "${prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "[consumer] dd_opt was found in '${found}', not in the installed prefix ${prefix}")
endif()

# ---- 3. build, 4. run ---------------------------------------------------------------------------
run(build "${CMAKE_COMMAND}" --build "${build}" ${config_args})
find_program(exe dd_opt_consumer PATHS "${build}" "${build}/${BUILD_TYPE}" NO_DEFAULT_PATH REQUIRED)
run(run "${exe}")
