#pragma once
// Internal helpers of dd_opt_mesh: file reading, atomic writing, number formatting and a cursor
// that parses text (with line numbers) and binary data (with byte offsets) from a memory buffer.

#include <dd_opt/mesh/atomic_file.hpp>
#include <dd_opt/mesh/mesh.hpp>
#include <dd_opt/mesh/mesh_error.hpp>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dd_opt::mesh::detail {

/// The contents of a file: memory-mapped where the system allows it (no copy, no
/// zero-filling), otherwise read into a heap buffer. Move-only. (As with any mapping, a file
/// truncated by another process while it is being parsed is not protected against.)
class FileBuffer {
 public:
  FileBuffer() = default;
  FileBuffer(const char* data, std::size_t size, bool mapped) : data_(data), size_(size), mapped_(mapped) {}
  FileBuffer(FileBuffer&& o) noexcept : data_(o.data_), size_(o.size_), mapped_(o.mapped_) { o.data_ = nullptr; }
  FileBuffer& operator=(FileBuffer&&) = delete;
  FileBuffer(const FileBuffer&) = delete;
  ~FileBuffer();
  std::string_view view() const { return {data_ ? data_ : "", size_}; }
  operator std::string_view() const { return view(); }
  std::size_t size() const { return size_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
};

/// Reads the whole file; MeshError if it cannot be opened or read.
FileBuffer read_file(const std::filesystem::path& path);

using mesh::write_file_atomic;  // dd_opt/mesh/atomic_file.hpp

/// Appends the shortest text that reads back to exactly `v`.
inline void append_double(std::string& out, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<std::size_t>(r.ptr - buf));
}
inline void append_int(std::string& out, long long v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<std::size_t>(r.ptr - buf));
}
template <class T>
inline void append_binary(std::string& out, T v) {
  char buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));
  out.append(buf, sizeof(T));
}

/// Lower-case extension of `path` (".msh"), or "" if none.
std::string lower_extension(const std::filesystem::path& path);

/// Quotes `s` for an error message: 'abc', shortened if long, non-printable bytes as \xNN.
std::string quote(std::string_view s);

inline bool is_inline_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
inline bool is_space(char c) { return is_inline_space(c) || c == '\n'; }

/// Parsing cursor over an in-memory file. Text reads stay on the current line unless a
/// `_any` variant is used; lines are counted as newlines are consumed. Errors are MeshErrors
/// positioned at the current line, or, once `use_byte_positions(true)` was called, at the
/// current byte offset.
class Cursor {
 public:
  Cursor(std::string path, std::string_view data)
      : path_(std::move(path)), begin_(data.data()), p_(data.data()), end_(data.data() + data.size()) {}

  const std::string& path() const { return path_; }
  bool eof() const { return p_ >= end_; }
  std::uint64_t line() const { return line_; }
  std::uint64_t offset() const { return static_cast<std::uint64_t>(p_ - begin_); }
  std::uint64_t remaining() const { return static_cast<std::uint64_t>(end_ - p_); }
  const char* ptr() const { return p_; }

  void use_byte_positions(bool b) { bytes_ = b; }
  bool byte_positions() const { return bytes_; }
  /// The current position in the unit errors use (line or byte offset).
  std::uint64_t position() const { return bytes_ ? offset() : line_; }

  MeshError error_at(std::uint64_t position, std::string message, std::string expected = {}) const {
    return bytes_ ? MeshError::at_byte(path_, position, std::move(message), std::move(expected))
                  : MeshError::at_line(path_, position, std::move(message), std::move(expected));
  }
  MeshError error(std::string message, std::string expected = {}) const {
    return error_at(position(), std::move(message), std::move(expected));
  }
  [[noreturn]] void fail(std::string message, std::string expected = {}) const {
    throw error(std::move(message), std::move(expected));
  }

