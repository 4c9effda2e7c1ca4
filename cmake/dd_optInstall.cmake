# Installs the headers, the exported target dd_opt::dd_opt and a relocatable package config.
include(CMakePackageConfigHelpers)
install(DIRECTORY include/dd_opt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS dd_opt EXPORT dd_optTargets)
install(EXPORT dd_optTargets NAMESPACE dd_opt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dd_opt)
configure_package_config_file(cmake/dd_optConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dd_optConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dd_opt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dd_optConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/dd_optConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/dd_optConfigVersion.cmake
  cmake/FindCHOLMOD.cmake cmake/FindMETIS.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dd_opt)
