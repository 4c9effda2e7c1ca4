// Reference check of the UV problem: symmetric Dirichlet of a small disk (288 triangles)
// written independently here as a ceres::FirstOrderFunction (per-triangle analytic gradient in
// F form, its own rest frames), minimized by Ceres' L-BFGS from the same harmonic start; the
// minimum must match dd_opt's (PN, DOT, L-BFGS).
#include "ceres_first.hpp"

#include "../uv/disk_meshes.hpp"
#include "dd_opt/uv/parameterize.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <vector>

namespace {

// E(u) = Σ_t A_t (‖F‖² + ‖F⁻¹‖²), F = D_s(u) D_m⁻¹; in 2D ‖F⁻¹‖² = ‖F‖² / det(F)².
class SymmetricDirichletUv final : public ceres::FirstOrderFunction {
 public:
  explicit SymmetricDirichletUv(const dd_opt::mesh::SurfaceMesh& m) : faces_(m.faces) {
    for (Eigen::Index t = 0; t < m.faces.rows(); ++t) {
      const Eigen::Vector3d a = m.vertices.row(m.faces(t, 0)), b = m.vertices.row(m.faces(t, 1)),
                            c = m.vertices.row(m.faces(t, 2));
      // Lay the triangle flat from its edge lengths: a at 0, b on +x, c above.
      const double lab = (b - a).norm(), lac = (c - a).norm(), lbc = (c - b).norm();
      const double cx = (lab * lab + lac * lac - lbc * lbc) / (2 * lab);
      const double cy = std::sqrt(std::max(0.0, lac * lac - cx * cx));
      Eigen::Matrix2d Dm;
      Dm << lab, cx, 0, cy;
      dm_inv_.push_back(Dm.inverse());
      area_.push_back(0.5 * lab * cy);
    }
  }
  int NumParameters() const override { return 2 * static_cast<int>(faces_.maxCoeff() + 1); }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    const int n = NumParameters();
    if (gradient) std::fill(gradient, gradient + n, 0.0);
    double E = 0.0;
    for (Eigen::Index t = 0; t < faces_.rows(); ++t) {
      const int i0 = faces_(t, 0), i1 = faces_(t, 1), i2 = faces_(t, 2);
      Eigen::Matrix2d Ds;
      Ds << u[2 * i1] - u[2 * i0], u[2 * i2] - u[2 * i0], u[2 * i1 + 1] - u[2 * i0 + 1], u[2 * i2 + 1] - u[2 * i0 + 1];
      const Eigen::Matrix2d F = Ds * dm_inv_[t];
      const double det = F.determinant();
      if (!(det > 0.0)) return false;  // outside the barrier: Ceres shortens the step
      const double f2 = F.squaredNorm();
      E += area_[t] * (f2 + f2 / (det * det));
      if (gradient) {
        Eigen::Matrix2d cof;
        cof << F(1, 1), -F(1, 0), -F(0, 1), F(0, 0);
        const Eigen::Matrix2d P = 2.0 * (1.0 + 1.0 / (det * det)) * F - (2.0 * f2 / (det * det * det)) * cof;
        const Eigen::Matrix2d G = area_[t] * P * dm_inv_[t].transpose();  // dE/dDs
        for (int k = 0; k < 2; ++k) {
          gradient[2 * i1 + k] += G(k, 0);
          gradient[2 * i2 + k] += G(k, 1);
          gradient[2 * i0 + k] -= G(k, 0) + G(k, 1);
        }
      }
    }
    *cost = E;
    return true;
  }

 private:
  Eigen::MatrixXi faces_;
  std::vector<Eigen::Matrix2d> dm_inv_;
  std::vector<double> area_;
};

}  // namespace

TEST_CASE("uv: symmetric Dirichlet minimum of a 288-triangle cap matches Ceres L-BFGS") {
  const dd_opt::mesh::SurfaceMesh cap = uv_test::spherical_cap(12, 12, 1.5);
  const dd_opt::uv::DiskInfo disk = dd_opt::uv::check_disk(cap);
  const dd_opt::uv::InitialMap start = dd_opt::uv::harmonic_initial_map(cap, disk.boundary);
  std::vector<double> u(2 * cap.vertices.rows());
  for (Eigen::Index v = 0; v < cap.vertices.rows(); ++v) {
    u[2 * v] = start.uv(v, 0);
    u[2 * v + 1] = start.uv(v, 1);
  }
  ceres::GradientProblem problem(new SymmetricDirichletUv(cap));
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = 20000;
  options.gradient_tolerance = 1e-14;
  options.function_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, u.data(), &summary);
  INFO(summary.BriefReport());
  REQUIRE(std::isfinite(summary.final_cost));
  double area = 0.0;
  std::vector<double> areas;
  dd_opt::uv::rest_frames(cap, areas);
  for (double a : areas) area += a;
  const double ceres_energy = summary.final_cost;
  for (const std::string method : {"pn", "dot", "lbfgs"}) {
    dd_opt::uv::UvOptions o;
    o.method = method;
    o.tolerance = 1e-6;
    o.subdomains = 3;
    const dd_opt::uv::UvResult r = dd_opt::uv::parameterize(cap, o);
    INFO(method << ": " << r.summary.brief_report() << "; Ceres " << ceres_energy);
    CHECK(r.summary.converged());
    CHECK(r.flipped == 0);
    CHECK(r.energy == doctest::Approx(ceres_energy).epsilon(1e-6));
    CHECK(r.total_area == doctest::Approx(area).epsilon(1e-12));
  }
}
