# problems/deform: 2D (planar triangles) and 3D (tets) static deformation with handles —
# handle files and slab rules, injective increments, distortion energies, any registry method.
add_library(dd_opt_deform STATIC
  src/handles.cpp
  src/deform.cpp
  src/deform2d.cpp
  src/deform3d.cpp
)
add_library(dd_opt::deform ALIAS dd_opt_deform)
set_target_properties(dd_opt_deform PROPERTIES EXPORT_NAME deform)  # installed as dd_opt::deform (cmake/dd_optInstall.cmake)
target_include_directories(dd_opt_deform PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dd_opt_deform PUBLIC cxx_std_20)
target_link_libraries(dd_opt_deform PUBLIC dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh nlohmann_json::nlohmann_json)
