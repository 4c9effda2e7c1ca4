// gmsh MSH reader and writer: hand-written files of each version, binary round trips, and
// every malformed case, with the file and line (or byte offset) the error must name.

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/obj.hpp>
#include <dd_opt/mesh/tetgen.hpp>

#include <cstring>

using namespace dd_opt::mesh;
using mesh_test::check_byte_error;
using mesh_test::check_line_error;
using mesh_test::join_lines;
using mesh_test::mesh_error_of;
using mesh_test::TempDir;
using mesh_test::write_file;

namespace {

Eigen::MatrixXi rows(std::initializer_list<std::initializer_list<int>> r) {
  Eigen::MatrixXi m(static_cast<Eigen::Index>(r.size()), static_cast<Eigen::Index>(r.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& row : r) {
    Eigen::Index j = 0;
    for (int v : row) m(i, j++) = v;
    ++i;
  }
  return m;
}

// The same 5 points in every hand-written file, listed in this order (their tags differ).
Eigen::MatrixXd five_points() {
  Eigen::MatrixXd v(5, 3);
  v << 0, 0, 0,  //
      1, 0, 0,   //
      0, 1, 0,   //
      0, 0, 1,   //
      1, 1, 1;
  return v;
}

// A small valid MSH 2.2 ASCII file: 5 nodes, 2 positive tets. Line i + 1 is lines[i].
std::vector<std::string> small_v2() {
  return {"$MeshFormat",      "2.2 0 8",          "$EndMeshFormat",
          "$Nodes",           "5",                "1 0 0 0",
          "2 1 0 0",          "3 0 1 0",          "4 0 0 1",
          "5 1 1 1",          "$EndNodes",        "$Elements",
          "2",                "1 4 2 1 1 1 2 3 4", "2 4 2 1 1 2 5 3 4",
          "$EndElements"};
}

// A small valid MSH 4.1 ASCII file: same mesh.
std::vector<std::string> small_v41() {
  return {"$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$Entities", "0 0 0 1", "1 0 0 0 1 1 1 0 0",
          "$EndEntities", "$Nodes", "1 5 1 5", "3 1 0 5", "1", "2", "3", "4", "5", "0 0 0", "1 0 0",
          "0 1 0", "0 0 1", "1 1 1", "$EndNodes", "$Elements", "1 2 1 2", "3 1 4 2", "1 1 2 3 4",
          "2 2 5 3 4", "$EndElements"};
}

SimplexMesh bunny() { return read_msh(mesh_test::project_data_dir() / "bunny5K.msh", 3); }

}  // namespace

TEST_CASE("msh 2.2 ASCII: mixed element types, physical names, non-contiguous tags, unreferenced node") {
  TempDir tmp;
  const auto path = write_file(tmp / "mixed22.msh", join_lines({
      "$MeshFormat", "2.2 0 8", "$EndMeshFormat",
      "$PhysicalNames", "2", "2 1 \"skin\"", "3 2 \"body\"", "$EndPhysicalNames",
      "$Nodes", "6",
      "10 0 0 0", "20 1 0 0", "55 5 5 5", "30 0 1 0", "7 0 0 1", "99 1 1 1",
      "$EndNodes",
      "$Elements", "6",
      "1 15 2 0 1 10",              // point
      "2 1 2 0 1 10 20",            // line
      "3 2 2 1 1 10 20 30",         // triangle
      "4 4 2 2 1 10 20 30 7",       // tet
      "5 3 3 0 1 4 10 20 99 30",    // quad with 3 tags
      "6 4 2 2 1 20 99 30 7",       // tet
      "$EndElements",
      "$Comments", "anything, even $Nodes", "$EndComments"}));
  const SimplexMesh m = read_msh(path, 3);
  CHECK(m.dim == 3);
  REQUIRE(m.vertices.rows() == 6);  // the unreferenced node (tag 55) is kept, in file order
  CHECK(m.vertices.row(2) == Eigen::RowVector3d(5, 5, 5));
  CHECK(m.vertices.row(5) == Eigen::RowVector3d(1, 1, 1));
  CHECK(m.elements == rows({{0, 1, 3, 4}, {1, 5, 3, 4}}));

  const SimplexMesh t = read_msh(path, 2);
  CHECK(t.dim == 2);
  REQUIRE(t.vertices.cols() == 2);
  CHECK(t.vertices.rows() == 6);
  CHECK(t.vertices.row(3) == Eigen::RowVector2d(0, 1));
  CHECK(t.elements == rows({{0, 1, 3}}));
}

TEST_CASE("msh 4.0 ASCII: entities with point boxes, several node and element blocks, parametric nodes") {
  TempDir tmp;
  const auto path = write_file(tmp / "blocks40.msh", join_lines({
      "$MeshFormat", "4 0 8", "$EndMeshFormat",
      "$Entities", "1 1 1 1",
      "5 0 0 0 0 0 0 1 3",          // point: tag, 6-value box, 1 physical
      "2 0 0 0 1 0 0 0 2 5 -5",     // curve: box, 0 physicals, 2 bounding points
      "3 0 0 0 1 1 0 1 1 1 2",      // surface
      "4 0 0 0 1 1 1 1 2 1 3",      // volume
      "$EndEntities",
      "$Nodes", "3 5",
      "5 0 0 1", "100 0 0 0",
      "2 1 1 1", "200 1 0 0 0.5",   // parametric node on a curve: one u value
      "4 3 0 3", "300 0 1 0", "400 0 0 1", "500 1 1 1",
      "$EndNodes",
      "$Elements", "4 6",
      "5 0 15 1", "1 100",
      "3 2 2 1", "2 100 200 300",
      "4 3 4 2", "3 100 200 300 400", "4 200 500 300 400",
      "4 3 7 2", "5 100 200 500 300 400", "6 100 200 500 300 400",  // pyramids, skipped
      "$EndElements"}));
  const SimplexMesh m = read_msh(path, 3);
  CHECK(m.vertices == five_points());
  CHECK(m.elements == rows({{0, 1, 2, 3}, {1, 4, 2, 3}}));
  CHECK(read_msh(path, 2).elements == rows({{0, 1, 2}}));
}

TEST_CASE("msh 4.1 ASCII: entities, partitioned entities, periodic and node data sections, huge sparse tags") {
  TempDir tmp;
  const auto path = write_file(tmp / "blocks41.msh", join_lines({
      "$MeshFormat", "4.1 0 8", "$EndMeshFormat",
      "$PhysicalNames", "1", "3 1 \"body\"", "$EndPhysicalNames",
      "$Entities", "2 0 1 1",
      "1 0 0 0 0",                  // point: tag, X Y Z, 0 physicals
      "2 1 1 1 1 7",                // point with a physical
      "1 0 0 0 1 1 0 0 2 1 2",      // surface: box, 0 physicals, 2 bounding curves
      "1 0 0 0 1 1 1 1 1 1 1",      // volume
      "$EndEntities",
      "$PartitionedEntities", "1", "0", "$EndPartitionedEntities",
      "$Nodes", "3 5 2 9000000000",
      "0 1 0 1", "9000000000", "0 0 0",
      "2 1 1 2", "2", "5000", "1 0 0 0.1 0.2", "0 1 0 0.3 0.4",  // parametric: u v per node
      "3 1 0 2", "70", "6", "0 0 1", "1 1 1",
      "$EndNodes",
      "$Elements", "3 4 1 4",
      "2 1 3 1", "1 9000000000 2 6 5000",
      "2 1 2 1", "2 9000000000 2 5000",
      "3 1 4 2", "3 9000000000 2 5000 70", "4 2 6 5000 70",
      "$EndElements",
      "$Periodic", "1", "2 1 1", "16 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1", "1", "5000 2", "$EndPeriodic",
      "$NodeData", "1", "\"temp\"", "1", "0.0", "3", "0", "1", "2", "2 1.0", "6 2.0", "$EndNodeData"}));
  const SimplexMesh m = read_msh(path, 3);
  CHECK(m.vertices == five_points());
  CHECK(m.elements == rows({{0, 1, 2, 3}, {1, 4, 2, 3}}));
  const SimplexMesh t = read_msh(path, 2);
  CHECK(t.elements == rows({{0, 1, 2}}));
  CHECK(t.vertices == five_points().leftCols(2));
}

TEST_CASE("msh: every version, ASCII and binary, 4- and 8-byte size_t, reads back the same mesh") {
  TempDir tmp;
  const SimplexMesh ref = bunny();
  REQUIRE(ref.vertices.rows() == 4670);
  struct Case {
    MshVersion version;
    bool binary;
    int size_bytes;
    const char* name;
  };
  const Case cases[] = {{MshVersion::v2_2, false, 8, "v22a.msh"}, {MshVersion::v2_2, true, 8, "v22b.msh"},
                        {MshVersion::v4_0, false, 8, "v40a.msh"}, {MshVersion::v4_0, true, 8, "v40b.msh"},
                        {MshVersion::v4_0, true, 4, "v40b4.msh"}, {MshVersion::v4_1, false, 8, "v41a.msh"},
                        {MshVersion::v4_1, true, 8, "v41b.msh"},  {MshVersion::v4_1, true, 4, "v41b4.msh"}};
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const auto path = tmp / c.name;
    write_msh(path, ref, c.version, c.binary, c.size_bytes);
    CHECK_FALSE(std::filesystem::exists(tmp / (std::string(c.name) + ".tmp")));
    const SimplexMesh m = read_msh(path, 3);
    CHECK(m.dim == 3);
    CHECK(m.vertices == ref.vertices);  // exact: shortest round-trip text or raw doubles
    CHECK(m.elements == ref.elements);
  }

