# cmake -P driver of the ctest test "install:consumer" (registered in CMakeLists.txt beside this):
#   1. `cmake --install` the dd_opt build tree into a staging prefix inside the build tree, check
#      that every installed file is under it and that the package files are there, and move the
#      prefix elsewhere (the package must be relocatable);
#   2. configure project/ (an outside project: find_package(dd_opt CONFIG REQUIRED)) in a fresh
#      build folder with -DCMAKE_PREFIX_PATH=<prefix>, with the same compiler, flags and
#      generator as the build under test, and check that it found dd_opt in that prefix;
#   3. build it; 4. run its programs (with WITH_COMPONENTS: also the ones that use the problem
#      components mesh, elastodynamics and uv);
#   5. configure unknown_component/ (COMPONENTS uv nonsense), which must fail naming "nonsense";
#   6. with PYTHON_EXECUTABLE and PYTHON_INSTALL_DIR (the Python module was built): import the
#      installed dd_opt package from the moved prefix, alone on its path, and parameterize the cat.
# Step 1 also checks that no header of dd_opt::core (core/ diff/ energy/ objective/ assembly/
# line_search/ stopping/ parallel/), of linear/, of solvers/ (but summary_json.hpp, dd_opt::json's)
# or decomposition/partitioner.hpp includes a METIS, CHOLMOD, nlohmann/json or <dlfcn.h> header:
# those stay in the compiled libraries.
# Inputs (-D): DD_OPT_BUILD_DIR, CONSUMER_SOURCE_DIR, UNKNOWN_COMPONENT_SOURCE_DIR, WORK_DIR,
#              GENERATOR, MAKE_PROGRAM, CXX_COMPILER, BUILD_TYPE, CXX_FLAGS, CXX_FLAGS_CONFIG,
#              EXE_LINKER_FLAGS, WITH_COMPONENTS (ON when the problem libraries were built),
#              DATA_DIR (the repository's data/: the uv program parameterizes cat_f1500.obj),
#              PYTHON_EXECUTABLE, PYTHON_INSTALL_DIR (optional, step 6).
cmake_minimum_required(VERSION 3.22)

foreach(var DD_OPT_BUILD_DIR CONSUMER_SOURCE_DIR UNKNOWN_COMPONENT_SOURCE_DIR WORK_DIR DATA_DIR GENERATOR CXX_COMPILER)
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
set(package_files dd_optConfigVersion.cmake dd_optTargets.cmake FindCHOLMOD.cmake FindMETIS.cmake)
set(headers assembly/element_objective.hpp energy/nodal_quadratic.hpp core/types.hpp
  linear/sparse_cholesky.hpp linear/blas_threads.hpp decomposition/partitioner.hpp solvers/summary.hpp
  solvers/summary_json.hpp core/option_record.hpp)
set(libraries dd_opt_linear dd_opt_decomposition dd_opt_json)
set(components mesh isotropic elastodynamics render deform uv)
if(WITH_COMPONENTS)
  foreach(c IN LISTS components)
    list(APPEND package_files dd_opt_${c}Targets.cmake)
  endforeach()
  list(APPEND headers mesh/mesh.hpp mesh/tetgen.hpp isotropic/simplex_energy.hpp elastodynamics/simulation.hpp
    elastodynamics/scene.hpp render/image.hpp deform/deform.hpp uv/parameterize.hpp)
  list(APPEND libraries dd_opt_mesh dd_opt_elastodynamics dd_opt_render dd_opt_deform dd_opt_uv)
endif()
foreach(f IN LISTS package_files)
  if(NOT EXISTS "${config_dir}/${f}")
    message(FATAL_ERROR "[consumer] ${f} is not installed beside ${config_files}")
  endif()
endforeach()
foreach(h IN LISTS headers)
  if(NOT EXISTS "${staged}/include/dd_opt/${h}")
    message(FATAL_ERROR "[consumer] header dd_opt/${h} is not installed under ${staged}/include")
  endif()
