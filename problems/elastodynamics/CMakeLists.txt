# problems/elastodynamics: scenes, the original DOT scripts' importer, animation scripts, the
# time stepper, ADMM-PD/DD and the simulate driver. One static library.
dd_opt_add_library(elastodynamics
  SOURCES
    src/scene.cpp
    src/grid_mesh.cpp
    src/masses.cpp
    src/warm_start.cpp
    src/dot_script.cpp
    src/animation.cpp
    src/checkpoint.cpp
    src/simulate.cpp
  SEPARATE_SOURCES
    src/simulation.cpp
    src/time_step_registry.cpp
    src/admm_pd.cpp
    src/admm_dd.cpp
  LINK dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh nlohmann_json::nlohmann_json)