  // A planar triangle mesh through every version too.
  const SimplexMesh gecko = read_planar_obj(mesh_test::project_data_dir() / "gecko.obj");
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const auto path = tmp / (std::string("2d_") + c.name);
    write_msh(path, gecko, c.version, c.binary, c.size_bytes);
    const SimplexMesh m = read_msh(path, 2);
    CHECK(m.vertices == gecko.vertices);
    CHECK(m.elements == gecko.elements);
  }
}

TEST_CASE("msh binary: opposite byte order is read") {
  // A big-endian (on a little-endian machine: byte-swapped) MSH 2.2 file built by hand.
  std::string s = "$MeshFormat\n2.2 1 8\n";
  auto put_i32 = [&](std::int32_t v) {
    char b[4];
    std::memcpy(b, &v, 4);
    for (int i = 3; i >= 0; --i) s += b[i];
  };
  auto put_f64 = [&](double v) {
    char b[8];
    std::memcpy(b, &v, 8);
    for (int i = 7; i >= 0; --i) s += b[i];
  };
  put_i32(1);
  s += "\n$EndMeshFormat\n$Nodes\n5\n";
  const Eigen::MatrixXd p = five_points();
  const int tags[5] = {11, 12, 13, 14, 15};
  for (int i = 0; i < 5; ++i) {
    put_i32(tags[i]);
    for (int j = 0; j < 3; ++j) put_f64(p(i, j));
  }
  s += "\n$EndNodes\n$Elements\n2\n";
  put_i32(4), put_i32(2), put_i32(1);
  const int tets[2][4] = {{11, 12, 13, 14}, {12, 15, 13, 14}};
  for (int e = 0; e < 2; ++e) {
    put_i32(e + 1), put_i32(7);
    for (int v : tets[e]) put_i32(v);
  }
  s += "\n$EndElements\n";
  TempDir tmp;
  const auto path = write_file(tmp / "swapped.msh", s);
  const SimplexMesh m = read_msh(path, 3);
  CHECK(m.vertices == p);
  CHECK(m.elements == rows({{0, 1, 2, 3}, {1, 4, 2, 3}}));
}

