// OBJ and OFF surfaces, planar OBJ meshes, OBJ writers.

#include "io_util.hpp"

#include <dd_opt/mesh/obj.hpp>

#include <stdexcept>

namespace dd_opt::mesh {

namespace {

using detail::Cursor;
using detail::quote;

struct ObjData {
  std::vector<double> xyz;
  std::vector<std::uint64_t> vertex_lines;
  std::vector<int> faces;  // 3 per face, 0-based
  std::vector<std::uint64_t> face_lines;
};

bool parse_int(std::string_view s, long long& v) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && b != e;
}

/// Vertex index of one face corner: `a`, `a/b`, `a/b/c` or `a//c`.
long long parse_face_vertex(Cursor& c, std::string_view tok) {
  const std::size_t s1 = tok.find('/');
  long long a = 0;
  bool ok = parse_int(tok.substr(0, s1), a);
  if (ok && s1 != std::string_view::npos) {
    const std::string_view rest = tok.substr(s1 + 1);
    const std::size_t s2 = rest.find('/');
    long long t = 0;
    if (s2 == std::string_view::npos) {
      ok = parse_int(rest, t);  // a/b
    } else {
      const std::string_view b = rest.substr(0, s2), n = rest.substr(s2 + 1);
      ok = (b.empty() || parse_int(b, t)) && parse_int(n, t);  // a/b/c or a//c
    }
  }
  if (!ok) c.fail("bad face vertex " + quote(tok), "a, a/b, a/b/c or a//c with integer indices");
  return a;
}

ObjData parse_obj(const std::string& path, std::string_view data, bool planar) {
  ObjData d;
  Cursor c(path, data);
  d.xyz.reserve(data.size() / 16);
  d.faces.reserve(data.size() / 8);
  for (;;) {
    c.skip_blank_lines('#');
    if (c.eof()) break;
    const std::uint64_t line = c.position();
    const std::string_view key = c.read_token();
    if (key == "v") {
      const double x = c.read_coordinate("x coordinate");
      const double y = c.read_coordinate("y coordinate");
      const double z = c.read_coordinate("z coordinate");
      for (int extra = 0; extra < 4 && !c.at_eol('#'); ++extra) (void)c.read_double("w or a colour value");
      c.expect_eol("the vertex coordinates", '#');
      if (planar && z != 0.0) {
        std::string zs;
        detail::append_double(zs, z);
        throw c.error_at(line, "vertex " + std::to_string(d.xyz.size() / 3 + 1) + " (1-based) has z = " + zs,
                         "z = 0 in a planar OBJ mesh");
      }
      d.xyz.push_back(x);
      d.xyz.push_back(y);
      d.xyz.push_back(z);
      d.vertex_lines.push_back(line);
    } else if (key == "f") {
      const long long nv = static_cast<long long>(d.xyz.size() / 3);
      int count = 0;
      int corner[3] = {0, 0, 0};
      while (!c.at_eol('#')) {
        const std::string_view tok = c.read_token();
        const long long a = parse_face_vertex(c, tok);
        long long idx;
        if (a > 0) {
          idx = a - 1;
        } else if (a < 0) {
          idx = nv + a;
          if (idx < 0)
            c.fail("relative index " + std::to_string(a) + " reaches before the first vertex (" + std::to_string(nv) +
                       " defined so far)",
                   "a relative index from -1 to -" + std::to_string(nv));
        } else {
          c.fail("vertex index 0", "1-based (or negative relative) indices");
        }
        if (idx > std::numeric_limits<int>::max()) c.fail("vertex index " + std::to_string(a) + " is too large");
        if (count < 3) corner[count] = static_cast<int>(idx);
        ++count;
      }
      if (count != 3)
        throw c.error_at(line, (count > 3 ? "polygon face with " : "face with ") + std::to_string(count) + " vertices",
                         "a triangle (3 vertices); triangulate the mesh first");
      c.expect_eol("the face", '#');
      d.faces.insert(d.faces.end(), corner, corner + 3);
      d.face_lines.push_back(line);
    } else if (key == "vt" || key == "vn" || key == "vp" || key == "g" || key == "o" || key == "s" || key == "l" ||
               key == "p" || key == "usemtl" || key == "mtllib") {
      c.next_line();
    } else {
      throw c.error_at(line, "unknown OBJ statement " + quote(key),
                       "v, f, vt, vn, vp, g, o, s, l, p, usemtl, mtllib or a # comment");
    }
  }
  if (d.vertex_lines.empty()) throw MeshError::in_file(path, "no vertices", "'v x y z' lines");
  if (d.face_lines.empty()) throw MeshError::in_file(path, "no faces", "'f a b c' lines");
  return d;
}

void check_index_size(const ObjData& d, const std::string& path) {
  if (d.xyz.size() / 3 > static_cast<std::size_t>(std::numeric_limits<Index>::max()) ||
      d.face_lines.size() > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    throw MeshError::in_file(path, "too many vertices or faces", "at most 2^31 - 1");
}

}  // namespace

SurfaceMesh read_obj_surface(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string name = path.string();
  const detail::FileBuffer data = detail::read_file(path);
  const ObjData d = parse_obj(name, data, false);
  check_index_size(d, name);
  SurfaceMesh mesh;
  const Index n = static_cast<Index>(d.xyz.size() / 3), m = static_cast<Index>(d.face_lines.size());
  mesh.vertices = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(d.xyz.data(), n, 3);
  mesh.faces = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(d.faces.data(), m, 3);
  detail::validate_faces(mesh, options, name, &d.face_lines);
  return mesh;
}

SimplexMesh read_planar_obj(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string name = path.string();
  const detail::FileBuffer data = detail::read_file(path);
  const ObjData d = parse_obj(name, data, true);
  check_index_size(d, name);
  SimplexMesh mesh;
  mesh.dim = 2;
  const Index n = static_cast<Index>(d.xyz.size() / 3), m = static_cast<Index>(d.face_lines.size());
  mesh.vertices.resize(n, 2);
  for (Index i = 0; i < n; ++i) {
    mesh.vertices(i, 0) = d.xyz[3 * static_cast<std::size_t>(i)];
    mesh.vertices(i, 1) = d.xyz[3 * static_cast<std::size_t>(i) + 1];
  }
  mesh.elements = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(d.faces.data(), m, 3);
  detail::validate_elements(mesh, options, name, &d.face_lines, false);
  return mesh;
}

SurfaceMesh read_off_surface(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string name = path.string();
  const detail::FileBuffer data = detail::read_file(path);
  Cursor c(name, data);
  c.skip_blank_lines('#');
  if (!c.line_is("OFF")) c.fail("missing OFF header, found " + quote(c.peek_token()), "'OFF' on the first line");
  (void)c.read_token();
  if (c.at_eol('#')) {
    c.next_line();
    c.skip_blank_lines('#');
  }
  if (c.eof()) c.fail("file ends before the counts line", "'<#vertices> <#faces> <#edges>'");
  const auto nv = c.read_int<std::uint64_t>("the number of vertices");
  const auto nf = c.read_int<std::uint64_t>("the number of faces");
  if (!c.at_eol('#')) (void)c.read_int<std::uint64_t>("the number of edges");
  c.expect_eol("the counts", '#');
  const Index n = detail::to_index(nv, c, "vertex count");
  const Index m = detail::to_index(nf, c, "face count");
  if (nv > c.remaining() / 4 + 1 || nf > c.remaining() / 4 + 1)
    c.fail("counts " + std::to_string(nv) + " / " + std::to_string(nf) + " are larger than the file can hold");
  if (n == 0 || m == 0) c.fail("empty mesh", "at least one vertex and one face");

  SurfaceMesh mesh;
  mesh.vertices.resize(n, 3);
  mesh.faces.resize(m, 3);
  for (Index i = 0; i < n; ++i) {
    c.skip_blank_lines('#');
    if (c.eof())
      c.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(nv) + " vertices announced",
             std::to_string(nv) + " vertex lines");
    mesh.vertices(i, 0) = c.read_coordinate("x coordinate");
    mesh.vertices(i, 1) = c.read_coordinate("y coordinate");
    mesh.vertices(i, 2) = c.read_coordinate("z coordinate");
    c.expect_eol("the vertex coordinates", '#');
  }
  std::vector<std::uint64_t> lines(static_cast<std::size_t>(m));
  for (Index f = 0; f < m; ++f) {
    c.skip_blank_lines('#');
    if (c.eof())
      c.fail("file ends after " + std::to_string(f) + " of the " + std::to_string(nf) + " faces announced",
             std::to_string(nf) + " face lines");
    lines[static_cast<std::size_t>(f)] = c.position();
    const auto k = c.read_int<long long>("the face's vertex count");
    if (k != 3) c.fail("face with " + std::to_string(k) + " vertices", "3 (a triangle); triangulate the mesh first");
    for (int j = 0; j < 3; ++j) {
      const auto v = c.read_int<long long>("a 0-based vertex index");
      if (v < 0 || v >= n)
        c.fail("vertex index " + std::to_string(v) + " out of range", "0 to " + std::to_string(n - 1));
      mesh.faces(f, j) = static_cast<int>(v);
    }
    while (!c.at_eol('#')) (void)c.read_double("a colour value");
    c.next_line();
  }
  c.skip_blank_lines('#');
  if (!c.eof())
    c.fail("unexpected " + quote(c.peek_token()) + " after the " + std::to_string(nf) + " faces announced",
           "the end of the file");
  detail::validate_faces(mesh, options, name, &lines);
  return mesh;
}

