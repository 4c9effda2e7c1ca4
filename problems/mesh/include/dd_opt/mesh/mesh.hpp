#pragma once
/// @file
/// Mesh containers, the validation rules every reader applies, boundary extraction, and
/// `read_volume_mesh`, which picks a reader from the file extension.
///
/// Units: coordinates are stored exactly as they appear in the file; no scaling is applied.

#include <dd_opt/core/types.hpp>
#include <dd_opt/mesh/mesh_error.hpp>

#include <Eigen/Core>

#include <filesystem>
#include <string>

namespace dd_opt::mesh {

/// A simplicial volume mesh: tetrahedra in 3D (`dim == 3`) or triangles in the plane (`dim == 2`).
struct SimplexMesh {
  int dim = 3;
  Eigen::MatrixXd vertices;  ///< n x dim coordinates.
  Eigen::MatrixXi elements;  ///< m x (dim + 1) vertex indices, 0-based.
};

/// A triangle surface in 3D (no orientation requirement).
struct SurfaceMesh {
  Eigen::MatrixXd vertices;  ///< n x 3 coordinates.
  Eigen::MatrixXi faces;     ///< m x 3 vertex indices, 0-based.
};

/// What the readers accept beyond well-formed, positively oriented, non-degenerate elements.
///
/// Every reader rejects, with a MeshError naming the file and the line (or byte offset) of the
/// offending entry: bad or inconsistent counts, truncated data, vertex indices out of range,
/// NaN or infinite coordinates, and elements that repeat a vertex. In addition:
///   - degenerate: an element whose |measure| <= 1e-14 * d^dim, with d the diagonal of the
///     bounding box of all vertices and measure the volume (tets, |det|/6) or area
///     (triangles, |det|/2). Surface faces use the same rule with dim = 2.
///   - inverted: a tet with det[x1-x0, x2-x0, x3-x0] < 0, or a planar triangle with
///     det[x1-x0, x2-x0] < 0 (clockwise). Surfaces have no orientation check.
struct ReadOptions {
  bool allow_inverted = false;    ///< Accept negatively oriented elements (volume meshes only).
  bool allow_degenerate = false;  ///< Accept elements of (near) zero measure.
};

/// Checks `mesh` by the rules of ReadOptions (sizes, index range, finite coordinates, repeated
/// vertices, degenerate and inverted elements). Throws MeshError whose path is `name` and whose
/// message names the 0-based element index; readers use the same checks but report file lines.
void validate(const SimplexMesh& mesh, const ReadOptions& options = {},
              const std::string& name = "<mesh>");
/// Same for a surface (finite coordinates, index range, repeated vertices, degenerate faces).
void validate(const SurfaceMesh& mesh, const ReadOptions& options = {},
              const std::string& name = "<surface>");

/// Signed volume det[x1-x0, x2-x0, x3-x0] / 6 of tet `e` of a 3D mesh, or signed area
/// det[x1-x0, x2-x0] / 2 of triangle `e` of a 2D mesh.
double signed_measure(const SimplexMesh& mesh, Index e);

/// Faces used by exactly one tet of `tets` (m x 4, 0-based), as a k x 3 matrix.
/// For a positively oriented tet (a, b, c, d) the faces are (b, c, d), (a, d, c), (a, b, d) and
/// (a, c, b): their right-hand normals point out of the tet, so on a positively oriented mesh
/// the result is the outward-oriented boundary. Faces shared by two or more tets are interior
/// (or non-manifold) and left out. Order: by tet index, then by the local face order above, so
/// the result is deterministic. Vertex indices are not renumbered.
Eigen::MatrixXi boundary_faces(const Eigen::MatrixXi& tets);

/// Reads a volume mesh of dimension `dim` (2 or 3), choosing the reader from the extension
/// (case-insensitive): `.msh` -> read_msh, `.node` / `.ele` -> read_tetgen (the file's own
/// dimension must equal `dim`), `.obj` -> read_planar_obj (dim 2 only). Any other extension,
/// or `.obj` with dim 3, is a MeshError.
SimplexMesh read_volume_mesh(const std::filesystem::path& path, int dim,
                             const ReadOptions& options = {});

}  // namespace dd_opt::mesh