  // ---- text ----------------------------------------------------------------------------------
  void skip_inline_space() {
    while (p_ < end_ && is_inline_space(*p_)) ++p_;
  }
  /// Skips whitespace including newlines.
  void skip_space() {
    while (p_ < end_ && is_space(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
  }
  /// Skips lines holding only whitespace, and also (if `comment` != 0) lines whose first
  /// non-blank character is `comment`. Leaves the cursor at the start of the next line with
  /// content (or at the end).
  void skip_blank_lines(char comment = 0);
  /// After inline whitespace: at a newline or the end of the data (or at `comment`, if set).
  bool at_eol(char comment = 0) {
    skip_inline_space();
    return p_ >= end_ || *p_ == '\n' || (comment != 0 && *p_ == comment);
  }
  /// Requires the rest of the line to be blank (or a comment) and moves to the next line.
  void expect_eol(std::string_view after, char comment = 0);
  /// Moves past the next newline (discarding the rest of the line).
  void next_line() {
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    if (nl == nullptr) {
      p_ = end_;
    } else {
      p_ = static_cast<const char*>(nl) + 1;
      ++line_;
    }
  }
  /// The rest of the current line without the newline and trailing whitespace; moves to the
  /// next line.
  std::string_view read_line();
  /// The next whitespace-separated token on the current line (empty at the end of the line).
  std::string_view peek_token() {
    skip_inline_space();
    const char* q = p_;
    while (q < end_ && !is_space(*q)) ++q;
    return {p_, static_cast<std::size_t>(q - p_)};
  }
  std::string_view read_token() {
    std::string_view t = peek_token();
    p_ += t.size();
    return t;
  }

  /// Reads an integer token into T (range-checked). `what` names the expected item.
  template <class T>
  T read_int(std::string_view what, bool any_line = false) {
    start_number(what, any_line);
    const char* q = p_;
    bool negative = false;
    if (q < end_ && (*q == '+' || *q == '-')) negative = *q++ == '-';
    const char* digits = q;
    std::uint64_t v = 0;
    bool overflow = false;
    while (q < end_ && static_cast<unsigned char>(*q - '0') < 10) {
      const unsigned d = static_cast<unsigned>(*q - '0');
      if (v > (std::numeric_limits<std::uint64_t>::max() - d) / 10) overflow = true;
      v = v * 10 + d;
      ++q;
    }
    if (q == digits || (q < end_ && !is_space(*q))) fail(quote(token_at(p_)) + " is not an integer", std::string(what));
    bool in_range = !overflow;
    if (negative) {
      if constexpr (std::is_unsigned_v<T>) {
        in_range = in_range && v == 0;
      } else {
        in_range = in_range && v <= static_cast<std::uint64_t>(-(std::numeric_limits<T>::min() + 1)) + 1;
      }
    } else {
      in_range = in_range && v <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    }
    if (!in_range) fail(quote(token_at(p_)) + " is out of range", std::string(what));
    p_ = q;
    if constexpr (std::is_unsigned_v<T>) {
      return static_cast<T>(v);
    } else {
      return negative ? static_cast<T>(-static_cast<std::int64_t>(v - 1) - 1) : static_cast<T>(v);
    }
  }
  /// Reads a floating-point token (NaN and infinities are returned as such).
  double read_double(std::string_view what, bool any_line = false) {
    start_number(what, any_line);
    const char* b = p_;
    if (*b == '+') ++b;
    double v = 0;
    const auto r = std::from_chars(b, end_, v);
    const bool ends = r.ptr != b && (r.ptr >= end_ || is_space(*r.ptr));
    if (!ends || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
      fail(quote(token_at(p_)) + " is not a number", std::string(what));
    if (r.ec == std::errc::result_out_of_range) v = std::strtod(std::string(b, r.ptr).c_str(), nullptr);
    last_token_ = std::string_view(p_, static_cast<std::size_t>(r.ptr - p_));
    p_ = r.ptr;
    return v;
  }
  /// Reads a coordinate and rejects NaN and infinities.
  double read_coordinate(std::string_view what, bool any_line = false) {
    const double v = read_double(what, any_line);
    if (!std::isfinite(v)) {
      fail("non-finite coordinate " + quote(last_token_), "a finite " + std::string(what));
    }
    return v;
  }

  /// True if the current line (after inline whitespace) starts with `word` as a whole token.
  bool line_is(std::string_view word);
  /// Requires the current line to be exactly `word` (e.g. "$EndNodes") and moves past it.
  void expect_line(std::string_view word, std::string_view context);

  /// Skips everything up to and including the line `marker` (which must start a line); used
  /// for sections that are not interpreted. Returns false (cursor unchanged) if not found.
  bool skip_past_marker_line(std::string_view marker);

  // ---- binary --------------------------------------------------------------------------------
  void set_swap_bytes(bool swap) { swap_ = swap; }
  void require(std::uint64_t bytes, std::string_view what) const {
    if (remaining() < bytes)
      fail("file ends in the middle of " + std::string(what) + " (needs " + std::to_string(bytes) +
               " bytes, " + std::to_string(remaining()) + " left)",
           std::string(what));
  }
  template <class T>
  T read_binary(std::string_view what) {
    require(sizeof(T), what);
    T v;
    if (swap_) {
      char buf[sizeof(T)];
      for (std::size_t i = 0; i < sizeof(T); ++i) buf[i] = p_[sizeof(T) - 1 - i];
      std::memcpy(&v, buf, sizeof(T));
    } else {
      std::memcpy(&v, p_, sizeof(T));
    }
    p_ += sizeof(T);
    return v;
  }
  /// A 4- or 8-byte unsigned size.
  std::uint64_t read_binary_size(int bytes, std::string_view what) {
    return bytes == 4 ? read_binary<std::uint32_t>(what) : read_binary<std::uint64_t>(what);
  }
  void advance(std::uint64_t n) { p_ += n; }

 private:
  void start_number(std::string_view what, bool any_line) {
    if (any_line) skip_space(); else skip_inline_space();
    if (p_ >= end_) fail("unexpected end of file", std::string(what));
    if (*p_ == '\n') fail("line ends early", std::string(what));
  }
  std::string_view token_at(const char* b) const {
    const char* q = b;
    while (q < end_ && !is_space(*q)) ++q;
    return {b, static_cast<std::size_t>(q - b)};
  }

  std::string path_;
  const char* begin_;
  const char* p_;
  const char* end_;
  std::uint64_t line_ = 1;
  bool bytes_ = false;
  bool swap_ = false;
  std::string_view last_token_;
};

/// Checks the elements of a freshly read mesh by the ReadOptions rules. `where[e]` is the line
/// (or byte offset, if `byte_positions`) of element e in `path`, used in the error messages.
void validate_elements(const SimplexMesh& mesh, const ReadOptions& options, const std::string& path,
                       const std::vector<std::uint64_t>* where, bool byte_positions);
void validate_faces(const SurfaceMesh& mesh, const ReadOptions& options, const std::string& path,
                    const std::vector<std::uint64_t>* where);

/// Checked narrowing of a count to Index.
Index to_index(std::uint64_t n, const Cursor& c, std::string_view what);

}  // namespace dd_opt::mesh::detail