SurfaceMesh read_surface(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".obj") return read_obj_surface(path, options);
  if (ext == ".off") return read_off_surface(path, options);
  throw MeshError::in_file(path.string(), "unknown surface extension " + quote(ext), ".obj or .off");
}

void write_obj(const std::filesystem::path& path, const Eigen::MatrixXd& vertices, const Eigen::MatrixXi& faces,
               const Eigen::MatrixXd& uv) {
  const Eigen::Index n = vertices.rows();
  if (vertices.cols() != 2 && vertices.cols() != 3) throw std::invalid_argument("write_obj: vertices must be n x 2 or n x 3");
  if (faces.rows() > 0 && faces.cols() < 3) throw std::invalid_argument("write_obj: faces need at least 3 vertices");
  if (faces.size() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= n))
    throw std::invalid_argument("write_obj: face vertex index out of range");
  const bool with_uv = uv.size() > 0;
  if (with_uv && (uv.rows() != n || uv.cols() != 2)) throw std::invalid_argument("write_obj: uv must be n x 2");
  std::string out;
  out.reserve(static_cast<std::size_t>(n * 60 + faces.rows() * 30));
  for (Eigen::Index i = 0; i < n; ++i) {
    out += 'v';
    for (int j = 0; j < 3; ++j) {
      out += ' ';
      detail::append_double(out, j < vertices.cols() ? vertices(i, j) : 0.0);
    }
    out += '\n';
  }
  if (with_uv) {
    for (Eigen::Index i = 0; i < n; ++i) {
      out += "vt ";
      detail::append_double(out, uv(i, 0));
      out += ' ';
      detail::append_double(out, uv(i, 1));
      out += '\n';
    }
  }
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    out += 'f';
    for (Eigen::Index j = 0; j < faces.cols(); ++j) {
      out += ' ';
      detail::append_int(out, faces(f, j) + 1);
      if (with_uv) {
        out += '/';
        detail::append_int(out, faces(f, j) + 1);
      }
    }
    out += '\n';
  }
  detail::write_file_atomic(path, out);
}

