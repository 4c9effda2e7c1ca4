# Installs the headers and libraries and a relocatable package config (find_package(dd_opt)).
#   dd_optTargets.cmake:           dd_opt::core, dd_opt::linear, dd_opt::decomposition, dd_opt::solvers,
#                                  dd_opt::json, dd_opt::dd_opt
#   dd_opt_<problem>Targets.cmake: dd_opt::<problem> for each problem library built here, one export
#                                  set each, loaded by the config only when asked for as a component.
# Included at the end of the top-level CMakeLists.txt, once every target exists.
include(CMakePackageConfigHelpers)
set(DD_OPT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/dd_opt)

install(DIRECTORY include/dd_opt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS dd_opt_core dd_opt_linear dd_opt_decomposition dd_opt_solvers dd_opt_json dd_opt EXPORT dd_optTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT dd_optTargets NAMESPACE dd_opt:: DESTINATION ${DD_OPT_INSTALL_CMAKEDIR})

# The problems, as components. The order matters for nothing here; the config loads a
# component's dependencies first (its _dd_opt_component_deps_* lists must match the libraries'
# target_link_libraries in problems/*/CMakeLists.txt).
foreach(problem mesh isotropic elastodynamics render deform uv)
  if(TARGET dd_opt_${problem})
    install(TARGETS dd_opt_${problem} EXPORT dd_opt_${problem}Targets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY problems/${problem}/include/dd_opt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT dd_opt_${problem}Targets NAMESPACE dd_opt:: DESTINATION ${DD_OPT_INSTALL_CMAKEDIR})
  endif()
endforeach()

configure_package_config_file(cmake/dd_optConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dd_optConfig.cmake
  INSTALL_DESTINATION ${DD_OPT_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dd_optConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/dd_optConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/dd_optConfigVersion.cmake
  cmake/FindCHOLMOD.cmake cmake/FindMETIS.cmake
  DESTINATION ${DD_OPT_INSTALL_CMAKEDIR})
