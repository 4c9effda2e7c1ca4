# dd_opt_add_library(<name> [HEADER_ONLY] [SOURCES <file>...] [SEPARATE_SOURCES <file>...]
#                    [LINK <target>...] [PRIVATE_LINK <target>...])
#
# One library of dd_opt: the target dd_opt_<name>, static (INTERFACE with HEADER_ONLY), with the
# alias dd_opt::<name> and the same name once installed (EXPORT_NAME; cmake/dd_optInstall.cmake
# installs it). LINK is its public (for HEADER_ONLY: interface) link line, PRIVATE_LINK what
# only its sources need. A folder with an include/ beside its CMakeLists.txt (the problems)
# publishes it as the target's include directory, in the build tree and once installed. C++20;
# its own sources compile with -Wall -Wextra.
#
# SOURCES compile as one translation unit (a unity build: the headers they share are parsed once).
# SEPARATE_SOURCES compile each on its own, in parallel: the units that instantiate the solvers for
# a problem's objectives, a minute or more each, which share little with the rest.
function(dd_opt_add_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "HEADER_ONLY" "" "SOURCES;SEPARATE_SOURCES;LINK;PRIVATE_LINK")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "dd_opt_add_library(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  set(target dd_opt_${name})
  if(arg_HEADER_ONLY)
    if(arg_SOURCES OR arg_SEPARATE_SOURCES OR arg_PRIVATE_LINK)
      message(FATAL_ERROR "dd_opt_add_library(${name}): a HEADER_ONLY library has no SOURCES, SEPARATE_SOURCES or PRIVATE_LINK")
    endif()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  else()
    add_library(${target} STATIC ${arg_SOURCES} ${arg_SEPARATE_SOURCES})
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
    if(DD_OPT_WITH_PYTHON)
      # The Python module, a shared object, links the static libraries.
      set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
    if(arg_SEPARATE_SOURCES)
      set_source_files_properties(${arg_SEPARATE_SOURCES} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
    set(scope PUBLIC)
    target_link_libraries(${target} PRIVATE ${arg_PRIVATE_LINK})
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(${target} PRIVATE -Wall -Wextra)
    endif()
  endif()
  add_library(dd_opt::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_include_directories(${target} ${scope}
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  endif()
  target_compile_features(${target} ${scope} cxx_std_20)
  target_link_libraries(${target} ${scope} ${arg_LINK})
endfunction()
