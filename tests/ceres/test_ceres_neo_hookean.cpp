// Reference check 2: a 12 × 10-node triangle sheet (198 triangles) with a compressible
// neo-Hookean energy, top row pinned, pulled by a per-node quadratic term: 216 free DOFs.
//
// Ceres minimizes the same energy written once more as a templated functor over the free DOFs,
// differentiated by Ceres' AutoDiffFirstOrderFunction (Jets), with its line-search L-BFGS
// (ceres::GradientProblemSolver). Inverted triangles make the functor fail, which Ceres' line
// search treats as an infeasible trial.

#include "ceres_first.hpp"  // before doctest: see there

#include "neo_hookean_sheet.hpp"
#include "reference_check.hpp"

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/isotropic/auto_simplex_energy.hpp"

#include <cmath>
#include <vector>

namespace {
using ceres_check::NeoHookeanTriangles;
using ceres_check::Reference;
using ceres_check::SheetMesh;

constexpr int kNx = 12, kNy = 10;
constexpr int kFreeDofs = 2 * kNx * (kNy - 1);
constexpr double kSpacing = 0.1, kMu = 1.0, kLambda = 4.0;
constexpr double kPullWeight = 0.5, kPullX = 0.2, kPullY = -1.0;

/// E(free DOFs) = Σ_t A_t ψ(F_t) + Σ_v ½ w ‖x_v − t_v‖², from the mesh's rest positions only.
class SheetEnergy {
 public:
  explicit SheetEnergy(const SheetMesh& mesh) : mesh_(mesh), free_(2 * mesh.num_nodes(), -1) {
    int k = 0;
    for (int v = 0; v < mesh.num_nodes(); ++v)
      if (!mesh.pinned(v)) free_[2 * v] = k++, free_[2 * v + 1] = k++;
    for (const auto& t : mesh.triangles) {
      const double* p0 = &mesh.rest[2 * t[0]];
      const double* p1 = &mesh.rest[2 * t[1]];
      const double* p2 = &mesh.rest[2 * t[2]];
      const double a = p1[0] - p0[0], b = p2[0] - p0[0], c = p1[1] - p0[1], d = p2[1] - p0[1];
      const double det = a * d - b * c;
      rest_inverse_.push_back({d / det, -b / det, -c / det, a / det});
      area_.push_back(0.5 * std::abs(det));
    }
  }

  int free_index(int dof) const { return free_[dof]; }

  template <typename T>
  bool operator()(const T* const q, T* energy) const {
    using std::log;
    auto pos = [&](int v, int k) { return free_[2 * v + k] >= 0 ? q[free_[2 * v + k]] : T(mesh_.rest[2 * v + k]); };
    T total(0.0);
    for (std::size_t e = 0; e < mesh_.triangles.size(); ++e) {
      const auto& t = mesh_.triangles[e];
      const T a = pos(t[1], 0) - pos(t[0], 0), b = pos(t[2], 0) - pos(t[0], 0);
      const T c = pos(t[1], 1) - pos(t[0], 1), d = pos(t[2], 1) - pos(t[0], 1);
      const auto& m = rest_inverse_[e];  // row-major [m0 m1; m2 m3]
      const T f00 = a * m[0] + b * m[2], f01 = a * m[1] + b * m[3];
      const T f10 = c * m[0] + d * m[2], f11 = c * m[1] + d * m[3];
      const T J = f00 * f11 - f01 * f10;
      if (!(J > T(0.0))) return false;
      const T logJ = log(J);
      const T frob = f00 * f00 + f01 * f01 + f10 * f10 + f11 * f11;
      total += area_[e] * (0.5 * kMu * (frob - 2.0) - kMu * logJ + 0.5 * kLambda * logJ * logJ);
    }
    for (int v = 0; v < mesh_.num_nodes(); ++v) {
      const T rx = pos(v, 0) - (mesh_.rest[2 * v] + kPullX);
      const T ry = pos(v, 1) - (mesh_.rest[2 * v + 1] + kPullY);
      total += 0.5 * kPullWeight * (rx * rx + ry * ry);
    }
    *energy = total;
    return true;
  }

 private:
  const SheetMesh& mesh_;
  std::vector<int> free_;
  std::vector<std::array<double, 4>> rest_inverse_;
  std::vector<double> area_;
};

Reference ceres_sheet(const SheetMesh& mesh) {
  auto* functor = new SheetEnergy(mesh);
  const SheetEnergy& energy = *functor;
  // Ceres 2.1: the problem owns the raw FirstOrderFunction, which owns the functor.
  ceres::GradientProblem problem(new ceres::AutoDiffFirstOrderFunction<SheetEnergy, kFreeDofs>(functor));
  std::vector<double> q(kFreeDofs);
  for (int dof = 0; dof < 2 * mesh.num_nodes(); ++dof)
    if (energy.free_index(dof) >= 0) q[energy.free_index(dof)] = mesh.rest[dof];

  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.line_search_type = ceres::WOLFE;
  options.max_lbfgs_rank = 20;
  options.max_num_iterations = 20000;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-11;
  options.parameter_tolerance = 1e-15;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, q.data(), &summary);
  INFO(summary.FullReport());
  REQUIRE(summary.IsSolutionUsable());
  REQUIRE(summary.termination_type == ceres::CONVERGENCE);
  double cost = 0.0;
  std::vector<double> gradient(kFreeDofs);
  REQUIRE(problem.Evaluate(q.data(), &cost, gradient.data()));
  double gmax = 0.0;
  for (double gi : gradient) gmax = std::max(gmax, std::abs(gi));
  // Ceres stops on its function tolerance once cost changes reach rounding (|ΔE| ~ 1e-16 E);
  // its gradient max-norm there is a few 1e-7 (measured 1.6e-7 for the springs, 3.4e-7 for the
  // sheet), and its positions agree with dd_opt's converged ones to about 1e-8.
  INFO("Ceres gradient max-norm at its minimum: " << gmax);
  CHECK(gmax < 1e-6);

