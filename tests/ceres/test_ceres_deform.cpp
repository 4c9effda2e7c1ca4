// Reference check 3: 2D static deformation of a small plate (8 × 4 squares, 64 triangles) with
// symmetric Dirichlet, the left column held, the right column moved by (0.3, 0.2): 70 free DOFs.
//
// Ceres minimizes the same energy, written once more here with its analytic gradient
// (P = 2F − 2F⁻ᵀF⁻¹F⁻ᵀ per triangle) inside a ceres::FirstOrderFunction, with its line-search
// L-BFGS from the same injective start; an inverted triangle makes Evaluate fail, which Ceres'
// line search treats as an infeasible trial. dd_opt::deform's PN and DOT must reach its minimum.

#include "ceres_first.hpp"  // before doctest: see there

#include "dd_opt/deform/deform.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <vector>

namespace {

constexpr int kNx = 8, kNy = 4;
constexpr double kH = 0.125;

struct Plate {
  Eigen::MatrixXd rest;      // n × 2
  Eigen::MatrixXi triangles; // m × 3
  dd_opt::deform::Handles handles;
  std::vector<int> free_index;  // per DOF: index into the parameter vector, −1 for handle DOFs
  int num_free = 0;
  Eigen::MatrixXd start;     // rest with the handles at their targets
};

Plate make_plate() {
  Plate p;
  const int n = (kNx + 1) * (kNy + 1);
  p.rest.resize(n, 2);
  for (int j = 0; j <= kNy; ++j)
    for (int i = 0; i <= kNx; ++i) p.rest.row(j * (kNx + 1) + i) << i * kH, j * kH;
  p.triangles.resize(2 * kNx * kNy, 3);
  int t = 0;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx; ++i) {
      const int a = j * (kNx + 1) + i, b = a + 1, c = a + kNx + 1, d = c + 1;
      p.triangles.row(t++) << a, b, d;
      p.triangles.row(t++) << a, d, c;
    }
  std::vector<Eigen::RowVector2d> targets;
  for (int j = 0; j <= kNy; ++j) {
    const int left = j * (kNx + 1), right = left + kNx;
    p.handles.vertices.push_back(left);
    targets.push_back(p.rest.row(left));
    p.handles.vertices.push_back(right);
    targets.push_back(p.rest.row(right) + Eigen::RowVector2d(0.3, 0.2));
  }
  p.handles.targets.resize(static_cast<Eigen::Index>(targets.size()), 2);
  for (std::size_t k = 0; k < targets.size(); ++k) p.handles.targets.row(static_cast<Eigen::Index>(k)) = targets[k];
  p.start = p.rest;
  p.free_index.assign(2 * n, 0);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const int v = p.handles.vertices[k];
    p.start.row(v) = targets[k];
    p.free_index[2 * v] = p.free_index[2 * v + 1] = -1;
  }
  for (int& f : p.free_index)
    if (f == 0) f = p.num_free++;
  return p;
}

/// E = Σ_t A_t (‖F‖² + ‖F⁻¹‖²) over the free DOFs, with its gradient.
class SdPlate final : public ceres::FirstOrderFunction {
 public:
  explicit SdPlate(const Plate& p) : p_(p) {
    for (Eigen::Index t = 0; t < p.triangles.rows(); ++t) {
      Eigen::Matrix2d Dm;
      Dm.col(0) = (p.rest.row(p.triangles(t, 1)) - p.rest.row(p.triangles(t, 0))).transpose();
      Dm.col(1) = (p.rest.row(p.triangles(t, 2)) - p.rest.row(p.triangles(t, 0))).transpose();
      dm_inv_.push_back(Dm.inverse());
      area_.push_back(0.5 * Dm.determinant());
    }
  }
  int NumParameters() const override { return p_.num_free; }

  Eigen::MatrixXd positions(const double* q) const {
    Eigen::MatrixXd x = p_.start;
    for (Eigen::Index v = 0; v < x.rows(); ++v)
      for (int c = 0; c < 2; ++c)
        if (const int f = p_.free_index[2 * v + c]; f >= 0) x(v, c) = q[f];
    return x;
  }

