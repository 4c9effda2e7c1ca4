#include "deform_impl.hpp"

namespace dd_opt::deform::detail {
DeformResult solve_deform_2d(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements, const Handles& handles,
                             const DeformOptions& options) {
  return solve_deform<2>(rest, elements, handles, options);
}
// The registry's names do not depend on the objective type; this reuses the 2D instantiation.
std::vector<std::string> method_names_2d() {
  return deform_registry<ElementObjective<isotropic::SimplexEnergy<DeformModel, 2>>>().names();
}
}  // namespace dd_opt::deform::detail
