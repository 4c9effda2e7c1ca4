// The geometric queries of dd_opt/mesh/geometry.hpp on hand-made meshes, against values worked
// out by hand.
#include <dd_opt/mesh/geometry.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>

using namespace dd_opt;

TEST_CASE("count_inverted counts the triangles and tetrahedra that are not positively oriented") {
  // Four triangles on a unit square's corners: counter-clockwise, clockwise, degenerate (three
  // collinear vertices) and one touching a NaN vertex.
  Eigen::MatrixXd P(5, 2);
  P << 0, 0, 1, 0, 1, 1, 0.5, 0.5, std::numeric_limits<double>::quiet_NaN(), 0;
  Eigen::MatrixXi T(4, 3);
  T << 0, 1, 2,  // ccw: det = 1
      0, 2, 1,   // cw: det = -1
      0, 3, 2,   // collinear: det = 0
      0, 1, 4;   // NaN
  CHECK(mesh::count_inverted(P, T) == 3);
  CHECK(mesh::count_inverted(P, T.topRows(1)) == 0);
  CHECK(mesh::count_inverted(P, T.topRows(2)) == 1);
  // Tetrahedra: the unit corner tet, it mirrored (two vertices swapped), and flattened.
  Eigen::MatrixXd Q(5, 3);
  Q << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0;
  Eigen::MatrixXi E(3, 4);
  E << 0, 1, 2, 3,  // det = 1
      0, 2, 1, 3,   // det = -1
      0, 1, 2, 4;   // all in z = 0: det = 0
  CHECK(mesh::count_inverted(Q, E) == 2);
  CHECK(mesh::count_inverted(Q, E.topRows(1)) == 0);
  // A node-major DOF vector viewed as rows, without a copy, gives the same count.
  Eigen::VectorXd x(15);
  for (int v = 0; v < 5; ++v) x.segment<3>(3 * v) = Q.row(v).transpose();
  CHECK(mesh::count_inverted(Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(x.data(), 5, 3),
                             E) == 2);
  CHECK_THROWS_AS(mesh::count_inverted(P, E), std::invalid_argument);  // tets on 2D positions
}

TEST_CASE("opposite_facet_norm_sq sums the facets opposite each vertex, for triangles in any dimension") {
  // One right triangle with legs 3 and 4: vertex 0 faces the hypotenuse (5), vertex 1 the leg of
  // length 4, vertex 2 the leg of length 3; ‖l‖² = 25 + 16 + 9 = 50, in the plane and lifted to 3D.
  Eigen::MatrixXd P2(3, 2), P3(3, 3);
  P2 << 0, 0, 3, 0, 0, 4;
  P3 << 0, 0, 7, 3, 0, 7, 0, 4, 7;
  Eigen::MatrixXi T(1, 3);
  T << 0, 1, 2;
  CHECK(mesh::opposite_facet_norm_sq(P2, T) == doctest::Approx(50.0).epsilon(1e-15));
  CHECK(mesh::opposite_facet_norm_sq(P3, T) == doctest::Approx(50.0).epsilon(1e-15));
  // The unit corner tet: the three faces through the origin have area 1/2, the slanted one √3/2.
  Eigen::MatrixXd Q(4, 3);
  Q << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi E(1, 4);
  E << 0, 1, 2, 3;
  CHECK(mesh::opposite_facet_norm_sq(Q, E) == doctest::Approx(0.75 + 3 * 0.25).epsilon(1e-15));
  CHECK_THROWS_AS(mesh::opposite_facet_norm_sq(P2, E), std::invalid_argument);
}
