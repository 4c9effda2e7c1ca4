# problems/mesh: mesh I/O (gmsh MSH, TetGen, OBJ/OFF readers; MSH, OBJ, VTU/PVD writers) and the
# geometric queries the problems share (border slabs, facet measures).
dd_opt_add_library(mesh
  SOURCES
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
    src/vtu.cpp
  LINK dd_opt::core)
