#include "dd_opt/elastodynamics/masses.hpp"

#include <Eigen/LU>  // determinant()

#include <algorithm>
#include <cmath>

namespace dd_opt::elastodynamics {

Eigen::VectorXd lumped_masses(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements, double density) {
  const int d = static_cast<int>(rest.cols());
  Eigen::VectorXd m = Eigen::VectorXd::Zero(rest.rows());
  for (Eigen::Index e = 0; e < elements.rows(); ++e) {
    if (d == 3) {
      Eigen::Matrix3d Dm;
      for (int k = 0; k < 3; ++k) Dm.col(k) = (rest.row(elements(e, k + 1)) - rest.row(elements(e, 0))).transpose();
      const double share = density * std::abs(Dm.determinant()) / 6.0 / 4.0;
      for (int a = 0; a < 4; ++a) m[elements(e, a)] += share;
    } else {
      const Eigen::Vector2d p[3] = {rest.row(elements(e, 0)).transpose(), rest.row(elements(e, 1)).transpose(),
                                    rest.row(elements(e, 2)).transpose()};
      const Eigen::Vector2d e01 = p[1] - p[0], e02 = p[2] - p[0];
      const double area = 0.5 * std::abs(e01.x() * e02.y() - e01.y() * e02.x());
      // Interior angles and their cotangents.
      double cot[3];
      int obtuse = -1;
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector2d u = p[(a + 1) % 3] - p[a], w = p[(a + 2) % 3] - p[a];
        const double cross = std::abs(u.x() * w.y() - u.y() * w.x());
        cot[a] = u.dot(w) / std::max(cross, 1e-300);
        if (u.dot(w) < 0.0) obtuse = a;
      }
      double share[3];
      if (obtuse >= 0) {
        for (int a = 0; a < 3; ++a) share[a] = (a == obtuse ? 0.5 : 0.25) * area;
      } else {
        for (int a = 0; a < 3; ++a) {
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          // Voronoi area at a: (|ab|² cot c + |ac|² cot b) / 8.
          share[a] = ((p[b] - p[a]).squaredNorm() * cot[c] + (p[c] - p[a]).squaredNorm() * cot[b]) / 8.0;
        }
      }
      for (int a = 0; a < 3; ++a) m[elements(e, a)] += density * share[a];
    }
  }
  return m;
}

}  // namespace dd_opt::elastodynamics
