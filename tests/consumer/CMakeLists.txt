# ctest "install:consumer": installs this build tree into a prefix inside the build folder and
# builds and runs the outside project in project/ against it (see run_consumer.cmake).
# It uses the same compiler, flags and build type as this build, so it also runs under the
# sanitizer preset.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _dd_opt_bt)
# The problem components are installed (and used by project/) when this build made them.
set(_dd_opt_with_components OFF)
if(TARGET dd_opt_mesh AND TARGET dd_opt_elastodynamics AND TARGET dd_opt_uv AND TARGET dd_opt_render AND
   TARGET dd_opt_deform)
  set(_dd_opt_with_components ON)
endif()
# The Python module is checked from the install too when this build made it.
set(_dd_opt_python_args)
if(TARGET dd_opt_python)
  set(_dd_opt_python_args "-DPYTHON_EXECUTABLE=${Python3_EXECUTABLE}" "-DPYTHON_INSTALL_DIR=${DD_OPT_PYTHON_INSTALL_DIR}")
endif()
add_test(NAME install:consumer
  COMMAND "${CMAKE_COMMAND}"
    "-DDD_OPT_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "-DDATA_DIR=${PROJECT_SOURCE_DIR}/data"
    "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project"
    "-DUNKNOWN_COMPONENT_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/unknown_component"
    "-DWITH_COMPONENTS=${_dd_opt_with_components}"
    "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work"
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${_dd_opt_bt}}"
    "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    ${_dd_opt_python_args}
    -P "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake")
# COST: one of the longest tests (a configure and build of its own), started first so that it
# runs beside the others instead of after them.
set_tests_properties(install:consumer PROPERTIES LABELS install TIMEOUT 600 COST 1000)
unset(_dd_opt_bt)
unset(_dd_opt_with_components)
unset(_dd_opt_python_args)
