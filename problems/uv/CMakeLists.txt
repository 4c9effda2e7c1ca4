# problems/uv: UV parameterization of disk-topology surfaces (topology checks, rest frames,
# harmonic initial maps, distortion minimization with the registry's methods). One static library.
add_library(dd_opt_uv STATIC
  src/disk.cpp
  src/initial_map.cpp
  src/parameterize.cpp
)
add_library(dd_opt::uv ALIAS dd_opt_uv)
set_target_properties(dd_opt_uv PROPERTIES EXPORT_NAME uv)  # installed as dd_opt::uv (cmake/dd_optInstall.cmake)
target_include_directories(dd_opt_uv PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dd_opt_uv PUBLIC cxx_std_20)
target_link_libraries(dd_opt_uv PUBLIC dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(dd_opt_uv PRIVATE -Wall -Wextra)
endif()
