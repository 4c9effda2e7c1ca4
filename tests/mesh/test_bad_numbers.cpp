// Meshes whose coordinates are valid numbers but too large or too small for their element
// measures: every reader (MSH, TetGen, OBJ, OFF) refuses a measure that overflows, or that
// underflows below the smallest normal double, naming the file, the element's line and its index;
// non-finite coordinates (1e400 reads as inf) are refused at their line; a mesh that is merely
// small or large, or holds one subnormal coordinate, reads as before.

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/obj.hpp>
#include <dd_opt/mesh/tetgen.hpp>

#include <cfloat>

using namespace dd_opt::mesh;
using mesh_test::check_line_error;
using mesh_test::mesh_error_of;
using mesh_test::TempDir;
using mesh_test::write_file;

namespace {

// A unit-cube corner tet and a second tet on it; `e` is appended to every non-zero coordinate
// ("" = unit size, "e-105" = coordinates of 1e-105).
std::string coord(int c, const std::string& exponent) {
  if (c == 0) return "0";
  return std::to_string(c) + exponent;
}

std::string msh(const std::string& e) {  // nodes on lines 6..10, elements on lines 14 and 15
  std::string s = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n5\n";
  const int v[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (int i = 0; i < 5; ++i)
    s += std::to_string(i + 1) + " " + coord(v[i][0], e) + " " + coord(v[i][1], e) + " " + coord(v[i][2], e) + "\n";
  s += "$EndNodes\n$Elements\n2\n1 4 0 1 2 3 4\n2 4 0 2 5 3 4\n$EndElements\n";
  return s;
}

std::string node_file(const std::string& e) {  // vertices on lines 2..5
  std::string s = "5 3 0 0\n";
  const int v[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (int i = 0; i < 5; ++i)
    s += std::to_string(i) + " " + coord(v[i][0], e) + " " + coord(v[i][1], e) + " " + coord(v[i][2], e) + "\n";
  return s;
}
const char* const kEle = "2 4 0\n0 0 1 2 3\n1 1 4 2 3\n";  // elements on lines 2 and 3

std::string planar_obj(const std::string& e) {  // a unit square, two counter-clockwise triangles
  return "v 0 0 0\nv " + coord(1, e) + " 0 0\nv 0 " + coord(1, e) + " 0\nv " + coord(1, e) + " " + coord(1, e) +
         " 0\nf 1 2 3\nf 2 4 3\n";  // faces on lines 5 and 6
}

std::string off(const std::string& e) {
  return "OFF\n4 2 0\n0 0 0\n" + coord(1, e) + " 0 0\n0 " + coord(1, e) + " 0\n" + coord(1, e) + " " + coord(1, e) +
         " 0\n3 0 1 2\n3 1 3 2\n";  // faces on lines 7 and 8
}

}  // namespace

TEST_CASE("a coordinate that overflows to inf (1e400) is refused at its line by every reader") {
  TempDir tmp;
  auto m = msh("");
  m.replace(m.find("2 1 0 0"), 7, "2 1e400 0 0");
  const auto mp = write_file(tmp / "inf.msh", m);
  check_line_error(mesh_error_of([&] { read_msh(mp, 3); }), mp, 7, "non-finite coordinate '1e400'");
  auto n = node_file("");
  n.replace(n.find("1 1 0 0"), 7, "1 -1e400 0 0");
  const auto np = write_file(tmp / "inf.node", n);
  write_file(tmp / "inf.ele", kEle);
  check_line_error(mesh_error_of([&] { read_tetgen(np); }), np, 3, "non-finite coordinate '-1e400'");
  auto o = planar_obj("");
  o.replace(o.find("v 1 1 0"), 7, "v 1 1e400 0");
  const auto op = write_file(tmp / "inf.obj", o);
  check_line_error(mesh_error_of([&] { read_planar_obj(op); }), op, 4, "non-finite coordinate '1e400'");
  check_line_error(mesh_error_of([&] { read_obj_surface(op); }), op, 4, "non-finite coordinate '1e400'");
  auto f = off("");
  f.replace(f.find("1 1 0"), 5, "1 1e999 0");
  const auto fp = write_file(tmp / "inf.off", f);
  check_line_error(mesh_error_of([&] { read_off_surface(fp); }), fp, 6, "non-finite coordinate '1e999'");
}

TEST_CASE("one subnormal coordinate in an ordinary mesh is read as it is") {
  TempDir tmp;
  auto m = msh("");
  m.replace(m.find("5 1 1 1"), 7, "5 1 1 1e-310");
  const auto mp = write_file(tmp / "sub.msh", m);
  const SimplexMesh mesh = read_msh(mp, 3);
  CHECK(mesh.vertices(4, 2) == 1e-310);
  auto o = planar_obj("");
  o.replace(o.find("v 0 1 0"), 7, "v 1e-310 1 0");
  CHECK(read_planar_obj(write_file(tmp / "sub.obj", o)).vertices(2, 0) == 1e-310);
}

TEST_CASE("element volumes that underflow below the smallest normal double are refused naming the element") {
  TempDir tmp;
  // 1e-105: volumes 1.67e-316 (subnormal) used to be read, and deform / uv then met infinite
  // energies; 1e-155: volumes 0, used to be called "degenerate" against a tolerance of 0.
  const auto m105 = write_file(tmp / "tiny105.msh", msh("e-105"));
  check_line_error(mesh_error_of([&] { read_msh(m105, 3); }), m105, 14,
                   "tetrahedron 0 (0-based) has a volume of 1.66667e-316, below the smallest normal double "
                   "(2.22507e-308): its coordinates (bbox diagonal 1.73205e-105) are too small for double precision "
                   "(expected element volumes of at least 2.22507e-308 (scale the mesh up), or "
                   "ReadOptions::allow_degenerate)");
  const auto m155 = write_file(tmp / "tiny155.msh", msh("e-155"));
  check_line_error(mesh_error_of([&] { read_msh(m155, 3); }), m155, 14,
                   "tetrahedron 0 (0-based) has a volume of 0, below the smallest normal double");
  const auto n105 = write_file(tmp / "tiny.node", node_file("e-105"));
  const auto e105 = write_file(tmp / "tiny.ele", kEle);
  check_line_error(mesh_error_of([&] { read_tetgen(n105); }), e105, 2,
                   "tetrahedron 0 (0-based) has a volume of 1.66667e-316, below the smallest normal double");
  const auto n310 = write_file(tmp / "sub.node", node_file("e-310"));
  write_file(tmp / "sub.ele", kEle);
  check_line_error(mesh_error_of([&] { read_tetgen(n310); }), tmp / "sub.ele", 2,
                   "has a volume of 0, below the smallest normal double (2.22507e-308): its coordinates (bbox "
                   "diagonal 1.73205e-310)");
  // Planar OBJ (2D elements) and surfaces (OBJ, OFF): areas of 5.6e-312.
  const auto o155 = write_file(tmp / "tiny155.obj", planar_obj("e-155"));
  check_line_error(mesh_error_of([&] { read_planar_obj(o155); }), o155, 5,
                   "triangle 0 (0-based) has an area of 5e-311, below the smallest normal double");
  check_line_error(mesh_error_of([&] { read_obj_surface(o155); }), o155, 5,
                   "face 0 (0-based) has an area of 5e-311, below the smallest normal double (2.22507e-308): its "
                   "coordinates (bbox diagonal 1.41421e-155) are too small for double precision (expected face "
                   "areas of at least 2.22507e-308 (scale the mesh up), or ReadOptions::allow_degenerate)");
  const auto f155 = write_file(tmp / "tiny155.off", off("e-155"));
  check_line_error(mesh_error_of([&] { read_off_surface(f155); }), f155, 7,
                   "face 0 (0-based) has an area of 5e-311, below the smallest normal double");
  // The caller may accept them, as any degenerate element.
  ReadOptions allow;
  allow.allow_degenerate = true;
  CHECK(read_msh(m105, 3, allow).elements.rows() == 2);
  CHECK(read_planar_obj(o155, allow).elements.rows() == 2);
  // In memory: the same check, by element index.
  SimplexMesh mesh = read_msh(write_file(tmp / "unit.msh", msh("")), 3);
  mesh.vertices *= 1e-105;
  CHECK(mesh_error_of([&] { validate(mesh, {}, "scaled"); })
            .rfind("scaled: tetrahedron 0 (0-based) has a volume of 1.66667e-316, below", 0) == 0);
}

TEST_CASE("element measures that overflow are refused naming the element, not called degenerate") {
  TempDir tmp;
  const auto m120 = write_file(tmp / "big120.msh", msh("e120"));
  check_line_error(mesh_error_of([&] { read_msh(m120, 3); }), m120, 14,
                   "tetrahedron 0 (0-based) has a volume that overflows (inf): its coordinates are too large for "
                   "double precision (expected element volumes below 1.8e308 (scale the mesh down))");
  const auto n308 = write_file(tmp / "big.node", node_file("e308"));
  const auto e308 = write_file(tmp / "big.ele", kEle);
  check_line_error(mesh_error_of([&] { read_tetgen(n308); }), e308, 2,
                   "tetrahedron 0 (0-based) has a volume that overflows (inf)");
  const auto o155 = write_file(tmp / "big155.obj", planar_obj("e155"));
  check_line_error(mesh_error_of([&] { read_planar_obj(o155); }), o155, 5,
                   "triangle 0 (0-based) has an area that overflows (inf)");
  const auto f155 = write_file(tmp / "big155.off", off("e155"));
  check_line_error(mesh_error_of([&] { read_off_surface(f155); }), f155, 7,
                   "face 0 (0-based) has an area that overflows (inf): its coordinates are too large");
  // Coordinates whose differences overflow: the file as a whole, naming the axis and vertices.
  auto m = msh("");
  m.replace(m.find("1 0 0 0"), 7, "1 -1e308 0 0");
  m.replace(m.find("2 1 0 0"), 7, "2 1e308 0 0");
  const auto span = write_file(tmp / "span.msh", m);
  CHECK(mesh_error_of([&] { read_msh(span, 3); }) ==
        span.string() +
            ": the coordinates span more than the largest double along x (from vertex 0 (0-based) at -1e+308 to "
            "vertex 1 at 1e+308): coordinate differences overflow (expected coordinate differences below 1.8e308 "
            "(scale the mesh down))");
}

TEST_CASE("small and large meshes whose measures are normal doubles read as before, with their measures exact") {
  TempDir tmp;
  for (const char* e : {"e-100", "e-60", "e60", "e100"}) {
    CAPTURE(e);
    const SimplexMesh m = read_msh(write_file(tmp / "m.msh", msh(e)), 3);
    const double s = std::stod(std::string("1") + e);
    CHECK(signed_measure(m, 0) == doctest::Approx(s * s * s / 6.0));
  }
  // Surfaces at 1e-105 and 1e100: the area of a face is computed without squaring its cross
  // product's size, which under- or overflows (1e-105: the faces used to be "degenerate: area 0").
  for (const char* e : {"e-105", "e100", "e150"}) {
    CAPTURE(e);
    CHECK(read_off_surface(write_file(tmp / "m.off", off(e))).faces.rows() == 2);
    CHECK(read_obj_surface(write_file(tmp / "m.obj", planar_obj(e))).faces.rows() == 2);
    CHECK(read_planar_obj(write_file(tmp / "m.obj", planar_obj(e))).elements.rows() == 2);
  }
  // The degeneracy rule is relative to the bounding box at every scale: a sliver of relative
  // area 1e-20 is degenerate at 1e-150 as at 1.
  for (const char* e : {"", "e-150"}) {
    CAPTURE(e);
    const std::string o = "v 0 0 0\nv " + coord(1, e) + " 0 0\nv 0 " + coord(1, e) + " 0\nv " + coord(2, e) + " " +
                          std::string(*e ? "1e-170" : "1e-20") + " 0\nf 1 2 3\nf 1 4 2\n";
    const auto p = write_file(tmp / "sliver.obj", o);
    check_line_error(mesh_error_of([&] { read_obj_surface(p); }), p, 6, "face 1 (0-based) is degenerate: area ");
  }
}
