# problems/mesh: mesh I/O (gmsh MSH, TetGen, OBJ/OFF readers; MSH, OBJ, VTU/PVD writers) and the
# geometric queries the problems share (border slabs, facet measures).
add_library(dd_opt_mesh STATIC
  src/boundary.cpp
  src/geometry.cpp
  src/io_util.cpp
  src/mesh_error.cpp
  src/msh_read.cpp
  src/msh_types.cpp
  src/msh_write.cpp
  src/obj.cpp
  src/tetgen.cpp
  src/validate.cpp
  src/volume.cpp
  src/vtu.cpp)
add_library(dd_opt::mesh ALIAS dd_opt_mesh)
set_target_properties(dd_opt_mesh PROPERTIES EXPORT_NAME mesh)  # installed as dd_opt::mesh (cmake/dd_optInstall.cmake)
target_include_directories(dd_opt_mesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dd_opt_mesh PUBLIC dd_opt::core)
target_compile_features(dd_opt_mesh PUBLIC cxx_std_20)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(dd_opt_mesh PRIVATE -Wall -Wextra)
endif()
