#include <dd_opt/mesh/mesh_error.hpp>

namespace dd_opt::mesh {

namespace {
std::string format_error(const std::string& path, ErrorPosition kind, std::uint64_t position,
                         const std::string& message, const std::string& expected) {
  std::string s = path;
  switch (kind) {
    case ErrorPosition::line: s += ':' + std::to_string(position) + ": "; break;
    case ErrorPosition::byte: s += ": byte " + std::to_string(position) + ": "; break;
    case ErrorPosition::none: s += ": "; break;
  }
  s += message;
  if (!expected.empty()) s += " (expected " + expected + ")";
  return s;
}
}  // namespace

MeshError::MeshError(std::string path, ErrorPosition kind, std::uint64_t position, std::string message,
                     std::string expected)
    : std::runtime_error(format_error(path, kind, position, message, expected)),
      path_(std::move(path)),
      kind_(kind),
      position_(kind == ErrorPosition::none ? 0 : position),
      message_(std::move(message)),
      expected_(std::move(expected)) {}

MeshError MeshError::at_line(std::string path, std::uint64_t line, std::string message, std::string expected) {
  return MeshError(std::move(path), ErrorPosition::line, line, std::move(message), std::move(expected));
}
MeshError MeshError::at_byte(std::string path, std::uint64_t offset, std::string message, std::string expected) {
  return MeshError(std::move(path), ErrorPosition::byte, offset, std::move(message), std::move(expected));
}
MeshError MeshError::in_file(std::string path, std::string message, std::string expected) {
  return MeshError(std::move(path), ErrorPosition::none, 0, std::move(message), std::move(expected));
}

}  // namespace dd_opt::mesh
