#include <dd_opt/mesh/geometry.hpp>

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

double opposite_facet_norm_sq(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements) {
  const int d = static_cast<int>(rest.cols());
  Eigen::VectorXd l = Eigen::VectorXd::Zero(rest.rows());
  for (Eigen::Index e = 0; e < elements.rows(); ++e) {
    for (int a = 0; a <= d; ++a) {
      if (d == 3) {
        const Eigen::Vector3d p0 = rest.row(elements(e, (a + 1) % 4)).transpose();
        const Eigen::Vector3d p1 = rest.row(elements(e, (a + 2) % 4)).transpose();
        const Eigen::Vector3d p2 = rest.row(elements(e, (a + 3) % 4)).transpose();
        l[elements(e, a)] += 0.5 * (p1 - p0).cross(p2 - p0).norm();
      } else {
        l[elements(e, a)] += (rest.row(elements(e, (a + 1) % 3)) - rest.row(elements(e, (a + 2) % 3))).norm();
      }
    }
  }
  return l.squaredNorm();
}

}  // namespace dd_opt::mesh
