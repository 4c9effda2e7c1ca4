// TetGen / Triangle .node and .ele files.

#include "io_util.hpp"

#include <dd_opt/mesh/tetgen.hpp>

#include <stdexcept>

namespace dd_opt::mesh {

namespace {

using detail::Cursor;

constexpr char kComment = '#';

/// Skips blank and comment lines; fails at the end of the file.
void next_record(Cursor& c, std::uint64_t i, std::uint64_t n, const char* what) {
  c.skip_blank_lines(kComment);
  if (c.eof())
    c.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " " + what + " announced",
           std::to_string(n) + " " + what);
}

void expect_end(Cursor& c, std::uint64_t n, const char* what) {
  c.skip_blank_lines(kComment);
  if (!c.eof())
    c.fail("unexpected " + detail::quote(c.peek_token()) + " after the " + std::to_string(n) + " " + what +
               " announced",
           "the end of the file (the header's count is " + std::to_string(n) + ")");
}

/// Reads a record index: the first one fixes the base (0 or 1), the others must follow on.
long long read_record_index(Cursor& c, std::uint64_t i, long long& base, const char* what) {
  const std::uint64_t line = c.position();
  const auto idx = c.read_int<long long>(what);
  if (i == 0) {
    if (idx != 0 && idx != 1) throw c.error_at(line, std::string(what) + " " + std::to_string(idx), "0 or 1 for the first record");
    base = idx;
  } else if (idx != base + static_cast<long long>(i)) {
    throw c.error_at(line, std::string(what) + " " + std::to_string(idx),
                     std::to_string(base + static_cast<long long>(i)) + ": records are numbered consecutively");
  }
  return idx;
}

}  // namespace

