#include "io_util.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <system_error>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#define DD_OPT_MESH_HAVE_MMAP 1
#else
#define DD_OPT_MESH_HAVE_MMAP 0
#endif

namespace dd_opt::mesh::detail {

FileBuffer::~FileBuffer() {
  if (data_ == nullptr) return;
#if DD_OPT_MESH_HAVE_MMAP
  if (mapped_) {
    ::munmap(const_cast<char*>(data_), size_);
    return;
  }
#endif
  delete[] data_;
}

FileBuffer read_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw MeshError::in_file(name, "is a directory", "a mesh file");
#if DD_OPT_MESH_HAVE_MMAP
  {
    const int fd = ::open(name.c_str(), O_RDONLY);
    if (fd < 0)
      throw MeshError::in_file(name, std::string("cannot open: ") + std::strerror(errno), "a readable file");
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
      if (st.st_size == 0) {
        ::close(fd);
        return FileBuffer();
      }
      const std::size_t size = static_cast<std::size_t>(st.st_size);
      void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
      ::close(fd);
      if (p != MAP_FAILED) {
        ::madvise(p, size, MADV_WILLNEED);
        return FileBuffer(static_cast<const char*>(p), size, true);
      }
    } else {
      ::close(fd);
    }
  }
#endif
  std::FILE* f = std::fopen(name.c_str(), "rb");
  if (f == nullptr)
    throw MeshError::in_file(name, std::string("cannot open: ") + std::strerror(errno), "a readable file");
  std::size_t capacity = 1 << 16;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) capacity = static_cast<std::size_t>(size) + 1;
    std::rewind(f);
  }
  std::unique_ptr<char[]> data(new char[capacity]);
  std::size_t have = 0;
  for (;;) {
    const std::size_t got = std::fread(data.get() + have, 1, capacity - have, f);
    have += got;
    if (have < capacity) break;  // end of file (or an error, checked below)
    std::unique_ptr<char[]> bigger(new char[2 * capacity]);  // not a regular file, or it grew
    std::memcpy(bigger.get(), data.get(), have);
    data = std::move(bigger);
    capacity *= 2;
  }
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) throw MeshError::in_file(name, "read error", "a readable file");
  return FileBuffer(data.release(), have, false);
}


std::string lower_extension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string quote(std::string_view s) {
  constexpr std::size_t max_len = 40;
  std::string out = "'";
  const std::size_t n = std::min(s.size(), max_len);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 32 && c < 127) {
      out += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (s.size() > max_len) out += "...";
  out += "'";
  return out;
}

void Cursor::skip_blank_lines(char comment) {
  for (;;) {
    const char* q = p_;
    while (q < end_ && is_inline_space(*q)) ++q;
    if (q >= end_) {
      p_ = end_;
      return;
    }
    if (*q == '\n') {
      p_ = q + 1;
      ++line_;
      continue;
    }
    if (comment != 0 && *q == comment) {
      p_ = q;
      next_line();
      continue;
    }
    p_ = q;
    return;
  }
}

void Cursor::expect_eol(std::string_view after, char comment) {
  if (!at_eol(comment)) {
    fail("unexpected " + quote(peek_token()) + " after " + std::string(after),
         "end of line after " + std::string(after));
  }
  next_line();
}

std::string_view Cursor::read_line() {
  const char* b = p_;
  const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
  const char* e = nl ? static_cast<const char*>(nl) : end_;
  p_ = e;
  if (p_ < end_) {
    ++p_;
    ++line_;
  }
  while (e > b && is_inline_space(e[-1])) --e;
  return {b, static_cast<std::size_t>(e - b)};
}

bool Cursor::line_is(std::string_view word) {
  skip_inline_space();
  if (static_cast<std::size_t>(end_ - p_) < word.size()) return false;
  if (std::string_view(p_, word.size()) != word) return false;
  const char* q = p_ + word.size();
  return q >= end_ || is_space(*q);
}

void Cursor::expect_line(std::string_view word, std::string_view context) {
  if (!line_is(word)) {
    if (eof()) fail("file ends " + std::string(context), std::string(word));
    fail("found " + quote(peek_token()) + " " + std::string(context), std::string(word));
  }
  p_ += word.size();
  expect_eol(word);
}

bool Cursor::skip_past_marker_line(std::string_view marker) {
  std::string_view rest(p_, static_cast<std::size_t>(end_ - p_));
  std::size_t from = 0;
  for (;;) {
    const std::size_t hit = rest.find(marker, from);
    if (hit == std::string_view::npos) return false;
    const char* h = p_ + hit;
    const bool line_start = h == begin_ || h[-1] == '\n';
    const char* after = h + marker.size();
    const bool line_end = after >= end_ || is_space(*after);
    if (line_start && line_end) {
      line_ += static_cast<std::uint64_t>(std::count(p_, h, '\n'));
      p_ = h;
      next_line();
      return true;
    }
    from = hit + 1;
  }
}

Index to_index(std::uint64_t n, const Cursor& c, std::string_view what) {
  if (n > static_cast<std::uint64_t>(std::numeric_limits<Index>::max()))
    c.fail(std::string(what) + " " + std::to_string(n) + " is too large",
           "at most " + std::to_string(std::numeric_limits<Index>::max()));
  return static_cast<Index>(n);
}

}  // namespace dd_opt::mesh::detail

namespace dd_opt::mesh {

void write_file_atomic(const std::filesystem::path& path, std::string_view data) {
  const std::string name = path.string();
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  const std::string tmp_name = tmp.string();
  std::FILE* f = std::fopen(tmp_name.c_str(), "wb");
  if (f == nullptr)
    throw MeshError::in_file(name, "cannot create " + tmp_name + ": " + std::strerror(errno),
                             "a writable folder");
  // fwrite only buffers: a full disk is often reported by the flush in fclose, so the reason is
  // taken from whichever call failed first.
  int err = 0;
  if (std::fwrite(data.data(), 1, data.size(), f) != data.size()) err = errno;
  if (std::fclose(f) != 0 && err == 0) err = errno;
  if (err != 0) {
    std::remove(tmp_name.c_str());
    throw MeshError::in_file(name, "cannot write " + tmp_name + ": " + std::strerror(err),
                             "enough disk space and a writable folder");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp_name.c_str());
    throw MeshError::in_file(name, "cannot rename " + tmp_name + ": " + ec.message());
  }
}

}  // namespace dd_opt::mesh
