// Disk-topology checks, rest frames and the harmonic initial map.
#include "disk_meshes.hpp"

#include "dd_opt/mesh/obj.hpp"
#include "dd_opt/uv/disk.hpp"
#include "dd_opt/uv/initial_map.hpp"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <filesystem>
#include <fstream>
#include <string>

using namespace dd_opt;
namespace fs = std::filesystem;

namespace {

const fs::path kCat = fs::path(DD_OPT_PROJECT_DATA_DIR) / "cat_f1500.obj";

mesh::SurfaceMesh make(std::initializer_list<std::array<double, 3>> v, std::initializer_list<std::array<int, 3>> f) {
  mesh::SurfaceMesh m;
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  int i = 0;
  for (const auto& p : v) m.vertices.row(i++) << p[0], p[1], p[2];
  i = 0;
  for (const auto& t : f) m.faces.row(i++) << t[0], t[1], t[2];
  return m;
}

std::string disk_error(const mesh::SurfaceMesh& m) {
  try {
    uv::check_disk(m, "test.obj");
  } catch (const uv::TopologyError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A square fan of 4 triangles around a centre vertex: the smallest clean disk.
mesh::SurfaceMesh fan() {
  return make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}});
}

}  // namespace

TEST_CASE("check_disk accepts the shipped cat and a generated cap and finds the boundary loop") {
  const mesh::SurfaceMesh cat = mesh::read_surface(kCat);
  const uv::DiskInfo info = uv::check_disk(cat, kCat.string());
  CHECK(info.num_vertices == 767);
  CHECK(info.num_faces == 1499);
  CHECK(info.num_edges == 2265);
  CHECK(info.boundary.size() >= 3);
  const uv::DiskInfo cap = uv::check_disk(uv_test::spherical_cap(6, 5));
  CHECK(cap.boundary.size() == 2 * (6 + 5));
  CHECK(uv::check_disk(fan()).boundary.size() == 4);
}