  Reference ref;
  ref.x = mesh.rest;
  for (int dof = 0; dof < 2 * mesh.num_nodes(); ++dof)
    if (energy.free_index(dof) >= 0) ref.x[dof] = q[energy.free_index(dof)];
  ref.energy = summary.final_cost;
  return ref;
}
}  // namespace

TEST_CASE("neo-Hookean sheet: element derivatives pass the finite-difference check") {
  const SheetMesh mesh(5, 4, kSpacing);
  const NeoHookeanTriangles energy(mesh, kMu, kLambda);
  Eigen::VectorXd x = mesh.rest;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.02 * std::sin(1.7 * i) * (i % 2 ? 1.0 : -0.5);
  x *= 1.1;
  const dd_opt::FiniteDifferenceReport r = dd_opt::check_energy_derivatives(energy, x);
  INFO(r.message);
  CHECK(r.ok());
  CHECK(r.hessian_checked);
  // An inverted triangle is outside the domain.
  Eigen::VectorXd flipped = mesh.rest;
  flipped[2 * mesh.triangles[0][1]] -= 2 * kSpacing;
  CHECK(std::isinf(energy.eval(0, dd_opt::gather_element(energy, 0, flipped), nullptr, nullptr)));
}

TEST_CASE("neo-Hookean sheet: dd_opt PN and L-BFGS reach the Ceres L-BFGS minimum") {
  const SheetMesh mesh(kNx, kNy, kSpacing);
  const Reference ref = ceres_sheet(mesh);

  dd_opt::ElementObjective objective(
      mesh.num_nodes(), NeoHookeanTriangles(mesh, kMu, kLambda),
      dd_opt::NodalQuadratic<2>(std::vector<double>(mesh.num_nodes(), kPullWeight), mesh.shifted(kPullX, kPullY)));
  objective.set_fixed_dofs(mesh.fixed_mask());
  REQUIRE(objective.num_dofs() - objective.num_fixed_dofs() == kFreeDofs);
  CHECK(objective.value(ref.x) == doctest::Approx(ref.energy).epsilon(1e-13));
  // A large, nonlinear deformation (the sheet is 1.1 × 0.9).
  CHECK((ref.x - mesh.rest).cwiseAbs().maxCoeff() > 0.5);
  ceres_check::check_dd_opt_against(objective, mesh.rest, ref);
}

TEST_CASE("neo-Hookean sheet as an automatic energy: dd_opt PN and L-BFGS reach the Ceres L-BFGS minimum") {
  // The density written once, differentiated by dd_opt::Dual; Ceres differentiates its own
  // functor (SheetEnergy above) with Jets.
  auto neo_hookean = [](const auto& F) {
    using T = dd_opt::ScalarOf<decltype(F)>;
    const T J = F.determinant();
    if (!(J > 0.0)) return T(std::numeric_limits<double>::infinity());
    const T logJ = log(J);
    return T(0.5 * kMu * (F.squaredNorm() - 2.0) - kMu * logJ + 0.5 * kLambda * logJ * logJ);
  };
  const SheetMesh mesh(kNx, kNy, kSpacing);
  const Reference ref = ceres_sheet(mesh);
  Eigen::MatrixXd rest(mesh.num_nodes(), 2);
  for (int v = 0; v < mesh.num_nodes(); ++v) rest.row(v) << mesh.rest[2 * v], mesh.rest[2 * v + 1];
  Eigen::MatrixXi triangles(static_cast<Eigen::Index>(mesh.triangles.size()), 3);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int a = 0; a < 3; ++a) triangles(static_cast<Eigen::Index>(t), a) = mesh.triangles[t][a];
  dd_opt::ElementObjective objective(
      mesh.num_nodes(), dd_opt::isotropic::make_auto_simplex_energy<2>(rest, triangles, neo_hookean),
      dd_opt::NodalQuadratic<2>(std::vector<double>(mesh.num_nodes(), kPullWeight), mesh.shifted(kPullX, kPullY)));
  objective.set_fixed_dofs(mesh.fixed_mask());
  CHECK(objective.value(ref.x) == doctest::Approx(ref.energy).epsilon(1e-13));
  ceres_check::check_dd_opt_against(objective, mesh.rest, ref);
}
