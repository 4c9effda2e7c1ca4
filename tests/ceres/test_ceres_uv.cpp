// Reference check of the UV problem: symmetric Dirichlet of a small disk (288 triangles)
// written independently here as a ceres::FirstOrderFunction (per-triangle analytic gradient in
// F form, its own rest frames), minimized by Ceres' BFGS from the same harmonic start, which
// must end in ceres::CONVERGENCE; the minimum must match dd_opt's (PN, DOT, L-BFGS): energies to
// 1e-8 (relative), positions to 1e-6 (max abs) modulo a rigid motion. The energy is invariant
// under rigid motions of the map; Ceres leaves them free while dd_opt pins a slice of them
// (parameterize.hpp), so Ceres' map is first moved onto dd_opt's by the best rotation and
// translation (Kabsch, no scaling).
#include "ceres_first.hpp"

#include "element_sum.hpp"

#include "../uv/disk_meshes.hpp"
#include "dd_opt/uv/parameterize.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <string>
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

TEST_CASE("uv: symmetric Dirichlet minimum of a 288-triangle cap matches Ceres BFGS (energy, and positions modulo a rigid motion)") {
  const dd_opt::mesh::SurfaceMesh cap = uv_test::spherical_cap(12, 12, 1.5);
  const dd_opt::uv::DiskInfo disk = dd_opt::uv::check_disk(cap);
  const dd_opt::uv::InitialMap start = dd_opt::uv::harmonic_initial_map(cap, disk.boundary);
  std::vector<double> u(2 * cap.vertices.rows());
  for (Eigen::Index v = 0; v < cap.vertices.rows(); ++v) {
    u[2 * v] = start.uv(v, 0);
    u[2 * v + 1] = start.uv(v, 1);
  }
  const SymmetricDirichletUv energy(cap);
  ceres::GradientProblem problem(new ceres_check::Borrowed(energy));
  ceres::GradientProblemSolver::Options options;
  // Dense BFGS (338 DOFs): it ends nearer the minimum than L-BFGS (measured: within 4e-8 of PN's
  // positions, L-BFGS 1.5e-7).
  options.line_search_direction_type = ceres::BFGS;
  options.max_num_iterations = 20000;
  options.gradient_tolerance = 1e-12;
  options.function_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, u.data(), &summary);
  INFO(summary.BriefReport());
  REQUIRE(std::isfinite(summary.final_cost));
  REQUIRE(summary.termination_type == ceres::CONVERGENCE);
  Eigen::MatrixXd ceres_uv(cap.vertices.rows(), 2);
  for (Eigen::Index v = 0; v < cap.vertices.rows(); ++v) ceres_uv.row(v) << u[2 * v], u[2 * v + 1];
  double area = 0.0;
  std::vector<double> areas;
  dd_opt::uv::rest_frames(cap, areas);
  for (double a : areas) area += a;
  const double ceres_energy = summary.final_cost;
  {  // Ceres stops on its function tolerance; its gradient is then small (measured 2.3e-7).
    std::vector<double> g(u.size());
    double cost = 0.0;
    REQUIRE(energy.Evaluate(u.data(), &cost, g.data()));
    double gmax = 0.0;
    for (double gi : g) gmax = std::max(gmax, std::abs(gi));
    INFO("Ceres gradient max-norm " << gmax);
    CHECK(gmax < 1e-6);
  }
  // A real minimization: well below the harmonic start's energy.
  CHECK(ceres_energy < 0.99 * summary.initial_cost);
  for (const std::string method : {"pn", "dot", "lbfgs"}) {
    dd_opt::uv::UvOptions o;
    o.method = method;
    // CN tolerance 1e-10 (gradient target 1.2e-8) for PN and DOT. Plain L-BFGS (scaled identity)
    // cannot get there: its line search fails in the rounding-noise band at |g| ≈ 3e-7 (measured,
    // 1528 iterations); it gets 1e-8 (target 1.2e-6), where this ill-conditioned map is still
    // ~7e-6 from the minimum (measured 6.7e-6), so its positions are held to 2e-5.
    o.tolerance = method == "lbfgs" ? 1e-8 : 1e-10;
    o.subdomains = 3;
    const dd_opt::uv::UvResult r = dd_opt::uv::parameterize(cap, o);
    const double rel = std::abs(r.energy - ceres_energy) / ceres_energy;
    const Eigen::MatrixXd aligned = ceres_check::align_rigidly(ceres_uv, r.uv);
    const double dx = (aligned - r.uv).cwiseAbs().maxCoeff();
    MESSAGE("uv, " << method << ": energy " << r.energy << " vs Ceres " << ceres_energy << " (rel " << rel
                   << "), max |uv - uv_ceres| after alignment " << dx << ", before "
                   << (ceres_uv - r.uv).cwiseAbs().maxCoeff() << " (" << r.summary.iterations << " iterations; Ceres "
                   << summary.iterations.size() - 1 << ")");
    INFO(method << ": " << r.summary.brief_report() << "; Ceres " << ceres_energy);
    CHECK(r.summary.converged());
    CHECK(r.flipped == 0);
    CHECK(rel <= 1e-8);
    CHECK(dx <= (method == "lbfgs" ? 2e-5 : 1e-6));
    CHECK(r.total_area == doctest::Approx(area).epsilon(1e-12));
    // The energies agree pointwise at dd_opt's map as well.
    std::vector<double> ur(2 * r.uv.rows());
    for (Eigen::Index v = 0; v < r.uv.rows(); ++v) ur[2 * v] = r.uv(v, 0), ur[2 * v + 1] = r.uv(v, 1);
    double at_dd_opt = 0.0;
    REQUIRE(energy.Evaluate(ur.data(), &at_dd_opt, nullptr));
    CHECK(at_dd_opt == doctest::Approx(r.energy).epsilon(1e-12));
  }
}
