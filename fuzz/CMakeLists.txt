# libFuzzer targets of the input readers (preset `fuzz`; `make fuzz`, `make fuzz-long`; fuzz/README.md).
# The whole project is compiled with -fsanitize=fuzzer-no-link,address,undefined by the preset; the
# fuzz executables add -fsanitize=fuzzer (libFuzzer's main). Only the reader sources are built:
# dd_opt_mesh whole, and from elastodynamics / deform just the translation units their readers need.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DD_OPT_BUILD_FUZZERS needs clang (libFuzzer); use the `fuzz` preset")
endif()

if(NOT TARGET dd_opt_mesh)
  add_subdirectory(${PROJECT_SOURCE_DIR}/problems/mesh ${CMAKE_CURRENT_BINARY_DIR}/mesh)
endif()

# The generic library but its compiled solvers (dd_opt::solvers): no reader runs a method.
set(_readers_core dd_opt::core dd_opt::linear dd_opt::decomposition dd_opt::json)

set(_elasto ${PROJECT_SOURCE_DIR}/problems/elastodynamics)
add_library(dd_opt_fuzz_elastodynamics_io STATIC
  ${_elasto}/src/scene.cpp
  ${_elasto}/src/dot_script.cpp
  ${_elasto}/src/animation.cpp
  ${_elasto}/src/checkpoint.cpp
  ${_elasto}/src/warm_start.cpp)
target_include_directories(dd_opt_fuzz_elastodynamics_io PUBLIC ${_elasto}/include ${_elasto}/src)
target_link_libraries(dd_opt_fuzz_elastodynamics_io PUBLIC ${_readers_core} dd_opt_isotropic_headers dd_opt_mesh)

set(_deform ${PROJECT_SOURCE_DIR}/problems/deform)
add_library(dd_opt_fuzz_deform_io STATIC ${_deform}/src/handles.cpp)
target_include_directories(dd_opt_fuzz_deform_io PUBLIC ${_deform}/include)
target_link_libraries(dd_opt_fuzz_deform_io PUBLIC ${_readers_core} dd_opt_isotropic_headers dd_opt_mesh)

add_library(dd_opt_isotropic_headers INTERFACE)
target_include_directories(dd_opt_isotropic_headers INTERFACE ${PROJECT_SOURCE_DIR}/problems/isotropic/include)

set(DD_OPT_FUZZERS)
function(dd_opt_add_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cpp)
  target_link_libraries(${name}_fuzzer PRIVATE ${ARGN})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set(DD_OPT_FUZZERS ${DD_OPT_FUZZERS} ${name}_fuzzer PARENT_SCOPE)
endfunction()

dd_opt_add_fuzzer(msh dd_opt_mesh)
dd_opt_add_fuzzer(tetgen dd_opt_mesh)
dd_opt_add_fuzzer(obj dd_opt_mesh)
dd_opt_add_fuzzer(off dd_opt_mesh)
dd_opt_add_fuzzer(scene_json dd_opt_fuzz_elastodynamics_io)
dd_opt_add_fuzzer(dot_script dd_opt_fuzz_elastodynamics_io)
dd_opt_add_fuzzer(checkpoint dd_opt_fuzz_elastodynamics_io)
dd_opt_add_fuzzer(handles dd_opt_fuzz_deform_io)
dd_opt_add_fuzzer(slab_rule dd_opt_fuzz_deform_io)

add_custom_target(dd_opt_fuzzers DEPENDS ${DD_OPT_FUZZERS})
