// OBJ / OFF surfaces, planar OBJ meshes and the OBJ writers.

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/obj.hpp>

using namespace dd_opt::mesh;
using mesh_test::check_line_error;
using mesh_test::join_lines;
using mesh_test::mesh_error_of;
using mesh_test::TempDir;
using mesh_test::write_file;

namespace {

const std::vector<std::string> kObj = {
    "# a comment",                 // 1
    "mtllib scene.mtl",            // 2
    "o thing",                     // 3
    "v 0 0 0",                     // 4
    "v 1 0 0 1.0",                 // 5: with w
    "v 0 1 0",                     // 6
    "v 1 1 0.5 0.1 0.2 0.3",       // 7: with colour
    "vt 0 0",                      // 8
    "vt 1 0",                      // 9
    "vt 0 1",                      // 10
    "vn 0 0 1",                    // 11
    "g group",                     // 12
    "usemtl red",                  // 13
    "s off",                       // 14
    "f 1 2 3",                     // 15
    "f 2/2 4/1 3/3",               // 16
    "f 1/1/1 2/2/1 4/3/1",         // 17
    "f 1//1 4//1 3//1   # trailing comment",  // 18
    "f -4 -3 -1",                  // 19: relative
    "l 1 2",                       // 20
};

}  // namespace

TEST_CASE("obj: every face form, relative indices, ignored statements") {
  TempDir tmp;
  const auto path = write_file(tmp / "forms.obj", join_lines(kObj));
  const SurfaceMesh m = read_obj_surface(path);
  REQUIRE(m.vertices.rows() == 4);
  CHECK(m.vertices.row(3) == Eigen::RowVector3d(1, 1, 0.5));
  REQUIRE(m.faces.rows() == 5);
  CHECK(m.faces.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.faces.row(1) == Eigen::RowVector3i(1, 3, 2));
  CHECK(m.faces.row(2) == Eigen::RowVector3i(0, 1, 3));
  CHECK(m.faces.row(3) == Eigen::RowVector3i(0, 3, 2));
  CHECK(m.faces.row(4) == Eigen::RowVector3i(0, 1, 3));
  CHECK(read_surface(path).faces == m.faces);
}

TEST_CASE("obj: malformed files name the line") {
  TempDir tmp;
  auto check = [&](std::vector<std::string> lines, int line, const std::string& fragment) {
    const auto path = write_file(tmp / "bad.obj", join_lines(lines));
    check_line_error(mesh_error_of([&] { read_obj_surface(path); }), path, line, fragment);
  };
  auto with = [](std::vector<std::string> l, int line, std::string text) {
    l[static_cast<std::size_t>(line - 1)] = std::move(text);
    return l;
  };
  SUBCASE("polygon") { check(with(kObj, 16, "f 1 2 4 3"), 16, "polygon face with 4 vertices (expected a triangle"); }
  SUBCASE("two vertices") { check(with(kObj, 15, "f 1 2"), 15, "face with 2 vertices"); }
  SUBCASE("index out of range") { check(with(kObj, 15, "f 1 2 9"), 15, "uses vertex 8 (0-based), out of range"); }
  SUBCASE("index 0") { check(with(kObj, 15, "f 0 1 2"), 15, "vertex index 0"); }
  SUBCASE("relative index before the first vertex") { check(with(kObj, 19, "f -5 -3 -1"), 19, "relative index -5"); }
  SUBCASE("bad face token") { check(with(kObj, 17, "f 1/a 2 3"), 17, "bad face vertex '1/a'"); }
  SUBCASE("bad face token with empty index") { check(with(kObj, 17, "f 1/ 2 3"), 17, "bad face vertex '1/'"); }
  SUBCASE("NaN coordinate") { check(with(kObj, 6, "v 0 nan 0"), 6, "non-finite coordinate 'nan'"); }
  SUBCASE("missing coordinate") { check(with(kObj, 6, "v 0 1"), 6, "line ends early (expected z coordinate)"); }
  SUBCASE("unknown statement") { check(with(kObj, 14, "curv 0 1 2"), 14, "unknown OBJ statement 'curv'"); }
  SUBCASE("degenerate face") { check(with(kObj, 15, "f 1 2 1"), 15, "face 0 (0-based) repeats a vertex"); }
  SUBCASE("zero-area face") {
    auto l = kObj;
    l.push_back("v 2 0 0");  // line 21, collinear with vertices 1 and 2
    l.push_back("f 1 2 5");  // line 22
    check(l, 22, "face 5 (0-based) is degenerate: area 0");
    const auto path = write_file(tmp / "flat.obj", join_lines(l));
    ReadOptions allow;
    allow.allow_degenerate = true;
    CHECK(read_obj_surface(path, allow).faces.rows() == 6);
  }
  SUBCASE("no faces") {
    const auto path = write_file(tmp / "nofaces.obj", "v 0 0 0\n");
    CHECK(mesh_error_of([&] { read_obj_surface(path); }).rfind(path.string() + ": no faces", 0) == 0);
  }
}