SimplexMesh read_tetgen(const std::filesystem::path& path, const ReadOptions& options) {
  std::filesystem::path base = path;
  const std::string ext = detail::lower_extension(path);
  if (ext == ".node" || ext == ".ele") base.replace_extension();
  std::filesystem::path node_path = base, ele_path = base;
  node_path += ".node";
  ele_path += ".ele";

  // ---- .node ----
  const detail::FileBuffer node_data = detail::read_file(node_path);
  Cursor c(node_path.string(), node_data);
  c.skip_blank_lines(kComment);
  if (c.eof()) c.fail("empty .node file", "a header '<#points> <dim> <#attributes> <#markers>'");
  const auto np = c.read_int<std::uint64_t>("the number of points");
  const std::uint64_t header_line = c.position();
  const int dim = c.read_int<int>("the dimension (2 or 3)");
  const int nattr = c.read_int<int>("the number of point attributes");
  const int nmark = c.read_int<int>("the number of boundary markers (0 or 1)");
  c.expect_eol("the .node header", kComment);
  if (dim != 2 && dim != 3) throw c.error_at(header_line, "dimension " + std::to_string(dim), "2 or 3");
  if (nattr < 0) throw c.error_at(header_line, "negative attribute count", "a count >= 0");
  if (nmark != 0 && nmark != 1) throw c.error_at(header_line, "boundary marker count " + std::to_string(nmark), "0 or 1");
  if (np == 0) throw c.error_at(header_line, "no points (points in a .poly file are not supported)", "at least one point");
  const Index n = detail::to_index(np, c, "point count");
  if (np > c.remaining() / 4 + 1) c.fail("point count " + std::to_string(np) + " is larger than the file can hold");

  SimplexMesh mesh;
  mesh.dim = dim;
  mesh.vertices.resize(n, dim);
  long long node_base = 0;
  for (Index i = 0; i < n; ++i) {
    next_record(c, static_cast<std::uint64_t>(i), np, "points");
    read_record_index(c, static_cast<std::uint64_t>(i), node_base, "point index");
    static const char* axes[3] = {"x coordinate", "y coordinate", "z coordinate"};
    for (int j = 0; j < dim; ++j) mesh.vertices(i, j) = c.read_coordinate(axes[j]);
    for (int a = 0; a < nattr; ++a) (void)c.read_double("a point attribute");
    for (int b = 0; b < nmark; ++b) (void)c.read_int<long long>("the boundary marker");
    c.expect_eol("the point's coordinates, attributes and marker (as the header says)", kComment);
  }
  expect_end(c, np, "points");

  // ---- .ele ----
  const detail::FileBuffer ele_data = detail::read_file(ele_path);
  Cursor e(ele_path.string(), ele_data);
  e.skip_blank_lines(kComment);
  if (e.eof()) e.fail("empty .ele file", "a header '<#elements> <nodes per element> <#attributes>'");
  const auto ne = e.read_int<std::uint64_t>("the number of elements");
  const std::uint64_t eheader = e.position();
  const int per = e.read_int<int>("the number of nodes per element");
  const int eattr = e.read_int<int>("the number of element attributes");
  e.expect_eol("the .ele header", kComment);
  const bool per_ok = dim == 3 ? (per == 4 || per == 10) : (per == 3 || per == 6);
  if (!per_ok)
    throw e.error_at(eheader, std::to_string(per) + " nodes per element",
                     dim == 3 ? "4 or 10 for tetrahedra (the .node file is 3D)" : "3 or 6 for triangles (the .node file is 2D)");
  if (eattr < 0) throw e.error_at(eheader, "negative attribute count", "a count >= 0");
  const Index m = detail::to_index(ne, e, "element count");
  if (ne > e.remaining() / 4 + 1) e.fail("element count " + std::to_string(ne) + " is larger than the file can hold");

  mesh.elements.resize(m, dim + 1);
  std::vector<std::uint64_t> lines(static_cast<std::size_t>(m));
  long long ele_base = 0;
  for (Index t = 0; t < m; ++t) {
    next_record(e, static_cast<std::uint64_t>(t), ne, "elements");
    lines[static_cast<std::size_t>(t)] = e.position();
    read_record_index(e, static_cast<std::uint64_t>(t), ele_base, "element index");
    for (int j = 0; j < per; ++j) {
      const auto v = e.read_int<long long>("an element vertex index");
      if (v < node_base || v - node_base >= static_cast<long long>(n))
        e.fail("vertex index " + std::to_string(v) + " out of range",
               "an index from " + std::to_string(node_base) + " to " + std::to_string(node_base + n - 1) +
                   " (the .node file's numbering)");
      if (j <= dim) mesh.elements(t, j) = static_cast<int>(v - node_base);
    }
    for (int a = 0; a < eattr; ++a) (void)e.read_double("an element attribute");
    e.expect_eol("the element's vertices and attributes (as the header says)", kComment);
  }
  expect_end(e, ne, "elements");
  detail::validate_elements(mesh, options, ele_path.string(), &lines, false);
  return mesh;
}

void write_tetgen(const std::filesystem::path& base, const SimplexMesh& mesh, int first_index) {
  if (first_index != 0 && first_index != 1) throw std::invalid_argument("write_tetgen: first_index must be 0 or 1");
  if ((mesh.dim != 2 && mesh.dim != 3) || mesh.vertices.cols() != mesh.dim || mesh.elements.cols() != mesh.dim + 1)
    throw std::invalid_argument("write_tetgen: vertices must be n x dim and elements m x (dim + 1), dim 2 or 3");
  std::string out;
  detail::append_int(out, mesh.vertices.rows());
  out += ' ';
  detail::append_int(out, mesh.dim);
  out += " 0 0\n";
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    detail::append_int(out, i + first_index);
    for (int j = 0; j < mesh.dim; ++j) {
      out += ' ';
      detail::append_double(out, mesh.vertices(i, j));
    }
    out += '\n';
  }
  std::filesystem::path node = base, ele = base;
  node += ".node";
  ele += ".ele";
  detail::write_file_atomic(node, out);
  out.clear();
  detail::append_int(out, mesh.elements.rows());
  out += ' ';
  detail::append_int(out, mesh.dim + 1);
  out += " 0\n";
  for (Eigen::Index t = 0; t < mesh.elements.rows(); ++t) {
    detail::append_int(out, t + first_index);
    for (int j = 0; j <= mesh.dim; ++j) {
      out += ' ';
      detail::append_int(out, mesh.elements(t, j) + first_index);
    }
    out += '\n';
  }
  detail::write_file_atomic(ele, out);
}

}  // namespace dd_opt::mesh
