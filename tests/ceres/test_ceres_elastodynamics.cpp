// Reference check of the production elastodynamics time step: one backward-Euler step of
// dd_opt::elastodynamics::Simulation (its own objective, masses, predictor, handles and stopping)
// on a 4 × 2 × 2 box of cubes (96 tets, 45 nodes) under the "twistnsns" script, for the Fixed
// Corotational and the Stable Neo-Hookean material, compared with a minimum Ceres computes from
// the same energy written independently here.
//
// The energy (simulation.hpp), written from the physics, not from the library:
//
//     E(x) = Σ_free i ½ mᵢ ‖xᵢ − x̃ᵢ‖² + h² Σₑ Vₑ Ψ(Fₑ),   x̃ = xⁿ + h vⁿ + h² g,
//
//   * lumped masses mᵢ = Σ_{e ∋ i} ρ Vₑ / 4, Vₑ = |det Dₘ| / 6, Fₑ = D_s D_m⁻¹;
//   * Lamé parameters μ = E / (2(1 + ν)), λ = E ν / ((1 + ν)(1 − 2ν));
//   * FCR: Ψ = μ ‖F − R‖² + λ/2 (J − 1)², R the rotation of F's polar decomposition (computed by
//     Newton's polar iteration, differentiable by Jets); J = det F;
//   * SNH, the library's variant (Smith et al. 2018 without the log term, DOT's), with Smith's
//     re-parametrisation (the scene default): λ_s = λ + μ, α = 1 + μ / λ_s,
//     Ψ = ½ [μ (‖F‖² − 3) + λ_s (J − α)²]  (Ψ(I) = μ² / (2 λ_s), a constant kept as the library does);
//   * handles: the script's border slabs (x < 1 % of the x-extent from either end) rotate by
//     ∓0.4π rad/s about the x-parallel axis through the bbox centre and move by ∓1.2 m/s along x;
//     pinned nodes contribute no inertia (their x̃ is their prescribed position).
//
// Each term is a ceres::AutoDiffFirstOrderFunction of its 12 (tet) or 3 (node) DOFs. Ceres'
// line-search BFGS minimizes the sum over the free DOFs from the production warm start (x̃ on free
// nodes). The reference is valid for non-inverted tets only (it fails an evaluation with
// det F ≤ 0, which Ceres' line search treats as an infeasible trial); the minimum has none.
// dd_opt's PN and DOT steps must reach it: energies to 1e-8 (relative), positions to 1e-6.

#include "ceres_first.hpp"  // before doctest: see there

#include "element_sum.hpp"

#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace {

using ceres_check::part;
using dd_opt::elastodynamics::MaterialModel;
using dd_opt::elastodynamics::WarmStart;

constexpr int kNx = 4, kNy = 2, kNz = 2;
constexpr double kSpacing = 0.25;  // the box is [0, 1] × [0, 0.5]²: already normalized (size 1)
constexpr double kYoung = 1e5, kPoisson = 0.4, kDensity = 1000.0, kDt = 0.1;
constexpr double kGravityY = -9.80665;
constexpr double kOmega = 0.4 * std::numbers::pi, kSpeed = 1.2;  // twistnsns

struct Box {
  Eigen::MatrixXd rest;  // n × 3
  Eigen::MatrixXi tets;  // m × 4, positively oriented
};