TEST_CASE("planar obj: z must be 0, triangles counter-clockwise") {
  TempDir tmp;
  const std::vector<std::string> planar = {"v 0 0 0", "v 1 0 0", "v 0 1 0", "v 1 1 0", "f 1 2 3", "f 2 4 3"};
  const auto ok = write_file(tmp / "ok.obj", join_lines(planar));
  const SimplexMesh m = read_planar_obj(ok);
  CHECK(m.dim == 2);
  CHECK(m.vertices.cols() == 2);
  CHECK(m.elements.rows() == 2);
  CHECK(signed_measure(m, 0) == doctest::Approx(0.5));

  auto bad = planar;
  bad[3] = "v 1 1 1e-9";
  const auto zpath = write_file(tmp / "z.obj", join_lines(bad));
  check_line_error(mesh_error_of([&] { read_planar_obj(zpath); }), zpath, 4,
                   "vertex 4 (1-based) has z = 1e-09 (expected z = 0 in a planar OBJ mesh)");
  CHECK(read_obj_surface(zpath).vertices(3, 2) == 1e-9);  // fine as a surface

  auto cw = planar;
  cw[5] = "f 2 3 4";
  const auto cwpath = write_file(tmp / "cw.obj", join_lines(cw));
  check_line_error(mesh_error_of([&] { read_planar_obj(cwpath); }), cwpath, 6, "triangle 1 (0-based) is inverted");
  ReadOptions allow;
  allow.allow_inverted = true;
  CHECK(read_planar_obj(cwpath, allow).elements.rows() == 2);

  auto poly = planar;
  poly[4] = "f 1 2 4 3";
  const auto ppath = write_file(tmp / "poly.obj", join_lines(poly));
  check_line_error(mesh_error_of([&] { read_planar_obj(ppath); }), ppath, 5, "polygon face with 4 vertices");
}

