#pragma once
/// @file
/// The one exception type raised by the mesh readers (and by the writers when a file cannot be
/// written).

#include <cstdint>
#include <stdexcept>
#include <string>

namespace dd_opt::mesh {

/// What `MeshError::position()` counts.
enum class ErrorPosition {
  none,  ///< The error concerns the whole file (cannot open it, wrong extension, ...).
  line,  ///< A 1-based line number in a text file (or the text part of a binary file).
  byte,  ///< A 0-based byte offset from the start of the file (binary data).
};

/// A malformed, truncated, inconsistent or geometrically invalid mesh file.
///
/// `what()` always names the file and, where one applies, the position of the offending data:
///   - text data:    `path:LINE: message (expected ...)`
///   - binary data:  `path: byte N: message (expected ...)`
///   - whole file:   `path: message (expected ...)`
/// The `(expected ...)` part says what the reader wanted to find there; it is left out when
/// there is nothing more useful to say than the message itself.
/// The readers never crash, assert or substitute a default for bad input: every problem they
/// detect is reported as a MeshError.
class MeshError : public std::runtime_error {
 public:
  MeshError(std::string path, ErrorPosition kind, std::uint64_t position, std::string message,
            std::string expected = {});

  /// Error at a 1-based line of a text file.
  static MeshError at_line(std::string path, std::uint64_t line, std::string message,
                           std::string expected = {});
  /// Error at a 0-based byte offset of a binary file.
  static MeshError at_byte(std::string path, std::uint64_t offset, std::string message,
                           std::string expected = {});
  /// Error about the file as a whole.
  static MeshError in_file(std::string path, std::string message, std::string expected = {});

  const std::string& path() const noexcept { return path_; }
  ErrorPosition position_kind() const noexcept { return kind_; }
  /// The line (`ErrorPosition::line`) or byte offset (`ErrorPosition::byte`); 0 for `none`.
  std::uint64_t position() const noexcept { return position_; }
  /// The message alone, without the file, position and expectation.
  const std::string& message() const noexcept { return message_; }
  /// What was expected instead (may be empty).
  const std::string& expected() const noexcept { return expected_; }

 private:
  std::string path_;
  ErrorPosition kind_;
  std::uint64_t position_;
  std::string message_;
  std::string expected_;
};

}  // namespace dd_opt::mesh
