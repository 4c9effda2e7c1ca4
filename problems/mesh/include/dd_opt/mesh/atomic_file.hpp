#pragma once
/// @file
/// Replacing a file so that no reader, and no later run after a crash, ever sees it half-written.

#include <filesystem>
#include <string_view>

namespace dd_opt::mesh {

/// Writes `data` to `path` + ".tmp", then renames that file onto `path` (an atomic replacement on
/// POSIX file systems: `path` holds either its old or its new contents, whatever moment the
/// process is killed at). A process killed before the rename may leave the ".tmp" file; the next
/// write of the same path truncates and reuses it. Throws MeshError naming `path`, the temporary
/// file and the system's reason (no space left on device, permission denied, ...) when the file
/// cannot be created, written, flushed or renamed; the temporary file is then removed and `path`
/// left as it was.
void write_file_atomic(const std::filesystem::path& path, std::string_view data);

}  // namespace dd_opt::mesh