TEST_CASE("off: comments, colours, counts on the header line, malformed files") {
  TempDir tmp;
  const std::vector<std::string> off = {"OFF", "# comment", "4 3 0", "0 0 0", "1 0 0  # x", "0 1 0", "",
                                        "0 0 1", "3 0 1 2", "3 0 1 3 255 0 0", "3 0 3 2 0.5 0.5 0.5 1"};
  const auto path = write_file(tmp / "m.off", join_lines(off));
  const SurfaceMesh m = read_off_surface(path);
  CHECK(m.vertices.rows() == 4);
  REQUIRE(m.faces.rows() == 3);
  CHECK(m.faces.row(2) == Eigen::RowVector3i(0, 3, 2));
  CHECK(read_surface(path).faces == m.faces);

  const auto inline_counts = write_file(tmp / "inline.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  CHECK(read_off_surface(inline_counts).faces.rows() == 1);

  auto check = [&](std::vector<std::string> lines, int line, const std::string& fragment) {
    const auto p = write_file(tmp / "bad.off", join_lines(lines));
    check_line_error(mesh_error_of([&] { read_off_surface(p); }), p, line, fragment);
  };
  auto with = [](std::vector<std::string> l, int line, std::string text) {
    l[static_cast<std::size_t>(line - 1)] = std::move(text);
    return l;
  };
  SUBCASE("quad") { check(with(off, 10, "4 0 1 3 2"), 10, "face with 4 vertices"); }
  SUBCASE("index out of range") { check(with(off, 9, "3 0 1 4"), 9, "vertex index 4 out of range"); }
  SUBCASE("truncated") {
    auto l = off;
    l.resize(9);
    check(l, 10, "file ends after 1 of the 3 faces announced");
  }
  SUBCASE("extra data") {
    auto l = off;
    l.push_back("3 1 2 3");
    check(l, 12, "unexpected '3' after the 3 faces announced");
  }
  SUBCASE("missing header") { check(with(off, 1, "OBJ"), 1, "missing OFF header"); }
  SUBCASE("NaN") { check(with(off, 6, "0 nan 0"), 6, "non-finite coordinate 'nan'"); }
  SUBCASE("degenerate face") {
    check(with(with(off, 8, "0.5 0.5 0"), 9, "3 1 2 3"), 9, "face 0 (0-based) is degenerate");
  }
  SUBCASE("unknown extension") {
    const auto p = write_file(tmp / "m.ply", "ply\n");
    CHECK(mesh_error_of([&] { read_surface(p); }).find("m.ply: unknown surface extension '.ply'") != std::string::npos);
  }
}

TEST_CASE("write_obj: 2D and 3D vertices, UVs, atomic replace") {
  TempDir tmp;
  Eigen::MatrixXd v2(4, 2);
  v2 << 0, 0, 1, 0, 0, 1, 1, 1;
  Eigen::MatrixXi f(2, 3);
  f << 0, 1, 2, 1, 3, 2;
  const auto p = tmp / "flat.obj";
  write_obj(p, v2, f);
  const SimplexMesh m = read_planar_obj(p);
  CHECK(m.vertices == v2);
  CHECK(m.elements == f);

  Eigen::MatrixXd uv = v2 * 0.5;
  const auto puv = tmp / "uv.obj";
  write_obj(puv, v2, f, uv);
  const std::string text = mesh_test::read_text(puv);
  CHECK(text.find("vt 0.5 0.5\n") != std::string::npos);
  CHECK(text.find("f 1/1 2/2 3/3\n") != std::string::npos);
  CHECK(read_obj_surface(puv).faces == f);

  // Writing again replaces the file and leaves no temporary behind.
  write_obj(p, v2 * 2.0, f);
  CHECK(read_planar_obj(p).vertices == v2 * 2.0);
  CHECK_FALSE(std::filesystem::exists(tmp / "flat.obj.tmp"));
  // A folder that does not exist: a MeshError naming the file, and nothing left behind.
  const auto nowhere = tmp / "no" / "such" / "dir.obj";
  CHECK(mesh_error_of([&] { write_obj(nowhere, v2, f); }).rfind(nowhere.string() + ": cannot create", 0) == 0);
  CHECK_THROWS_AS(write_obj(p, v2, f, Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

TEST_CASE("write_surface_obj writes the outward boundary of a tet mesh") {
  TempDir tmp;
  Eigen::MatrixXd v(5, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 5, 5, 5;  // vertex 4 unused
  Eigen::MatrixXi t(1, 4);
  t << 0, 1, 2, 3;
  write_surface_obj(tmp / "c.obj", v, t);
  const SurfaceMesh c = read_obj_surface(tmp / "c.obj");
  CHECK(c.vertices.rows() == 4);
  CHECK(c.faces.rows() == 4);
  CHECK(mesh_test::enclosed_volume(c.vertices, c.faces) == doctest::Approx(1.0 / 6.0));
  write_surface_obj(tmp / "k.obj", v, t, false);
  const SurfaceMesh k = read_obj_surface(tmp / "k.obj");
  CHECK(k.vertices == v);
  CHECK(k.faces == boundary_faces(t));
}