TEST_CASE("msh ASCII malformed: each error names the file and the offending line") {
  TempDir tmp;
  auto check = [&](std::vector<std::string> lines, int line, const std::string& fragment, int dim = 3) {
    const auto path = write_file(tmp / "bad.msh", join_lines(lines));
    const std::string msg = mesh_error_of([&] { read_msh(path, dim); });
    check_line_error(msg, path, line, fragment);
  };
  auto with = [](std::vector<std::string> l, int line, std::string text) {
    l[static_cast<std::size_t>(line - 1)] = std::move(text);
    return l;
  };

  // The templates themselves are valid.
  {
    const auto p22 = write_file(tmp / "ok22.msh", join_lines(small_v2()));
    const auto p41 = write_file(tmp / "ok41.msh", join_lines(small_v41()));
    CHECK(read_msh(p22, 3).elements == rows({{0, 1, 2, 3}, {1, 4, 2, 3}}));
    CHECK(read_msh(p41, 3).elements == rows({{0, 1, 2, 3}, {1, 4, 2, 3}}));
  }

  SUBCASE("truncated file") {
    auto l = small_v2();
    l.resize(8);
    check(l, 9, "file ends after 3 of the 5 nodes announced");
  }
  SUBCASE("node count too large") { check(with(small_v2(), 5, "6"), 11, "section ends after 5 of the 6 nodes"); }
  SUBCASE("node count too small") {
    check(with(small_v2(), 5, "4"), 10, "after the last of the 4 nodes announced (expected $EndNodes)");
  }
  SUBCASE("element count too large") {
    check(with(small_v2(), 13, "3"), 16, "section ends after 2 of the 3 elements");
  }
  SUBCASE("element count too small") {
    check(with(small_v2(), 13, "1"), 15, "after the last of the 1 elements announced (expected $EndElements)");
  }
  SUBCASE("node tag out of range") {
    check(with(small_v2(), 15, "2 4 2 1 1 2 9 3 4"), 15, "node tag 9, which $Nodes does not define");
  }
  SUBCASE("NaN coordinate") { check(with(small_v2(), 8, "3 nan 1 0"), 8, "non-finite coordinate 'nan'"); }
  SUBCASE("infinite coordinate") { check(with(small_v2(), 9, "4 0 0 -inf"), 9, "non-finite coordinate '-inf'"); }
  SUBCASE("not a number") { check(with(small_v2(), 6, "1 0 x 0"), 6, "'x' is not a number"); }
  SUBCASE("inverted tet") {
    const auto l = with(small_v2(), 15, "2 4 2 1 1 5 2 3 4");
    check(l, 15, "tetrahedron 1 (0-based) is inverted");
    const auto path = write_file(tmp / "inverted.msh", join_lines(l));
    ReadOptions allow;
    allow.allow_inverted = true;
    const SimplexMesh m = read_msh(path, 3, allow);
    CHECK(signed_measure(m, 1) < 0);
  }
  SUBCASE("degenerate tet") {
    const auto l = with(small_v2(), 10, "5 0.5 0.5 0");
    check(l, 15, "tetrahedron 1 (0-based) is degenerate");
    const auto path = write_file(tmp / "flat.msh", join_lines(l));
    ReadOptions allow;
    allow.allow_degenerate = true;
    CHECK(read_msh(path, 3, allow).elements.rows() == 2);
  }
  SUBCASE("element repeating a node") {
    check(with(small_v2(), 14, "1 4 2 1 1 1 2 2 4"), 14, "tetrahedron 0 (0-based) repeats vertex 1");
  }
  SUBCASE("known element type with the wrong node count") {
    check(with(small_v2(), 14, "1 4 2 1 1 1 2 3 4 5"), 14, "unexpected '5' after the 4 nodes of a tetrahedron");
    check(with(small_v2(), 14, "1 4 2 1 1 1 2 3"), 14, "line ends early");
    check(with(small_v2(), 14, "1 2 2 1 1 1 2 3 4"), 14, "after the 3 nodes of element type 2");
  }
  SUBCASE("duplicate node tag") { check(with(small_v2(), 7, "1 1 0 0"), 7, "node tag 1 is defined twice"); }
  SUBCASE("unsupported version") { check(with(small_v2(), 2, "3.0 0 8"), 2, "unsupported MSH version '3.0'"); }
  SUBCASE("bad file-type") { check(with(small_v2(), 2, "2.2 2 8"), 2, "file-type 2"); }
  SUBCASE("missing $EndNodes") {
    auto l = small_v2();
    l.erase(l.begin() + 10);
    check(l, 11, "found '$Elements' after the last of the 5 nodes announced");
  }
  SUBCASE("unclosed unknown section") {
    auto l = small_v2();
    l.push_back("$Foo");
    l.push_back("bar");
    check(l, 17, "section $Foo is never closed (expected $EndFoo)");
  }
  SUBCASE("not an MSH file") { check({"hello"}, 1, "not a gmsh MSH file"); }
  SUBCASE("4.1: node blocks do not add up to the header count") {
    check(with(small_v41(), 9, "1 6 1 6"), 21, "the node blocks hold 5 nodes, the $Nodes header announces 6");
  }
  SUBCASE("4.1: node block larger than the header count") {
    check(with(small_v41(), 10, "3 1 0 6"), 10, "node block of 6 nodes exceeds the 5 nodes announced");
  }
  SUBCASE("4.1: element block larger than the header count") {
    check(with(small_v41(), 24, "3 1 4 3"), 24, "element block of 3 elements exceeds the 2 elements announced");
  }
  SUBCASE("4.1: element blocks do not add up to the header count") {
    check(with(small_v41(), 23, "1 3 1 3"), 27, "the element blocks hold 2 elements, the $Elements header announces 3");
  }
  SUBCASE("4.1: too few entities") {
    check(with(small_v41(), 5, "0 0 0 2"), 7, "$Entities ends after 1 of the 2 volume entities announced");
  }
  SUBCASE("4.1: entity line short of its bounding count") {
    check(with(small_v41(), 6, "1 0 0 0 1 1 1 0"), 7, "(expected the number of bounding entities)");
  }
  SUBCASE("4.1: truncated coordinates") {
    auto l = small_v41();
    l.resize(18);
    check(l, 19, "file ends after 3 of the 5 node coordinate lines of the block announced");
  }
  SUBCASE("4.1: tag out of range") {
    check(with(small_v41(), 26, "2 2 5 3 6"), 26, "element uses node tag 6, which $Nodes does not define");
  }
  SUBCASE("4.1: bad entity dimension in a block header") {
    check(with(small_v41(), 24, "4 1 4 2"), 24, "entity dimension 4 (expected 0, 1, 2 or 3)");
  }
}

