#include <dd_opt/mesh/geometry.hpp>

#include <stdexcept>
#include <string>

namespace dd_opt::mesh {

std::pair<std::vector<Index>, std::vector<Index>> select_border_slabs(const Eigen::MatrixXd& X, double r) {
  std::pair<std::vector<Index>, std::vector<Index>> out;
  if (X.rows() == 0) return out;
  const double xmin = X.col(0).minCoeff(), xmax = X.col(0).maxCoeff();
  const double range = xmax - xmin;
  const double left_below = xmin + r * range, right_above = xmax - r * range;
  for (Index i = 0; i < static_cast<Index>(X.rows()); ++i) {
    const double x = X(i, 0);
    if (x < left_below)
      out.first.push_back(i);
    else if (x > right_above)
      out.second.push_back(i);
  }
  return out;
}

double opposite_facet_norm_sq(const Eigen::MatrixXd& positions, const Eigen::MatrixXi& elements) {
  const Eigen::Index corners = elements.cols();
  if (corners != 3 && corners != 4)
    throw std::invalid_argument("opposite_facet_norm_sq: elements must be triangles or tetrahedra, got " +
                                std::to_string(corners) + " vertices per element");
  if (corners == 4 && positions.cols() != 3)
    throw std::invalid_argument("opposite_facet_norm_sq: tetrahedra need 3 coordinates per vertex, got " +
                                std::to_string(positions.cols()));
  Eigen::VectorXd l = Eigen::VectorXd::Zero(positions.rows());
  for (Eigen::Index e = 0; e < elements.rows(); ++e) {
    for (int a = 0; a < corners; ++a) {
      if (corners == 4) {
        const Eigen::Vector3d p0 = positions.row(elements(e, (a + 1) % 4)).transpose();
        const Eigen::Vector3d p1 = positions.row(elements(e, (a + 2) % 4)).transpose();
        const Eigen::Vector3d p2 = positions.row(elements(e, (a + 3) % 4)).transpose();
        l[elements(e, a)] += 0.5 * (p1 - p0).cross(p2 - p0).norm();
      } else {
        l[elements(e, a)] += (positions.row(elements(e, (a + 1) % 3)) - positions.row(elements(e, (a + 2) % 3))).norm();
      }
    }
  }
  return l.squaredNorm();
}

}  // namespace dd_opt::mesh
