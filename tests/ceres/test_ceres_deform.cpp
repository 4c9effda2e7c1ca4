// Reference checks of problems/deform against Ceres.
//
// 1. 2D static deformation of a small plate (8 × 4 squares, 64 triangles) with symmetric
//    Dirichlet, the left column held, the right column moved by (0.3, 0.2): 70 free DOFs.
//    Ceres minimizes the same energy, written once more here with its analytic gradient
//    (P = 2F − 2F⁻ᵀF⁻¹F⁻ᵀ per triangle) inside a ceres::FirstOrderFunction, with its line-search
//    L-BFGS from the same injective start; an inverted triangle makes Evaluate fail, which Ceres'
//    line search treats as an infeasible trial. dd_opt::deform's PN and DOT must reach its minimum.
// 2. The same plate, and a 4 × 2 × 2 box of cubes (96 tets, its x = 0 face held, its x = 1 face
//    turned by 25° about the x axis and moved by (0.1, 0, 0.05)), with deform's neo-Hookean
//    model (isotropic::NeoHookean, the barrier one; weight = rest area / volume |det D_m| / d!):
//
//        Ψ = μ/2 (‖F‖² − d) − μ ln J + λ/2 (ln J)²,   +∞ for J ≤ 0,
//
//    with DeformOptions::mu, lambda = 1, 4. Ceres' reference: one
//    ceres::AutoDiffFirstOrderFunction per element (element_sum.hpp), minimized by Ceres'
//    line-search BFGS from the same start. Energies to 1e-8 (relative), positions to 1e-6, and
//    Ceres must report CONVERGENCE.

#include "ceres_first.hpp"  // before doctest: see there

#include "element_sum.hpp"

#include "dd_opt/deform/deform.hpp"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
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
  REQUIRE(summary.termination_type == ceres::CONVERGENCE);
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

namespace {

constexpr double kNhMu = 1.0, kNhLambda = 4.0;

/// A Ψ_NH(F) (F = D_s D_m⁻¹, d = 2: 6 local DOFs).
struct NeoHookeanTriangle {
  double dm_inv[4];  // row-major
  double area;
  template <class T>
  bool operator()(const T* x, T* e) const {
    using std::log;
    const T a = x[2] - x[0], b = x[4] - x[0], c = x[3] - x[1], d = x[5] - x[1];  // D_s = [a b; c d]
    const T f00 = a * dm_inv[0] + b * dm_inv[2], f01 = a * dm_inv[1] + b * dm_inv[3];
    const T f10 = c * dm_inv[0] + d * dm_inv[2], f11 = c * dm_inv[1] + d * dm_inv[3];
    const T J = f00 * f11 - f01 * f10;
    if (!(ceres_check::part(J) > 0.0)) return false;
    const T lj = log(J);
    const T f2 = f00 * f00 + f01 * f01 + f10 * f10 + f11 * f11;
    *e = area * (0.5 * kNhMu * (f2 - 2.0) - kNhMu * lj + 0.5 * kNhLambda * lj * lj);
    return true;
  }
};

/// V Ψ_NH(F) (d = 3: 12 local DOFs).
struct NeoHookeanTet {
  double dm_inv[9];  // row-major
  double volume;
  template <class T>
  bool operator()(const T* x, T* e) const {
    using std::log;
    T F[9];
    ceres_check::tet_deformation_gradient(x, dm_inv, F);
    const T J = ceres_check::det3(F);
    if (!(ceres_check::part(J) > 0.0)) return false;
    const T lj = log(J);
    T f2(0.0);
    for (int i = 0; i < 9; ++i) f2 += F[i] * F[i];
    *e = volume * (0.5 * kNhMu * (f2 - 3.0) - kNhMu * lj + 0.5 * kNhLambda * lj * lj);
    return true;
  }
};

/// The neo-Hookean energy of a triangle or tet mesh over the DOFs not held by `handles`, with the
/// handles at their targets.
std::unique_ptr<ceres_check::ElementSum> neo_hookean_energy(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements,
                                                            const dd_opt::deform::Handles& handles, Eigen::VectorXd& start) {
  const int d = static_cast<int>(rest.cols());
  const Eigen::Index n = rest.rows();
  start.resize(n * d);
  for (Eigen::Index v = 0; v < n; ++v)
    for (int k = 0; k < d; ++k) start[v * d + k] = rest(v, k);
  std::vector<char> fixed(static_cast<std::size_t>(n * d), 0);
  for (std::size_t h = 0; h < handles.vertices.size(); ++h)
    for (int k = 0; k < d; ++k) {
      start[handles.vertices[h] * d + k] = handles.targets(static_cast<Eigen::Index>(h), k);
      fixed[static_cast<std::size_t>(handles.vertices[h] * d + k)] = 1;
    }
  auto f = std::make_unique<ceres_check::ElementSum>(start, fixed);
  for (Eigen::Index e = 0; e < elements.rows(); ++e) {
    Eigen::MatrixXd Dm(d, d);
    for (int c = 0; c < d; ++c) Dm.col(c) = (rest.row(elements(e, c + 1)) - rest.row(elements(e, 0))).transpose();
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> inv = Dm.inverse();
    if (d == 2) {
      auto* t = new NeoHookeanTriangle;
      std::copy(inv.data(), inv.data() + 4, t->dm_inv);
      t->area = std::abs(Dm.determinant()) / 2.0;
      std::array<int, 6> dofs;
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < 2; ++k) dofs[2 * a + k] = 2 * elements(e, a) + k;
      f->add<6>(dofs, t);
    } else {
      auto* t = new NeoHookeanTet;
      std::copy(inv.data(), inv.data() + 9, t->dm_inv);
      t->volume = std::abs(Dm.determinant()) / 6.0;
      std::array<int, 12> dofs;
      for (int a = 0; a < 4; ++a)
        for (int k = 0; k < 3; ++k) dofs[3 * a + k] = 3 * elements(e, a) + k;
      f->add<12>(dofs, t);
    }
  }
  return f;
}