TEST_CASE("msh: whole-file errors") {
  TempDir tmp;
  // No tets at all: an error, not an empty mesh.
  const auto tri = write_file(tmp / "tri_only.msh", join_lines({"$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$Nodes",
                                                                "3", "1 0 0 0", "2 1 0 0", "3 0 1 0", "$EndNodes",
                                                                "$Elements", "1", "1 2 0 1 2 3", "$EndElements"}));
  const std::string msg = mesh_error_of([&] { read_msh(tri, 3); });
  CHECK(msg.rfind(tri.string() + ": no tetrahedra (element type 4) in the file; it holds 1 of type 2", 0) == 0);
  CHECK(read_msh(tri, 2).elements.rows() == 1);
  // Missing file.
  const std::string missing = mesh_error_of([&] { read_msh(tmp / "missing.msh", 3); });
  CHECK(missing.find("missing.msh: cannot open") != std::string::npos);
  // No $Elements section.
  const auto noel = write_file(tmp / "noel.msh", join_lines({"$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$Nodes", "1",
                                                             "1 0 0 0", "$EndNodes"}));
  CHECK(mesh_error_of([&] { read_msh(noel, 3); }).find("noel.msh: no $Elements section") != std::string::npos);
}

TEST_CASE("msh binary malformed: errors give byte offsets") {
  TempDir tmp;
  const SimplexMesh ref = bunny();

  SUBCASE("truncated node block (4.1, 4.0, 2.2)") {
    for (auto v : {MshVersion::v4_1, MshVersion::v4_0, MshVersion::v2_2}) {
      const auto full = tmp / "full.msh";
      write_msh(full, ref, v, true);
      std::string data = mesh_test::read_text(full);
      const std::size_t at = data.find("$Nodes\n");
      REQUIRE(at != std::string::npos);
      const auto path = write_file(tmp / "cut.msh", data.substr(0, at + 2000));
      const std::string msg = mesh_error_of([&] { read_msh(path, 3); });
      check_byte_error(msg, path, "file ends in the middle of");
    }
  }
  SUBCASE("truncated element block") {
    const auto full = tmp / "full.msh";
    write_msh(full, ref, MshVersion::v4_1, true);
    std::string data = mesh_test::read_text(full);
    const std::size_t at = data.find("$Elements\n");
    const auto path = write_file(tmp / "cut.msh", data.substr(0, at + 5000));
    check_byte_error(mesh_error_of([&] { read_msh(path, 3); }), path, "file ends in the middle of an element block");
  }
  SUBCASE("element type without a known node count") {
    const auto full = tmp / "full.msh";
    write_msh(full, ref, MshVersion::v2_2, true);
    std::string data = mesh_test::read_text(full);
    std::size_t at = data.find("$Elements\n");
    at = data.find('\n', at + 10) + 1;  // past the element count line: the first group header
    const std::int32_t polygon = 34;
    std::memcpy(&data[at], &polygon, 4);
    const auto path = write_file(tmp / "poly.msh", data);
    const std::string msg = mesh_error_of([&] { read_msh(path, 3); });
    check_byte_error(msg, path, "element type 34 has no fixed node count");
    CHECK(msg.find(": byte " + std::to_string(at + 12) + ":") != std::string::npos);  // after the 3 header ints
  }
  SUBCASE("bad endianness marker") {
    const auto full = tmp / "full.msh";
    write_msh(full, ref, MshVersion::v4_1, true);
    std::string data = mesh_test::read_text(full);
    const std::size_t at = data.find("4.1 1 8\n") + 8;
    data[at] = 7;
    const auto path = write_file(tmp / "endian.msh", data);
    const std::string msg = mesh_error_of([&] { read_msh(path, 3); });
    CHECK(msg.rfind(path.string() + ": byte " + std::to_string(at) + ": endianness marker reads 7", 0) == 0);
  }
  SUBCASE("bad data-size") {
    const auto full = tmp / "full.msh";
    write_msh(full, ref, MshVersion::v4_1, true);
    std::string data = mesh_test::read_text(full);
    data.replace(data.find("4.1 1 8"), 7, "4.1 1 6");
    const auto path = write_file(tmp / "size.msh", data);
    check_line_error(mesh_error_of([&] { read_msh(path, 3); }), path, 2, "data-size 6 (expected 4 or 8");
  }
  SUBCASE("inverted tet in a binary file: the byte offset of its record") {
    SimplexMesh bad = ref;
    std::swap(bad.elements(3, 0), bad.elements(3, 1));
    const auto path = tmp / "inv.msh";
    write_msh(path, bad, MshVersion::v2_2, true);
    const std::string data = mesh_test::read_text(path);
    std::size_t base = data.find("$Elements\n");
    base = data.find('\n', base + 10) + 1;
    // point group header + point element + tet group header, then 28-byte tet records
    const std::size_t expected = base + 12 + 16 + 12 + 28 * 3;
    const std::string msg = mesh_error_of([&] { read_msh(path, 3); });
    CHECK(msg.rfind(path.string() + ": byte " + std::to_string(expected) + ": tetrahedron 3 (0-based) is inverted", 0) ==
          0);
  }
}

