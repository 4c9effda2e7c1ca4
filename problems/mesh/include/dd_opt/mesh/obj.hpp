#pragma once
/// @file
/// Wavefront OBJ and OFF triangle surfaces, planar OBJ triangle meshes, and OBJ writers.

#include <dd_opt/mesh/mesh.hpp>

#include <Eigen/Core>

#include <filesystem>

namespace dd_opt::mesh {

/// Reads the vertices (`v x y z`, an optional w or colour values after them are ignored) and
/// triangles of an OBJ file. Faces may be written `a`, `a/b`, `a/b/c` or `a//c`; indices are
/// 1-based, or negative for relative ones (-1 = the last vertex defined so far). Only the
/// vertex index is used. A face with more or fewer than 3 vertices is an error naming its
/// line. `vt`, `vn`, `vp`, `g`, `o`, `s`, `l`, `p`, `usemtl`, `mtllib` and `#` comments are
/// ignored; any other statement is an error. Degenerate faces are errors (see ReadOptions).
SurfaceMesh read_obj_surface(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads an OFF file: `OFF` header line (the counts may follow on the same line), a counts line
/// `<#vertices> <#faces> <#edges>`, vertex lines `x y z`, face lines `3 a b c [colour...]`
/// (0-based). `#` starts a comment anywhere; blank lines are skipped. Non-triangle faces are
/// errors naming the line.
SurfaceMesh read_off_surface(const std::filesystem::path& path, const ReadOptions& options = {});

/// Dispatches on the extension (case-insensitive): `.obj` or `.off`.
SurfaceMesh read_surface(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads an OBJ whose vertices all have z == 0 as a 2D triangle mesh (dim 2, x and y kept).
/// A vertex with z != 0 is an error naming its line; so are clockwise (inverted) and
/// degenerate triangles, unless ReadOptions allows them.
SimplexMesh read_planar_obj(const std::filesystem::path& path, const ReadOptions& options = {});

/// Writes `vertices` (n x 2, written with z = 0, or n x 3) and `faces` (m x k, k >= 3, 0-based)
/// as OBJ. If `uv` is not empty it must be n x 2: it is written as `vt` lines and faces as
/// `f a/a b/b c/c`. Numbers are written in the shortest form that reads back exactly.
/// Written to `path.tmp`, then renamed. Throws std::invalid_argument for inconsistent sizes or
/// indices, MeshError if the file cannot be written.
void write_obj(const std::filesystem::path& path, const Eigen::MatrixXd& vertices,
               const Eigen::MatrixXi& faces, const Eigen::MatrixXd& uv = Eigen::MatrixXd());

/// Writes the boundary surface (boundary_faces) of the tet mesh (`vertices` n x 3, `tets`
/// m x 4) as OBJ. With `compact` (the default) only the vertices used by the boundary are
/// written, in increasing order of their original index (so the k-th written vertex is the
/// k-th smallest boundary vertex index); otherwise all n vertices are written with their
/// numbering kept, interior ones unreferenced.
void write_surface_obj(const std::filesystem::path& path, const Eigen::MatrixXd& vertices,
                       const Eigen::MatrixXi& tets, bool compact = true);

}  // namespace dd_opt::mesh
