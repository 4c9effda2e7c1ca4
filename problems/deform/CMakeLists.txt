# problems/deform: 2D (planar triangles) and 3D (tets) static deformation with handles —
# handle files and slab rules, injective increments, distortion energies, any registry method.
dd_opt_add_library(deform
  SOURCES src/handles.cpp src/deform.cpp
  SEPARATE_SOURCES src/deform2d.cpp src/deform3d.cpp
  LINK dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh nlohmann_json::nlohmann_json)