TEST_CASE("read_volume_mesh dispatches on the extension") {
  TempDir tmp;
  const SimplexMesh ref = bunny();
  write_msh(tmp / "b.MSH", ref, MshVersion::v4_1, true);
  CHECK(read_volume_mesh(tmp / "b.MSH", 3).elements == ref.elements);
  write_tetgen(tmp / "b", ref);
  CHECK(read_volume_mesh(tmp / "b.node", 3).elements == ref.elements);
  CHECK(read_volume_mesh(tmp / "b.ele", 3).vertices == ref.vertices);
  const std::string no_tri = mesh_error_of([&] { read_volume_mesh(tmp / "b.MSH", 2); });
  CHECK(no_tri.find("no triangles (element type 2)") != std::string::npos);
  CHECK(mesh_error_of([&] { read_volume_mesh(tmp / "b.node", 2); }).find("TetGen mesh has dimension 3") !=
        std::string::npos);
  const auto gecko = mesh_test::project_data_dir() / "gecko.obj";
  CHECK(read_volume_mesh(gecko, 2).elements.rows() == 1238);
  CHECK(mesh_error_of([&] { read_volume_mesh(gecko, 3); }).find("gecko.obj: an OBJ file holds a surface") !=
        std::string::npos);
  CHECK(mesh_error_of([&] { read_volume_mesh(tmp / "b.vtk", 3); }).find("b.vtk: unknown volume mesh extension '.vtk'") !=
        std::string::npos);
}