/// The box of cubes, each split into the 6 tets of its Kuhn triangulation.
Box make_box() {
  Box b;
  auto id = [](int i, int j, int k) { return (k * (kNy + 1) + j) * (kNx + 1) + i; };
  b.rest.resize((kNx + 1) * (kNy + 1) * (kNz + 1), 3);
  for (int k = 0; k <= kNz; ++k)
    for (int j = 0; j <= kNy; ++j)
      for (int i = 0; i <= kNx; ++i) b.rest.row(id(i, j, k)) << i * kSpacing, j * kSpacing, k * kSpacing;
  constexpr int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  b.tets.resize(6 * kNx * kNy * kNz, 4);
  int t = 0;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i)
        for (const auto& p : kPerm) {
          int c[3] = {i, j, k};
          std::array<int, 4> tet{id(i, j, k), 0, 0, 0};
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          Eigen::Matrix3d D;
          for (int s = 0; s < 3; ++s) D.col(s) = (b.rest.row(tet[s + 1]) - b.rest.row(tet[0])).transpose();
          if (D.determinant() < 0) std::swap(tet[2], tet[3]);
          b.tets.row(t++) << tet[0], tet[1], tet[2], tet[3];
        }
  return b;
}

// ---- the reference's terms ----------------------------------------------------------------------

struct TetTerm {
  double dm_inv[9];  // row-major
  double weight;     // h² V
};

/// h² V Ψ_FCR(F).
struct FcrTet : TetTerm {
  double mu, lambda;
  template <class T>
  bool operator()(const T* x, T* e) const {
    T F[9], R[9];
    ceres_check::tet_deformation_gradient(x, dm_inv, F);
    const T J = ceres_check::det3(F);
    if (!(part(J) > 0.0) || !ceres_check::polar_rotation(F, R)) return false;
    T dev(0.0);
    for (int i = 0; i < 9; ++i) dev += (F[i] - R[i]) * (F[i] - R[i]);
    *e = weight * (mu * dev + 0.5 * lambda * (J - 1.0) * (J - 1.0));
    return true;
  }
};

/// h² V Ψ_SNH(F).
struct SnhTet : TetTerm {
  double mu, lambda_s, alpha;
  template <class T>
  bool operator()(const T* x, T* e) const {
    T F[9];
    ceres_check::tet_deformation_gradient(x, dm_inv, F);
    const T J = ceres_check::det3(F);
    if (!(part(J) > 0.0)) return false;
    T f2(0.0);
    for (int i = 0; i < 9; ++i) f2 += F[i] * F[i];
    *e = weight * (0.5 * (mu * (f2 - 3.0) + lambda_s * (J - alpha) * (J - alpha)));
    return true;
  }
};

/// ½ m ‖x − x̃‖².
struct NodeInertia {
  double mass, target[3];
  template <class T>
  bool operator()(const T* x, T* e) const {
    T s(0.0);
    for (int k = 0; k < 3; ++k) s += (x[k] - target[k]) * (x[k] - target[k]);
    *e = 0.5 * mass * s;
    return true;
  }
};

/// The Lamé parameters from (E, ν).
struct Constants {
  double mu, lambda;
};
Constants lame() {
  return {kYoung / (2.0 * (1.0 + kPoisson)), kYoung * kPoisson / ((1.0 + kPoisson) * (1.0 - 2.0 * kPoisson))};
}

/// The step's Dirichlet data and predictor, from the script's rules.
struct StepData {
  std::vector<char> fixed;  // per DOF
  Eigen::VectorXd start;    // handles prescribed, free nodes at x̃ (the production warm start 2)
  Eigen::VectorXd x_tilde;  // free nodes only meaningful
  int num_fixed_nodes = 0;
};

StepData step_data(const Box& box) {
  const Eigen::Index n = box.rest.rows();
  const Eigen::Vector3d lo = box.rest.colwise().minCoeff(), hi = box.rest.colwise().maxCoeff();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double slab = 0.01 * (hi.x() - lo.x());
  StepData s;
  s.fixed.assign(3 * n, 0);
  s.start.resize(3 * n);
  s.x_tilde.resize(3 * n);
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector3d p = box.rest.row(v).transpose();
    const bool left = p.x() < lo.x() + slab, right = p.x() > hi.x() - slab;
    // xⁿ = rest, vⁿ = 0: x̃ = xⁿ + h² g.
    const Eigen::Vector3d xt = p + kDt * kDt * Eigen::Vector3d(0.0, kGravityY, 0.0);
    s.x_tilde.segment<3>(3 * v) = xt;
    if (left || right) {
      const double sign = left ? -1.0 : 1.0;
      const double a = sign * kOmega * kDt, c = std::cos(a), sn = std::sin(a);
      const double y = p.y() - centre.y(), z = p.z() - centre.z();
      s.start.segment<3>(3 * v) << p.x() + sign * kSpeed * kDt, centre.y() + c * y - sn * z, centre.z() + sn * y + c * z;
      for (int k = 0; k < 3; ++k) s.fixed[3 * v + k] = 1;
      ++s.num_fixed_nodes;
    } else {
      s.start.segment<3>(3 * v) = xt;
    }
  }
  return s;
}