endforeach()
foreach(lib IN LISTS libraries)
  file(GLOB_RECURSE found_lib "${staged}/*/lib${lib}.a" "${staged}/*/${lib}.lib")
  if(NOT found_lib)
    message(FATAL_ERROR "[consumer] library ${lib} is not installed under ${staged}")
  endif()
endforeach()
# The third-party headers that only the compiled libraries may see.
set(core_headers "${staged}/include/dd_opt/decomposition/partitioner.hpp")
foreach(d core diff energy objective assembly line_search stopping parallel linear solvers)
  file(GLOB_RECURSE in_dir "${staged}/include/dd_opt/${d}/*.hpp")
  list(APPEND core_headers ${in_dir})
endforeach()
list(REMOVE_ITEM core_headers "${staged}/include/dd_opt/solvers/summary_json.hpp")
foreach(h IN LISTS core_headers)
  file(STRINGS "${h}" bad REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](metis\\.h|cholmod[^>\"]*|Eigen/CholmodSupport|nlohmann/json(_fwd)?\\.hpp|dlfcn\\.h)[>\"]")
  if(bad)
    message(FATAL_ERROR "[consumer] ${h} includes a header of a private dependency: ${bad}")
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
if(WITH_COMPONENTS)
  list(APPEND configure_args -DDD_OPT_CONSUMER_COMPONENTS=ON)
else()
  list(APPEND configure_args -DDD_OPT_CONSUMER_COMPONENTS=OFF)
endif()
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
set(programs dd_opt_consumer)
if(WITH_COMPONENTS)
  list(APPEND programs dd_opt_consumer_elastodynamics dd_opt_consumer_uv)
endif()
set(args_dd_opt_consumer_uv "${DATA_DIR}/cat_f1500.obj")
foreach(program IN LISTS programs)
  find_program(exe_${program} ${program} PATHS "${build}" "${build}/${BUILD_TYPE}" NO_DEFAULT_PATH REQUIRED)
  run(run "${exe_${program}}" ${args_${program}})
endforeach()

# ---- 5. an unknown component must fail find_package, naming it -------------------------------
message(STATUS "[consumer] unknown component: configuring ${UNKNOWN_COMPONENT_SOURCE_DIR} (must fail)")
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${UNKNOWN_COMPONENT_SOURCE_DIR}" -B "${WORK_DIR}/unknown" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "[consumer] find_package(dd_opt COMPONENTS uv nonsense) succeeded; it must fail")
endif()
string(FIND "${out}${err}" "unknown dd_opt component 'nonsense'" at)
if(at EQUAL -1)
  message(FATAL_ERROR "[consumer] find_package(dd_opt COMPONENTS uv nonsense) failed without naming the component:\n${out}${err}")
endif()
message(STATUS "[consumer] unknown component: failed as expected")

# ---- 6. the installed Python package -----------------------------------------------------------
if(PYTHON_EXECUTABLE AND PYTHON_INSTALL_DIR)
  set(package "${prefix}/${PYTHON_INSTALL_DIR}/dd_opt")
  foreach(f __init__.py __init__.pyi py.typed)
    if(NOT EXISTS "${package}/${f}")
      message(FATAL_ERROR "[consumer] the Python package's ${f} is not installed under ${package}")
    endif()
  endforeach()
  execute_process(COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${prefix}/${PYTHON_INSTALL_DIR}" PYTHONNOUSERSITE=1
      "${PYTHON_EXECUTABLE}" -c
      "import dd_opt; assert dd_opt.__file__.startswith('${package}'), dd_opt.__file__; print(dd_opt.uv(*dd_opt.read_mesh('${DATA_DIR}/cat_f1500.obj'))[1]['energy_normalized'])"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^[4-9]\\.[0-9]+")
    message(FATAL_ERROR "[consumer] the installed Python package failed (${rc}):\n${out}${err}")
  endif()
  message(STATUS "[consumer] installed Python package: energy_normalized ${out}")
endif()
