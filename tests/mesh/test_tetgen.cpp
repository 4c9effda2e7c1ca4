// TetGen .node/.ele: round trips, hand-written files with attributes, markers, comments and
// 10-node tets, Triangle-style 2D files, and malformed files.

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/tetgen.hpp>

using namespace dd_opt::mesh;
using mesh_test::check_line_error;
using mesh_test::join_lines;
using mesh_test::mesh_error_of;
using mesh_test::TempDir;
using mesh_test::write_file;

TEST_CASE("tetgen: round trip of a real mesh, 1- and 0-based") {
  TempDir tmp;
  const SimplexMesh ref = read_msh(mesh_test::project_data_dir() / "bunny5K.msh", 3);
  for (int base : {1, 0}) {
    CAPTURE(base);
    const auto stem = tmp / ("bunny" + std::to_string(base));
    write_tetgen(stem, ref, base);
    for (const char* ext : {"", ".node", ".ele"}) {
      std::filesystem::path p = stem;
      p += ext;
      const SimplexMesh m = read_tetgen(p);
      CHECK(m.dim == 3);
      CHECK(m.vertices == ref.vertices);
      CHECK(m.elements == ref.elements);
    }
  }
}

TEST_CASE("tetgen: attributes, boundary markers, comments, 10-node tets") {
  TempDir tmp;
  write_file(tmp / "a.node", join_lines({"# TetGen output", "5  3  2  1", "1  0 0 0   0.5 7  1  # a comment",
                                         "2  1 0 0   0.5 7  1", "", "3  0 1 0   0.5 7  0", "4  0 0 1   0.5 7  1",
                                         "5  1 1 1   0.5 7  1", "# end"}));
  write_file(tmp / "a.ele", join_lines({"2 10 1", "1  1 2 3 4  5 5 5 5 5 5  -1", "2  2 5 3 4  1 1 1 1 1 1  2.5"}));
  const SimplexMesh m = read_tetgen(tmp / "a");
  REQUIRE(m.vertices.rows() == 5);
  CHECK(m.vertices.row(4) == Eigen::RowVector3d(1, 1, 1));
  REQUIRE(m.elements.rows() == 2);
  CHECK(m.elements.row(0) == Eigen::RowVector4i(0, 1, 2, 3));
  CHECK(m.elements.row(1) == Eigen::RowVector4i(1, 4, 2, 3));
}

TEST_CASE("tetgen: Triangle-style 2D .node/.ele") {
  TempDir tmp;
  write_file(tmp / "t.node", join_lines({"4 2 0 0", "0 0 0", "1 1 0", "2 1 1", "3 0 1"}));
  write_file(tmp / "t.ele", join_lines({"2 3 0", "0 0 1 2", "1 0 2 3"}));
  const SimplexMesh m = read_tetgen(tmp / "t.ele");
  CHECK(m.dim == 2);
  CHECK(m.vertices.cols() == 2);
  CHECK(m.elements.rows() == 2);
  CHECK(m.elements.row(1) == Eigen::RowVector3i(0, 2, 3));
  TempDir tmp2;
  write_tetgen(tmp2 / "copy", m, 0);
  const SimplexMesh back = read_tetgen(tmp2 / "copy");
  CHECK(back.vertices == m.vertices);
  CHECK(back.elements == m.elements);
}

TEST_CASE("tetgen: malformed files name the file and line") {
  TempDir tmp;
  const std::vector<std::string> node = {"5 3 0 0", "1 0 0 0", "2 1 0 0", "3 0 1 0", "4 0 0 1", "5 1 1 1"};
  const std::vector<std::string> ele = {"2 4 0", "1 1 2 3 4", "2 2 5 3 4"};
  auto run = [&](const std::vector<std::string>& n, const std::vector<std::string>& e, bool node_error, int line,
                 const std::string& fragment) {
    write_file(tmp / "m.node", join_lines(n));
    write_file(tmp / "m.ele", join_lines(e));
    const std::string msg = mesh_error_of([&] { read_tetgen(tmp / "m"); });
    check_line_error(msg, tmp / (node_error ? "m.node" : "m.ele"), line, fragment);
  };
  auto with = [](std::vector<std::string> l, int line, std::string text) {
    l[static_cast<std::size_t>(line - 1)] = std::move(text);
    return l;
  };
  {
    write_file(tmp / "m.node", join_lines(node));
    write_file(tmp / "m.ele", join_lines(ele));
    CHECK(read_tetgen(tmp / "m").elements.rows() == 2);
  }
  SUBCASE("point numbering not consecutive") { run(with(node, 4, "7 0 1 0"), ele, true, 4, "point index 7 (expected 3"); }
  SUBCASE("first index neither 0 nor 1") { run(with(node, 2, "2 0 0 0"), ele, true, 2, "point index 2 (expected 0 or 1"); }
  SUBCASE("too few coordinates") { run(with(node, 3, "2 1 0"), ele, true, 3, "line ends early (expected z coordinate)"); }
  SUBCASE("extra column not announced") {
    run(with(node, 3, "2 1 0 0 9"), ele, true, 3, "unexpected '9' after the point's coordinates");
  }
  SUBCASE("NaN coordinate") { run(with(node, 5, "4 0 nan 1"), ele, true, 5, "non-finite coordinate 'nan'"); }
  SUBCASE("truncated .node") {
    auto n = node;
    n.resize(4);
    run(n, ele, true, 5, "file ends after 3 of the 5 points announced");
  }
  SUBCASE("more points than announced") {
    auto n = node;
    n.push_back("6 2 2 2");
    run(n, ele, true, 7, "unexpected '6' after the 5 points announced");
  }
  SUBCASE("vertex index out of range") {
    run(node, with(ele, 3, "2 2 6 3 4"), false, 3, "vertex index 6 out of range (expected an index from 1 to 5");
  }
  SUBCASE("0-based index in a 1-based file") {
    run(node, with(ele, 2, "1 0 2 3 4"), false, 2, "vertex index 0 out of range");
  }
  SUBCASE("bad nodes-per-element") { run(node, with(ele, 1, "2 5 0"), false, 1, "5 nodes per element"); }
  SUBCASE("inverted tet") { run(node, with(ele, 3, "2 5 2 3 4"), false, 3, "tetrahedron 1 (0-based) is inverted"); }
  SUBCASE("degenerate tet") {
    run(with(node, 6, "5 0.5 0.5 0"), ele, false, 3, "tetrahedron 1 (0-based) is degenerate");
  }
  SUBCASE("repeated vertex") { run(node, with(ele, 2, "1 1 2 1 4"), false, 2, "repeats vertex 0"); }
  SUBCASE("element count too large") {
    run(node, with(ele, 1, "3 4 0"), false, 4, "file ends after 2 of the 3 elements announced");
  }
  SUBCASE("missing .ele") {
    write_file(tmp / "lonely.node", join_lines(node));
    const std::string msg = mesh_error_of([&] { read_tetgen(tmp / "lonely.node"); });
    CHECK(msg.rfind((tmp / "lonely.ele").string() + ": cannot open", 0) == 0);
  }
}