TEST_CASE("check_disk names what is wrong with non-disks") {
  // Closed tetrahedron surface.
  const auto closed = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}});
  CHECK(contains(disk_error(closed), "test.obj: not a disk: the surface is closed"));
  // Two separate triangles.
  const auto two = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}}, {{0, 1, 2}, {3, 4, 5}});
  CHECK(contains(disk_error(two), "2 connected components"));
  // Annulus: a ring of 8 triangles between a square and a larger square.
  mesh::SurfaceMesh ring;
  ring.vertices.resize(8, 3);
  ring.vertices << 1, 1, 0, -1, 1, 0, -1, -1, 0, 1, -1, 0, 2, 2, 0, -2, 2, 0, -2, -2, 0, 2, -2, 0;
  ring.faces.resize(8, 3);
  for (int k = 0; k < 4; ++k) {
    const int i0 = k, i1 = (k + 1) % 4, o0 = 4 + k, o1 = 4 + (k + 1) % 4;
    ring.faces.row(2 * k) << i0, o0, o1;
    ring.faces.row(2 * k + 1) << i0, o1, i1;
  }
  CHECK(contains(disk_error(ring), "2 boundary loops"));
  // Non-manifold edge: three faces on edge (0, 1).
  const auto fin = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  CHECK(contains(disk_error(fin), "edge (1, 2)"));
  // Inconsistent orientation.
  auto flipped = fan();
  flipped.faces.row(1) << 0, 3, 2;
  CHECK(contains(disk_error(flipped), "same direction"));
  // Unreferenced vertex.
  auto extra = fan();
  extra.vertices.conservativeResize(6, 3);
  extra.vertices.row(5) << 3, 3, 3;
  CHECK(contains(disk_error(extra), "vertex 6 (1-based) is not used by any face"));
  // Zero-area face (built in memory; the readers reject them with a line number).
  auto flat = fan();
  flat.vertices.row(2) << 0.5, 0, 0;
  flat.vertices.row(1) << 1, 0, 0;
  flat.vertices.row(0) << 0, 0, 0;
  CHECK(contains(disk_error(flat), "zero area"));
  // Two disks sharing one vertex (bow tie): non-manifold vertex.
  const auto bowtie = make({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  CHECK(contains(disk_error(bowtie), "vertex 1 lies on more than one boundary loop"));
}

TEST_CASE("malformed files give reader errors naming the file and line") {
  const fs::path dir = fs::temp_directory_path() / "dd_opt_test_uv_disk";
  fs::create_directories(dir);
  const fs::path bad = dir / "bad.obj";
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
  try {
    (void)mesh::read_surface(bad);
    FAIL("no error");
  } catch (const mesh::MeshError& e) {
    CHECK(contains(e.what(), "bad.obj:4"));
  }
  const fs::path nan = dir / "nan.off";
  std::ofstream(nan) << "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n";
  try {
    (void)mesh::read_surface(nan);
    FAIL("no error");
  } catch (const mesh::MeshError& e) {
    CHECK(contains(e.what(), "nan.off:4"));
  }
}

TEST_CASE("rest frames have det = 2 area and preserve edge lengths") {
  const mesh::SurfaceMesh cap = uv_test::spherical_cap(4, 4);
  std::vector<double> areas;
  const auto frames = uv::rest_frames(cap, areas);
  for (Eigen::Index t = 0; t < cap.faces.rows(); ++t) {
    const Eigen::Vector3d p0 = cap.vertices.row(cap.faces(t, 0)), p1 = cap.vertices.row(cap.faces(t, 1)),
                          p2 = cap.vertices.row(cap.faces(t, 2));
    CHECK(frames[t].determinant() == doctest::Approx(2 * areas[t]));
    CHECK(areas[t] == doctest::Approx(0.5 * (p1 - p0).cross(p2 - p0).norm()));
    CHECK(frames[t].col(0).norm() == doctest::Approx((p1 - p0).norm()));
    CHECK(frames[t].col(1).norm() == doctest::Approx((p2 - p0).norm()));
    CHECK((frames[t].col(1) - frames[t].col(0)).norm() == doctest::Approx((p2 - p1).norm()));
  }
}

TEST_CASE("harmonic initial map: injective, boundary on the circle of the surface's area") {
  for (const auto weights : {uv::InitialWeights::kCotan, uv::InitialWeights::kUniform}) {
    const mesh::SurfaceMesh cat = mesh::read_surface(kCat);
    const uv::DiskInfo info = uv::check_disk(cat);
    const uv::InitialMap start = uv::harmonic_initial_map(cat, info.boundary, weights);
    CHECK(uv::count_flipped(cat.faces, start.uv) == 0);
    std::vector<double> areas;
    uv::rest_frames(cat, areas);
    double area = 0;
    for (double a : areas) area += a;
    for (Index v : info.boundary) CHECK(start.uv.row(v).norm() == doctest::Approx(std::sqrt(area / M_PI)));
    if (weights == uv::InitialWeights::kUniform) CHECK(start.weights == uv::InitialWeights::kUniform);
  }
}

TEST_CASE("count_flipped counts exactly the faces of non-positive signed area in the UV plane") {
  // Six separate triangles; faces 1, 3 and 4 are listed clockwise, face 5 is degenerate (its three
  // corners on a line): four flipped.
  Eigen::MatrixXd uv(18, 2);
  Eigen::MatrixXi faces(6, 3);
  for (int t = 0; t < 6; ++t) {
    const double x = 2.0 * t;
    uv.row(3 * t) << x, 0.0;
    uv.row(3 * t + 1) << x + 1.0, 0.0;
    uv.row(3 * t + 2) << x + (t == 5 ? 2.0 : 0.3), t == 5 ? 0.0 : 1.0;
    const bool clockwise = t == 1 || t == 3 || t == 4;
    faces.row(t) << 3 * t, clockwise ? 3 * t + 2 : 3 * t + 1, clockwise ? 3 * t + 1 : 3 * t + 2;
  }
  CHECK(uv::count_flipped(faces, uv) == 4);
  CHECK(uv::count_flipped(faces.topRows(1), uv) == 0);
  CHECK(uv::count_flipped(faces.topRows(2), uv) == 1);

  // A fan of four counter-clockwise triangles about a centre vertex in the square [-1, 1]².
  Eigen::MatrixXd fan(5, 2);
  fan << 0.0, 0.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0;
  Eigen::MatrixXi fan_faces(4, 3);
  fan_faces << 0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1;
  CHECK(uv::count_flipped(fan_faces, fan) == 0);
  fan.row(0) << 0.5, 0.2;  // still inside: none flipped
  CHECK(uv::count_flipped(fan_faces, fan) == 0);
  fan.row(0) << 2.0, 0.0;  // beyond the right edge: only the face on that edge turns over
  CHECK(uv::count_flipped(fan_faces, fan) == 1);
  fan.row(0) << 2.0, 2.0;  // beyond the corner (1, 1): both faces that share it turn over
  CHECK(uv::count_flipped(fan_faces, fan) == 2);
  fan.row(0) << 1.0, 0.0;  // on the right edge: that face is degenerate, counted
  CHECK(uv::count_flipped(fan_faces, fan) == 1);
}
