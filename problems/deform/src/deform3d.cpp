#include "deform_impl.hpp"

namespace dd_opt::deform::detail {
DeformResult solve_deform_3d(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements, const Handles& handles,
                             const DeformOptions& options) {
  return solve_deform<3>(rest, elements, handles, options);
}
}  // namespace dd_opt::deform::detail