/// The reference energy of the step: elastic terms in group 1, inertia in group 0.
std::unique_ptr<ceres_check::ElementSum> reference_energy(const Box& box, const StepData& step, MaterialModel model) {
  auto f = std::make_unique<ceres_check::ElementSum>(step.start, step.fixed);
  const Constants l = lame();
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(box.rest.rows());
  for (Eigen::Index e = 0; e < box.tets.rows(); ++e) {
    Eigen::Matrix3d Dm;
    for (int c = 0; c < 3; ++c) Dm.col(c) = (box.rest.row(box.tets(e, c + 1)) - box.rest.row(box.tets(e, 0))).transpose();
    const double V = std::abs(Dm.determinant()) / 6.0;
    for (int a = 0; a < 4; ++a) mass[box.tets(e, a)] += kDensity * V / 4.0;
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> inv = Dm.inverse();
    TetTerm base;
    std::copy(inv.data(), inv.data() + 9, base.dm_inv);
    base.weight = kDt * kDt * V;
    std::array<int, 12> dofs;
    for (int a = 0; a < 4; ++a)
      for (int k = 0; k < 3; ++k) dofs[3 * a + k] = 3 * box.tets(e, a) + k;
    if (model == MaterialModel::kFCR) {
      auto* t = new FcrTet;
      static_cast<TetTerm&>(*t) = base;
      t->mu = l.mu;
      t->lambda = l.lambda;
      f->add<12>(dofs, t, 1);
    } else {
      auto* t = new SnhTet;
      static_cast<TetTerm&>(*t) = base;
      t->mu = l.mu;
      t->lambda_s = l.lambda + l.mu;
      t->alpha = 1.0 + l.mu / t->lambda_s;
      f->add<12>(dofs, t, 1);
    }
  }
  for (Eigen::Index v = 0; v < box.rest.rows(); ++v) {
    if (step.fixed[3 * v]) continue;
    auto* t = new NodeInertia;
    t->mass = mass[v];
    for (int k = 0; k < 3; ++k) t->target[k] = step.x_tilde[3 * v + k];
    f->add<3>({int(3 * v), int(3 * v + 1), int(3 * v + 2)}, t, 0);
  }
  return f;
}

dd_opt::elastodynamics::Scene make_scene(MaterialModel model, const std::string& method) {
  dd_opt::elastodynamics::Scene s;
  s.name = "ceres-box";
  s.mesh.path = "in-memory box";  // the mesh is passed to Simulation::create
  s.mesh.dimension = 3;
  s.size = 1.0;
  s.material.model = model;
  s.material.young = kYoung;
  s.material.poisson = kPoisson;
  s.material.density = kDensity;
  s.material.snh_parametrization = dd_opt::elastodynamics::SnhParametrization::kSmith;
  s.time.dt = kDt;
  s.time.frames = 1;
  s.gravity.enabled = true;
  s.gravity.vector = {0.0, kGravityY, 0.0};
  s.script.name = "twistnsns";
  s.script.handle_ratio = 0.01;
  s.warm_start = WarmStart::kPredictor;
  s.solver.method = method;
  s.solver.subdomains = 3;
  s.tolerance.cn = 1e-10;
  return s;
}

