#pragma once
/// @file
/// TetGen `.node` / `.ele` reader and writer (also Triangle's 2D files of the same layout).

#include <dd_opt/mesh/mesh.hpp>

#include <filesystem>

namespace dd_opt::mesh {

/// Reads `base.node` and `base.ele`. `path` may be the base name or either file.
///
/// `.node`: a header `<#points> <dim (2 or 3)> <#attributes> <#boundary markers (0 or 1)>`,
/// then one line per point `<index> <x> <y> [<z>] [attributes...] [marker]`.
/// `.ele`: a header `<#elements> <nodes per element> <#attributes>` with 4 or 10 nodes per tet
/// (3 or 6 per triangle in 2D; only the corner nodes are kept), then one line per element
/// `<index> <n1> ... <nk> [attributes...]`. `#` starts a comment; blank lines are skipped.
/// Indices are 0- or 1-based as the first point says, and must then run consecutively; element
/// vertex indices use the same base. Attributes and markers are read (checked numeric) and
/// dropped. Errors name the file (`.node` or `.ele`) and line; see ReadOptions.
SimplexMesh read_tetgen(const std::filesystem::path& path, const ReadOptions& options = {});

/// Writes `base.node` and `base.ele` (no attributes, no markers), numbering from
/// `first_index` (0 or 1). Each file is written to `*.tmp` and renamed.
void write_tetgen(const std::filesystem::path& base, const SimplexMesh& mesh, int first_index = 1);

}  // namespace dd_opt::mesh