void write_surface_obj(const std::filesystem::path& path, const Eigen::MatrixXd& vertices, const Eigen::MatrixXi& tets,
                       bool compact) {
  if (vertices.cols() != 3) throw std::invalid_argument("write_surface_obj: vertices must be n x 3");
  if (tets.size() > 0 && (tets.minCoeff() < 0 || tets.maxCoeff() >= vertices.rows()))
    throw std::invalid_argument("write_surface_obj: tet vertex index out of range");
  Eigen::MatrixXi faces = boundary_faces(tets);
  if (!compact) {
    write_obj(path, vertices, faces);
    return;
  }
  std::vector<int> map(static_cast<std::size_t>(vertices.rows()), -1);
  for (Eigen::Index i = 0; i < faces.size(); ++i) map[static_cast<std::size_t>(faces.data()[i])] = 0;
  int next = 0;
  for (int& v : map)
    if (v == 0) v = next++;
  Eigen::MatrixXd used(next, 3);
  for (std::size_t i = 0; i < map.size(); ++i)
    if (map[i] >= 0) used.row(map[i]) = vertices.row(static_cast<Eigen::Index>(i));
  for (Eigen::Index i = 0; i < faces.size(); ++i) faces.data()[i] = map[static_cast<std::size_t>(faces.data()[i])];
  write_obj(path, used, faces);
}

}  // namespace dd_opt::mesh