void check_step(MaterialModel model) {
  const Box box = make_box();
  {  // Simulation::create normalizes the rest shape; this one is already normalized.
    Eigen::MatrixXd normalized = box.rest;
    dd_opt::elastodynamics::normalize_rest_positions(normalized, std::nullopt, 1.0);
    REQUIRE(normalized == box.rest);
  }
  const StepData step = step_data(box);
  REQUIRE(step.num_fixed_nodes == 18);  // the x = 0 and x = 1 faces
  const auto energy = reference_energy(box, step, model);
  REQUIRE(std::isfinite(energy->value(step.start)));
  const ceres_check::CeresMinimum ref = ceres_check::ceres_minimize(*energy, step.start);
  INFO("Ceres: " << ref.summary.BriefReport() << ", gradient max-norm " << ref.gradient_max_norm);
  // Ceres stops on its function tolerance with a gradient max-norm of 1e-8 to 1e-6 (measured
  // 2.3e-7 FCR, 1.8e-8 SNH; 1.1e-6 with μ changed by 1e-6): its positions are then within a few
  // 1e-8 of the minimum (the inertia alone puts the lumped masses, ~5 per DOF, in its Hessian).
  CHECK(ref.gradient_max_norm < 1e-5);
  // A nonlinear step: large motions, and the elastic term a real share of the energy.
  Eigen::VectorXd rest_dofs(3 * box.rest.rows());
  for (Eigen::Index v = 0; v < box.rest.rows(); ++v) rest_dofs.segment<3>(3 * v) = box.rest.row(v).transpose();
  CHECK((ref.x - rest_dofs).cwiseAbs().maxCoeff() > 0.1);
  const double elastic = energy->group_value(ref.x, 1), inertia = energy->group_value(ref.x, 0);
  INFO("elastic " << elastic << ", inertia " << inertia);
  CHECK(elastic > 0.2 * ref.energy);
  CHECK(inertia > 0.05 * ref.energy);

  for (const std::string method : {"pn", "dot"}) {
    CAPTURE(method);
    const auto sim = dd_opt::elastodynamics::Simulation::create(make_scene(model, method), box.rest, box.tets);
    REQUIRE(sim->num_fixed_nodes() == step.num_fixed_nodes);
    const dd_opt::elastodynamics::FrameRecord rec = sim->step();
    const dd_opt::SolverSummary& s = sim->last_summary();
    INFO(s.brief_report());
    CHECK(rec.converged);
    const Eigen::MatrixXd P = sim->positions();
    Eigen::VectorXd x(P.size());
    for (Eigen::Index v = 0; v < P.rows(); ++v) x.segment<3>(3 * v) = P.row(v).transpose();
    const double rel = std::abs(s.final_energy - ref.energy) / std::abs(ref.energy);
    const double dx = (x - ref.x).cwiseAbs().maxCoeff();
    MESSAGE(method << (model == MaterialModel::kFCR ? " FCR" : " SNH") << ": energy " << s.final_energy
                   << " vs Ceres " << ref.energy << " (rel " << rel << "), max |x - x_ceres| = " << dx << " ("
                   << s.iterations << " iterations; Ceres " << ref.summary.iterations.size() - 1 << ")");
    CHECK(rel <= 1e-8);
    CHECK(dx <= 1e-6);
    // The two energies agree pointwise too, at dd_opt's result (handles included).
    CHECK(energy->value(x) == doctest::Approx(s.final_energy).epsilon(1e-12));
  }
}

}  // namespace

TEST_CASE("elastodynamics: one FCR backward-Euler step of Simulation (PN, DOT) matches the Ceres minimum") {
  check_step(MaterialModel::kFCR);
}

TEST_CASE("elastodynamics: one SNH backward-Euler step of Simulation (PN, DOT) matches the Ceres minimum") {
  check_step(MaterialModel::kSNH);
}
