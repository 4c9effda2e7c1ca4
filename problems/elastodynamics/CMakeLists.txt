# problems/elastodynamics: scenes, the original DOT scripts' importer, animation scripts
# (and, later, the time stepper). One static library.
add_library(dd_opt_elastodynamics STATIC
  src/scene.cpp
  src/grid_mesh.cpp
  src/masses.cpp
  src/warm_start.cpp
  src/dot_script.cpp
  src/animation.cpp
  src/simulation.cpp
  src/checkpoint.cpp
  src/admm_pd.cpp
  src/admm_dd.cpp
  src/simulate.cpp
)
add_library(dd_opt::elastodynamics ALIAS dd_opt_elastodynamics)
set_target_properties(dd_opt_elastodynamics PROPERTIES EXPORT_NAME elastodynamics)  # installed as dd_opt::elastodynamics (cmake/dd_optInstall.cmake)
target_include_directories(dd_opt_elastodynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dd_opt_elastodynamics PUBLIC cxx_std_20)
target_link_libraries(dd_opt_elastodynamics PUBLIC dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh nlohmann_json::nlohmann_json)