  bool Evaluate(const double* q, double* cost, double* gradient) const override {
    const Eigen::MatrixXd x = positions(q);
    double total = 0.0;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(x.rows(), 2);
    for (Eigen::Index t = 0; t < p_.triangles.rows(); ++t) {
      const int i0 = p_.triangles(t, 0), i1 = p_.triangles(t, 1), i2 = p_.triangles(t, 2);
      Eigen::Matrix2d Ds;
      Ds.col(0) = (x.row(i1) - x.row(i0)).transpose();
      Ds.col(1) = (x.row(i2) - x.row(i0)).transpose();
      const Eigen::Matrix2d F = Ds * dm_inv_[t];
      const double J = F.determinant();
      if (!(J > 0.0)) return false;
      const Eigen::Matrix2d Fi = F.inverse();
      total += area_[t] * (F.squaredNorm() + Fi.squaredNorm());
      if (gradient) {
        const Eigen::Matrix2d P = 2.0 * F - 2.0 * Fi.transpose() * Fi * Fi.transpose();
        const Eigen::Matrix2d G = area_[t] * P * dm_inv_[t].transpose();  // ∂E_t/∂Ds
        g.row(i1) += G.col(0).transpose();
        g.row(i2) += G.col(1).transpose();
        g.row(i0) -= (G.col(0) + G.col(1)).transpose();
      }
    }
    *cost = total;
    if (gradient)
      for (Eigen::Index v = 0; v < x.rows(); ++v)
        for (int c = 0; c < 2; ++c)
          if (const int f = p_.free_index[2 * v + c]; f >= 0) gradient[f] = g(v, c);
    return true;
  }

 private:
  const Plate& p_;
  std::vector<Eigen::Matrix2d> dm_inv_;
  std::vector<double> area_;
};

}  // namespace

TEST_CASE("deform: symmetric Dirichlet plate, dd_opt PN and DOT reach the Ceres L-BFGS minimum") {
  const Plate plate = make_plate();
  REQUIRE(dd_opt::deform::count_flipped(plate.start, plate.triangles) == 0);
  auto* function = new SdPlate(plate);
  const SdPlate& sd = *function;
  ceres::GradientProblem problem(function);  // owns the function
  std::vector<double> q(plate.num_free);
  for (Eigen::Index v = 0; v < plate.start.rows(); ++v)
    for (int c = 0; c < 2; ++c)
      if (const int f = plate.free_index[2 * v + c]; f >= 0) q[f] = plate.start(v, c);
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.line_search_type = ceres::WOLFE;
  options.max_lbfgs_rank = 20;
  options.max_num_iterations = 20000;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-11;
  options.parameter_tolerance = 1e-15;
  options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, q.data(), &summary);
  INFO(summary.FullReport());
  REQUIRE(summary.IsSolutionUsable());
  const Eigen::MatrixXd reference = sd.positions(q.data());
  const double reference_energy = summary.final_cost;
  // A real, nonlinear deformation.
  CHECK((reference - plate.rest).cwiseAbs().maxCoeff() > 0.2);

  for (const char* method : {"pn", "dot"}) {
    CAPTURE(method);
    dd_opt::deform::DeformOptions o;
    o.method = method;
    o.tolerance = 1e-9;
    o.subdomains = 2;
    const dd_opt::deform::DeformResult r = dd_opt::deform::deform(plate.rest, plate.triangles, plate.handles, o);
    INFO(r.to_json().dump(1));
    CHECK(r.converged);
    CHECK(r.increments == 1);
    const double rel = std::abs(r.energy - reference_energy) / reference_energy;
    const double dx = (r.positions - reference).cwiseAbs().maxCoeff();
    INFO("energy " << r.energy << " vs Ceres " << reference_energy << " (rel " << rel << "), max |dx| " << dx);
    CHECK(rel <= 1e-9);
    CHECK(dx <= 1e-6);
  }
}