void check_neo_hookean(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements, const dd_opt::deform::Handles& handles) {
  const int d = static_cast<int>(rest.cols());
  Eigen::VectorXd start;
  const auto energy = neo_hookean_energy(rest, elements, handles, start);
  REQUIRE(std::isfinite(energy->value(start)));
  const ceres_check::CeresMinimum ref = ceres_check::ceres_minimize(*energy, start);
  INFO("Ceres: " << ref.summary.BriefReport() << ", gradient max-norm " << ref.gradient_max_norm);
  CHECK(ref.gradient_max_norm < 1e-6);
  Eigen::MatrixXd reference(rest.rows(), d);
  for (Eigen::Index v = 0; v < rest.rows(); ++v)
    for (int k = 0; k < d; ++k) reference(v, k) = ref.x[v * d + k];
  // A real, nonlinear deformation of the free vertices.
  CHECK((reference - rest).cwiseAbs().maxCoeff() > 0.1);

  for (const std::string method : {"pn", "dot"}) {
    CAPTURE(method);
    dd_opt::deform::DeformOptions o;
    o.energy = dd_opt::deform::EnergyKind::kNeoHookean;
    o.mu = kNhMu;
    o.lambda = kNhLambda;
    o.method = method;
    o.tolerance = 1e-11;
    o.subdomains = 2;
    const dd_opt::deform::DeformResult r = dd_opt::deform::deform(rest, elements, handles, o);
    const double rel = std::abs(r.energy - ref.energy) / ref.energy;
    const double dx = (r.positions - reference).cwiseAbs().maxCoeff();
    MESSAGE("neo-Hookean " << d << "D, " << method << ": energy " << r.energy << " vs Ceres " << ref.energy << " (rel "
                           << rel << "), max |dx| " << dx << " (" << r.iterations << " iterations in " << r.increments
                           << " increments; Ceres " << ref.summary.iterations.size() - 1 << ")");
    INFO(r.to_json().dump(1));
    CHECK(r.converged);
    CHECK(r.flipped == 0);
    CHECK(rel <= 1e-8);
    CHECK(dx <= 1e-6);
    // The energies agree pointwise at dd_opt's result as well.
    Eigen::VectorXd x(r.positions.size());
    for (Eigen::Index v = 0; v < r.positions.rows(); ++v)
      for (int k = 0; k < d; ++k) x[v * d + k] = r.positions(v, k);
    CHECK(energy->value(x) == doctest::Approx(r.energy).epsilon(1e-12));
  }
}

}  // namespace

TEST_CASE("deform: neo-Hookean plate (2D), dd_opt PN and DOT reach the Ceres minimum") {
  const Plate plate = make_plate();
  check_neo_hookean(plate.rest, plate.triangles, plate.handles);
}

TEST_CASE("deform: neo-Hookean box of tets (3D), dd_opt PN and DOT reach the Ceres minimum") {
  Eigen::MatrixXd rest;
  Eigen::MatrixXi tets;
  dd_opt::deform::box_tet_mesh(4, 2, 2, 0.25, rest, tets);
  dd_opt::deform::Handles handles;
  std::vector<Eigen::RowVector3d> targets;
  const double a = 25.0 * std::numbers::pi / 180.0, c = std::cos(a), s = std::sin(a);
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    const Eigen::RowVector3d p = rest.row(v);
    if (p.x() == 0.0) {
      handles.vertices.push_back(static_cast<dd_opt::Index>(v));
      targets.push_back(p);
    } else if (p.x() == 1.0) {
      const double y = p.y() - 0.25, z = p.z() - 0.25;
      handles.vertices.push_back(static_cast<dd_opt::Index>(v));
      targets.emplace_back(p.x() + 0.1, 0.25 + c * y - s * z, 0.25 + s * y + c * z + 0.05);
    }
  }
  REQUIRE(handles.vertices.size() == 18);
  handles.targets.resize(static_cast<Eigen::Index>(targets.size()), 3);
  for (std::size_t k = 0; k < targets.size(); ++k) handles.targets.row(static_cast<Eigen::Index>(k)) = targets[k];
  check_neo_hookean(rest, tets, handles);
}
