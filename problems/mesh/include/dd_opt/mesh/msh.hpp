#pragma once
/// @file
/// Gmsh MSH reader (versions 2.2, 4.0 and 4.1, ASCII and binary) and writer.

#include <dd_opt/mesh/mesh.hpp>

#include <filesystem>

namespace dd_opt::mesh {

/// Reads the simplices of dimension `dim` from a gmsh MSH file: tetrahedra (element type 4)
/// for dim 3, triangles (type 2) for dim 2, of which only x and y are kept.
///
/// Supported: MSH 2.x (2.2 layout), 4.0 and 4.1, ASCII (file-type 0) and binary (file-type 1).
/// In binary files the integer `1` after the header line fixes the byte order (both are
/// accepted); the data-size field must be 8 for 2.2, and gives the width (4 or 8 bytes) of the
/// size_t / unsigned-long fields of 4.0 and 4.1 (doubles are always 8 bytes, ints 4).
///   - Elements of every other known gmsh type (points, lines, quads, prisms, high order, ...)
///     are skipped; in binary files a type whose node count is not known is an error. Several
///     entity blocks (4.x) and element groups (2.2 binary) are handled.
///   - `$Entities` (4.x, with the 4.0 point bounding boxes versus the 4.1 point coordinates) is
///     parsed and checked; `$PhysicalNames`, `$PartitionedEntities`, `$Periodic`, `$NodeData`
///     and any other section are skipped up to their `$End...` line.
///   - Node tags may be any positive numbers, in any order, with gaps: vertices are numbered
///     0, 1, ... in file order. Every node is kept, including nodes no selected element uses
///     (so vertex i is always the i-th node of the file).
/// Errors (MeshError): `path:LINE:` in ASCII files; in binary files every position after the
/// format line is a byte offset, `path: byte N:` (see ReadOptions for the validation rules;
/// element errors point at the element's line or record). A file without any element of the
/// wanted type is an error, and so is a missing `$Nodes` or `$Elements` section.
SimplexMesh read_msh(const std::filesystem::path& path, int dim, const ReadOptions& options = {});

/// MSH versions the writer produces.
enum class MshVersion { v2_2, v4_0, v4_1 };

/// Writes `mesh` (tets for dim 3, triangles for dim 2 with z = 0) as MSH. Node tags are 1..n,
/// and the file also holds one point element (type 15) on the first node, in its own entity,
/// plus `$PhysicalNames` and (4.x) `$Entities`, so that reading it back exercises the
/// mixed-type paths. Binary files use the native byte order; `size_bytes` (4 or 8) is the
/// width of the size_t fields of binary 4.x (it is written as the data-size field; 2.2 needs 8).
/// The file is written to `path.tmp` and renamed, so a partial file is never left behind.
/// Throws MeshError if the file cannot be written, std::invalid_argument for a bad mesh.
void write_msh(const std::filesystem::path& path, const SimplexMesh& mesh,
               MshVersion version = MshVersion::v4_1, bool binary = false, int size_bytes = 8);

/// Number of nodes of gmsh element type `type`, or -1 if the type is unknown to this reader
/// (polygons, polyhedra and other variable-size types).
int msh_element_node_count(int type);

}  // namespace dd_opt::mesh
