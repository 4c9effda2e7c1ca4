# problems/uv: UV parameterization of disk-topology surfaces (topology checks, rest frames,
# harmonic initial maps, distortion minimization with the registry's methods). One static library.
dd_opt_add_library(uv
  SOURCES src/disk.cpp src/initial_map.cpp
  SEPARATE_SOURCES src/parameterize.cpp
  LINK dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh)
