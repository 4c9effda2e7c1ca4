// boundary_faces: single tet, cubes split into 5 and 6 tets, shared and non-manifold faces.

#include "mesh_test_util.hpp"

#include <algorithm>
#include <array>

using namespace dd_opt::mesh;

namespace {

Eigen::MatrixXd cube_vertices() {
  Eigen::MatrixXd v(8, 3);
  for (int i = 0; i < 8; ++i) v.row(i) << (i & 1), ((i >> 1) & 1), ((i >> 2) & 1);  // i = x + 2y + 4z
  return v;
}

// Swaps two vertices of every negatively oriented tet.
Eigen::MatrixXi orient(const Eigen::MatrixXd& v, Eigen::MatrixXi t) {
  SimplexMesh m{3, v, t};
  for (Eigen::Index e = 0; e < t.rows(); ++e) {
    m.elements = t;
    if (signed_measure(m, static_cast<int>(e)) < 0) std::swap(t(e, 0), t(e, 1));
  }
  return t;
}

Eigen::MatrixXi cube5() {
  Eigen::MatrixXi t(5, 4);
  t << 1, 2, 4, 7,  // central tet
      0, 1, 2, 4,   //
      3, 1, 2, 7,   //
      5, 1, 4, 7,   //
      6, 2, 4, 7;
  return orient(cube_vertices(), t);
}

Eigen::MatrixXi cube6() {
  Eigen::MatrixXi t(6, 4);
  t << 0, 1, 3, 7,  //
      0, 3, 2, 7,   //
      0, 2, 6, 7,   //
      0, 6, 4, 7,   //
      0, 4, 5, 7,   //
      0, 5, 1, 7;
  return orient(cube_vertices(), t);
}

// Reference: faces in tet / local order whose vertex set occurs exactly once (quadratic).
Eigen::MatrixXi naive_boundary(const Eigen::MatrixXi& t) {
  static constexpr int local[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::vector<std::array<int, 3>> all, sorted;
  for (Eigen::Index e = 0; e < t.rows(); ++e)
    for (const auto& l : local) {
      std::array<int, 3> f = {t(e, l[0]), t(e, l[1]), t(e, l[2])};
      all.push_back(f);
      std::sort(f.begin(), f.end());
      sorted.push_back(f);
    }
  std::vector<std::array<int, 3>> out;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (std::count(sorted.begin(), sorted.end(), sorted[i]) == 1) out.push_back(all[i]);
  Eigen::MatrixXi r(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int j = 0; j < 3; ++j) r(static_cast<Eigen::Index>(i), j) = out[i][static_cast<std::size_t>(j)];
  return r;
}

// Every face normal points away from `center` (valid for convex solids).
void check_outward(const Eigen::MatrixXd& v, const Eigen::MatrixXi& f, const Eigen::Vector3d& center) {
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    const Eigen::Vector3d a = v.row(f(i, 0)).transpose();
    const Eigen::Vector3d b = v.row(f(i, 1)).transpose();
    const Eigen::Vector3d c = v.row(f(i, 2)).transpose();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    CHECK(n.dot((a + b + c) / 3.0 - center) > 0);
  }
}

}  // namespace

TEST_CASE("boundary_faces of a single tet: all four faces, outward, in the documented order") {
  Eigen::MatrixXd v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi t(1, 4);
  t << 0, 1, 2, 3;
  const Eigen::MatrixXi f = boundary_faces(t);
  Eigen::MatrixXi expected(4, 3);
  expected << 1, 2, 3, 0, 3, 2, 0, 1, 3, 0, 2, 1;
  CHECK(f == expected);
  check_outward(v, f, v.colwise().mean().transpose());
  CHECK(mesh_test::enclosed_volume(v, f) == doctest::Approx(1.0 / 6.0));
  CHECK(boundary_faces(Eigen::MatrixXi(0, 4)).rows() == 0);
}

TEST_CASE("boundary_faces of a cube split into 5 and into 6 tets") {
  const Eigen::MatrixXd v = cube_vertices();
  const Eigen::Vector3d center(0.5, 0.5, 0.5);
  for (const Eigen::MatrixXi& t : {cube5(), cube6()}) {
    CAPTURE(t.rows());
    const SimplexMesh m{3, v, t};
    validate(m);  // all positive, none degenerate
    CHECK(mesh_test::total_signed_volume(m) == doctest::Approx(1.0));
    const Eigen::MatrixXi f = boundary_faces(t);
    REQUIRE(f.rows() == 12);  // two triangles per cube face
    check_outward(v, f, center);
    // Each boundary triangle lies in a cube face: one coordinate is constant at 0 or 1.
    for (Eigen::Index i = 0; i < f.rows(); ++i) {
      bool on_face = false;
      for (int axis = 0; axis < 3; ++axis) {
        const double c0 = v(f(i, 0), axis);
        on_face = on_face || (c0 == v(f(i, 1), axis) && c0 == v(f(i, 2), axis));
      }
      CHECK(on_face);
    }
    // Divergence theorem: the outward boundary encloses exactly the mesh volume.
    CHECK(mesh_test::enclosed_volume(v, f) == doctest::Approx(1.0));
    // Deterministic, and in tet / local-face order.
    CHECK(boundary_faces(t) == f);
    CHECK(naive_boundary(t) == f);
  }
}

TEST_CASE("boundary_faces leaves out shared and non-manifold faces") {
  // Two tets sharing face (1, 2, 3), and a third also on that face: the face is in 3 tets.
  Eigen::MatrixXi two(2, 4);
  two << 0, 1, 2, 3, 4, 1, 3, 2;
  CHECK(boundary_faces(two).rows() == 6);
  Eigen::MatrixXi three(3, 4);
  three << 0, 1, 2, 3, 4, 1, 3, 2, 5, 1, 3, 2;
  const Eigen::MatrixXi f = boundary_faces(three);
  CHECK(f.rows() == 9);
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    std::array<int, 3> s = {f(i, 0), f(i, 1), f(i, 2)};
    std::sort(s.begin(), s.end());
    CHECK(s != std::array<int, 3>{1, 2, 3});
  }
  CHECK(naive_boundary(three) == f);
}

TEST_CASE("validate: index-based messages for in-memory meshes") {
  Eigen::MatrixXd v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi t(1, 4);
  t << 1, 0, 2, 3;
  const std::string msg = mesh_test::mesh_error_of([&] { validate(SimplexMesh{3, v, t}, {}, "memory"); });
  CHECK(msg.rfind("memory: tetrahedron 0 (0-based) is inverted", 0) == 0);
  t << 0, 1, 2, 7;
  CHECK(mesh_test::mesh_error_of([&] { validate(SimplexMesh{3, v, t}); }).find("uses vertex 7 (0-based), out of range") !=
        std::string::npos);
  CHECK(mesh_test::mesh_error_of([&] { validate(SimplexMesh{2, v, t}); }).find("vertices have 3 columns") !=
        std::string::npos);
}
