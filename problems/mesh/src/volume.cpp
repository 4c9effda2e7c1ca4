#include "io_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/obj.hpp>
#include <dd_opt/mesh/tetgen.hpp>

namespace dd_opt::mesh {

SimplexMesh read_volume_mesh(const std::filesystem::path& path, int dim, const ReadOptions& options) {
  const std::string name = path.string();
  if (dim != 2 && dim != 3)
    throw MeshError::in_file(name, "read_volume_mesh called with dim " + std::to_string(dim), "dim 2 or 3");
  const std::string ext = detail::lower_extension(path);
  if (ext == ".msh") return read_msh(path, dim, options);
  if (ext == ".node" || ext == ".ele") {
    SimplexMesh mesh = read_tetgen(path, options);
    if (mesh.dim != dim)
      throw MeshError::in_file(name, "TetGen mesh has dimension " + std::to_string(mesh.dim),
                               "dimension " + std::to_string(dim));
    return mesh;
  }
  if (ext == ".obj") {
    if (dim != 2)
      throw MeshError::in_file(name, "an OBJ file holds a surface, not a tetrahedral mesh",
                               "a .msh or .node/.ele file for dim 3");
    return read_planar_obj(path, options);
  }
  throw MeshError::in_file(name, "unknown volume mesh extension " + detail::quote(ext),
                           ".msh, .node, .ele, or .obj (dim 2)");
}

}  // namespace dd_opt::mesh
