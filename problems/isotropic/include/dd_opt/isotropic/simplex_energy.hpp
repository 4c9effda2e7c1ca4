#pragma once
/// @file
/// `SimplexEnergy<Model, d>`: Σ_e w_e Ψ(F_e) over the triangles (d = 2) or tetrahedra (d = 3)
/// of a mesh, modelling `dd_opt::ElementEnergy`.
///
/// ```cpp
/// using namespace dd_opt::isotropic;
/// SimplexEnergy<FixedCorotational, 3> elastic(V, T, FixedCorotational{mu, lambda});
/// elastic.set_scale(h * h);                          // w_e = |rest volume| · h²
/// dd_opt::ElementObjective objective(num_nodes, inertia, std::move(elastic));
/// ```
///
/// * **Element** e with nodes (n₀ … n_d): D_s = [x₁−x₀, …, x_d−x₀], F = D_s D_m⁻¹.
/// * **Weight** w_e = rest measure × `scale()`. From a rest mesh the measure is
///   |det D_m| / d! (the absolute value: a negatively oriented rest element gets a positive weight,
///   and F = I at rest either way); from explicit D_m matrices it is the given weight.
/// * **eval**: value w_e Ψ(F), gradient w_e Gᵀ vec(P), Hessian w_e Gᵀ [∂P/∂F]₊ G (PSD), with
///   G = ∂vec(F)/∂x applied implicitly through the singular-value modes (no dense G products):
///   the d²×d² block of nodes 1…d is assembled from the modes, node 0's rows and columns are
///   minus its block sums (so block rows of H sum to zero).
///   A value-only call takes the singular-values-only path (`density_value`) and returns bitwise
///   the same value as a call with gradient and Hessian.
/// * **Barrier models** (`Model::kNeedsPositiveDeterminant`): `eval` returns +∞ for det F ≤ 0
///   (without writing g, H) and the class provides `max_feasible_step`.
/// * **Models**: one model for all elements (stored once) or one per element.
///
/// `eval` is `const` and thread safe.

#include "dd_opt/core/types.hpp"
#include "dd_opt/energy/element_energy.hpp"
#include "dd_opt/isotropic/density.hpp"
#include "dd_opt/isotropic/max_step.hpp"
#include "dd_opt/isotropic/model.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dd_opt::isotropic {

template <class Model, int d>
  requires IsotropicModel<Model, d>
class SimplexEnergy {
 public:
  static constexpr int kNodes = d + 1;
  static constexpr int kDofsPerNode = d;
  using ElementVector = LocalVector<d + 1, d>;
  using ElementMatrix = LocalMatrix<d + 1, d>;
  using Simplex = std::array<Index, d + 1>;

  /// From a rest mesh: `rest_vertices` n×d, `simplices` m×(d+1) (node indices).
  /// @throws std::invalid_argument for wrong shapes, indices out of range, or a degenerate
  ///         (zero-measure) or non-finite rest element.
  SimplexEnergy(const Eigen::MatrixXd& rest_vertices, const Eigen::MatrixXi& simplices, Model model)
      : SimplexEnergy(rest_vertices, simplices, std::vector<Model>{std::move(model)}) {}

  /// From a rest mesh, with one model per element (`models.size() == simplices.rows()`, or 1).
  SimplexEnergy(const Eigen::MatrixXd& rest_vertices, const Eigen::MatrixXi& simplices, std::vector<Model> models)
      : models_(std::move(models)) {
    if (rest_vertices.cols() != d)
      throw std::invalid_argument("SimplexEnergy: rest_vertices must have " + std::to_string(d) + " columns, got " +
                                  std::to_string(rest_vertices.cols()));
    if (simplices.cols() != d + 1)
      throw std::invalid_argument("SimplexEnergy: simplices must have " + std::to_string(d + 1) + " columns, got " +
                                  std::to_string(simplices.cols()));
    const Index m = static_cast<Index>(simplices.rows());
    simplices_.resize(m);
    dm_inverse_.resize(m);
    rest_measure_.resize(m);
    double factorial = 1.0;
    for (int k = 2; k <= d; ++k) factorial *= k;
    for (Index e = 0; e < m; ++e) {
      for (int a = 0; a <= d; ++a) {
        const int v = simplices(e, a);
        if (v < 0 || v >= rest_vertices.rows())
          throw std::invalid_argument("SimplexEnergy: element " + std::to_string(e) + " refers to vertex " +
                                      std::to_string(v) + ", outside [0, " + std::to_string(rest_vertices.rows()) + ")");
        simplices_[e][a] = v;
      }
      Mat<d> Dm;
      for (int k = 0; k < d; ++k)
        Dm.col(k) = (rest_vertices.row(simplices(e, k + 1)) - rest_vertices.row(simplices(e, 0))).transpose();
      const double det = Dm.determinant();
      check_rest_element(e, det, Dm);
      dm_inverse_[e] = Dm.inverse();
      rest_measure_[e] = std::abs(det) / factorial;
    }
    check_models();
  }

  /// From per-element rest edge matrices D_m (d×d, e.g. triangles in per-triangle 2D frames of a
  /// surface for UV maps) and weights (the rest measure of each element, usually its area).
  /// @throws std::invalid_argument for mismatched sizes, a singular D_m, or a weight that is
  ///         negative or not finite.
  SimplexEnergy(std::vector<Simplex> simplices, const std::vector<Mat<d>>& rest_edge_matrices,
                std::vector<double> weights, Model model)
      : SimplexEnergy(std::move(simplices), rest_edge_matrices, std::move(weights),
                      std::vector<Model>{std::move(model)}) {}

  SimplexEnergy(std::vector<Simplex> simplices, const std::vector<Mat<d>>& rest_edge_matrices,
                std::vector<double> weights, std::vector<Model> models)
      : simplices_(std::move(simplices)), rest_measure_(std::move(weights)), models_(std::move(models)) {
    const std::size_t m = simplices_.size();
    if (rest_edge_matrices.size() != m || rest_measure_.size() != m)
      throw std::invalid_argument("SimplexEnergy: " + std::to_string(m) + " simplices but " +
                                  std::to_string(rest_edge_matrices.size()) + " rest edge matrices and " +
                                  std::to_string(rest_measure_.size()) + " weights");
    dm_inverse_.resize(m);
    for (std::size_t e = 0; e < m; ++e) {
      for (int a = 0; a <= d; ++a)
        if (simplices_[e][a] < 0)
          throw std::invalid_argument("SimplexEnergy: element " + std::to_string(e) + " has a negative node index");
      check_rest_element(static_cast<Index>(e), rest_edge_matrices[e].determinant(), rest_edge_matrices[e]);
      if (!(rest_measure_[e] >= 0.0) || !std::isfinite(rest_measure_[e]))
        throw std::invalid_argument("SimplexEnergy: element " + std::to_string(e) + " has weight " +
                                    std::to_string(rest_measure_[e]) + " (must be finite and >= 0)");
      dm_inverse_[e] = rest_edge_matrices[e].inverse();
    }
    check_models();
  }

  // ---- ElementEnergy -------------------------------------------------------------------------

  Index num_elements() const { return static_cast<Index>(simplices_.size()); }
  Simplex element_nodes(Index e) const { return simplices_[e]; }

  /// Value w_e Ψ(F); gradient and PSD Hessian (`hessian_projection()`) into `*g`, `*H` when
  /// not null.
  double eval(Index e, const ElementVector& x, ElementVector* g, ElementMatrix* H) const {
    return evaluate(e, x, g, H, projection_);
  }

  /// The exact (unprojected) element Hessian. Leaves H unwritten (and is meaningless) outside
  /// the model's domain.
  void exact_hessian(Index e, const ElementVector& x, ElementMatrix& H) const {
    evaluate(e, x, nullptr, &H, Projection::kNone);
  }

  /// For barrier models: the first t > 0 at which det F(x + t·dx) = 0, +∞ if none (0 if x is
  /// already invalid). det F > 0 on [0, t); never overestimates (`max_step.hpp`).
  double max_feasible_step(Index e, const ElementVector& x, const ElementVector& dx) const
    requires Model::kNeedsPositiveDeterminant
  {
    if (!is_valid(e, x)) return 0.0;
    // det F = det D_s · det D_m⁻¹: keeping the sign of det D_s(x) keeps det F > 0.
    return max_non_inverting_step<d>(edge_matrix(x), edge_matrix(dx));
  }

  /// For barrier models: the domain constraint det F (positive exactly in the domain) and its
  /// gradient, ∂det F/∂D_s = cof(F) D_m⁻ᵀ per edge column, node 0 minus their sum. Defined at
  /// inverted states too (cof(F) needs no inverse).
  double domain_constraint(Index e, const ElementVector& x, ElementVector* gradient) const
    requires Model::kNeedsPositiveDeterminant
  {
    const Mat<d> F = deformation_gradient(e, x);
    if (gradient) {
      Mat<d> cofactor;
      if constexpr (d == 2) {
        cofactor << F(1, 1), -F(1, 0), -F(0, 1), F(0, 0);
      } else {
        cofactor.col(0) = F.col(1).cross(F.col(2));
        cofactor.col(1) = F.col(2).cross(F.col(0));
        cofactor.col(2) = F.col(0).cross(F.col(1));
      }
      const Mat<d> dD = cofactor * dm_inverse_[e].transpose();  // column k: node k+1
      gradient->template head<d>() = -dD.rowwise().sum();
      for (int k = 0; k < d; ++k) gradient->template segment<d>((k + 1) * d) = dD.col(k);
    }
    return detail::determinant(F);
  }

  /// Whether x is in the model's domain: det F > 0 for barrier models, finite F otherwise.
  bool is_valid(Index e, const ElementVector& x) const {
    const Mat<d> F = deformation_gradient(e, x);
    if constexpr (Model::kNeedsPositiveDeterminant) {
      return detail::determinant(F) > 0.0;
    } else {
      return F.allFinite();
    }
  }

  // ---- Accessors -----------------------------------------------------------------------------

  /// The PSD Hessian `eval` gives: kClampNegative (default, the projected Newton Hessian),
  /// kSecant (SLIM's proxy stiffness in σ-space modes) or kSlim (SLIM's surrogate Hessian);
  /// kNone is refused (`exact_hessian` gives it).
  Projection hessian_projection() const { return projection_; }
  void set_hessian_projection(Projection p) {
    if (p == Projection::kNone) throw std::invalid_argument("SimplexEnergy: eval's Hessian must be PSD (not kNone)");
    projection_ = p;
  }

  /// Global factor of every element weight (e.g. h² for time stepping); default 1.
  double scale() const { return scale_; }
  /// @throws std::invalid_argument unless `s` is finite and ≥ 0.
  void set_scale(double s) {
    if (!(s >= 0.0) || !std::isfinite(s))
      throw std::invalid_argument("SimplexEnergy::set_scale: scale must be finite and >= 0, got " + std::to_string(s));
    scale_ = s;
  }
  /// Rest measure of element e (|det D_m|/d!, or the weight given at construction).
  double rest_volume(Index e) const { return rest_measure_[e]; }
  /// w_e = rest_volume(e) · scale().
  double weight(Index e) const { return rest_measure_[e] * scale_; }
  const Mat<d>& rest_edge_inverse(Index e) const { return dm_inverse_[e]; }
  const Model& model(Index e) const { return models_.size() == 1 ? models_[0] : models_[e]; }
  /// Bytes of the per-element data one evaluation of an element reads: its stencil, D_m⁻¹, its
  /// rest measure and, when elements have models of their own, its model (the memory an
  /// evaluation of all elements must stream, besides the positions).
  std::size_t element_data_bytes() const {
    return sizeof(Simplex) + sizeof(Mat<d>) + sizeof(double) + (models_.size() > 1 ? sizeof(Model) : 0);
  }
  /// Whether one model is shared by all elements.
  bool uniform_model() const { return models_.size() == 1; }

  /// F = D_s(x) D_m⁻¹ for element e at local DOFs x.
  Mat<d> deformation_gradient(Index e, const ElementVector& x) const { return edge_matrix(x) * dm_inverse_[e]; }

  /// ‖∂²Ψ/∂F²(I)‖_F² of `model` in this dimension (see `rest_tangent_frobenius_sq`).
  static double rest_tangent_frobenius_sq(const Model& model) {
    return isotropic::rest_tangent_frobenius_sq<d, Model>(model);
  }

 private:
  static Mat<d> edge_matrix(const ElementVector& x) {
    Mat<d> D;
    for (int k = 0; k < d; ++k) D.col(k) = x.template segment<d>((k + 1) * d) - x.template head<d>();
    return D;
  }

  static void check_rest_element(Index e, double det, const Mat<d>& Dm) {
    if (!(det != 0.0) || !std::isfinite(det) || !Dm.allFinite())
      throw std::invalid_argument("SimplexEnergy: rest element " + std::to_string(e) +
                                  " is degenerate or not finite (det D_m = " + std::to_string(det) + ")");
  }

  void check_models() const {
    if (models_.size() != 1 && models_.size() != simplices_.size())
      throw std::invalid_argument("SimplexEnergy: need 1 model or one per element (" +
                                  std::to_string(simplices_.size()) + "), got " + std::to_string(models_.size()));
  }

  double evaluate(Index e, const ElementVector& x, ElementVector* g, ElementMatrix* H, Projection projection) const {
    const Mat<d>& B = dm_inverse_[e];
    const Mat<d> F = edge_matrix(x) * B;
    const Model& mdl = model(e);
    const double w = weight(e);
    if constexpr (Model::kNeedsPositiveDeterminant) {
      if (!(detail::determinant(F) > 0.0)) return std::numeric_limits<double>::infinity();
    }
    if (!g && !H) return w * mdl.psi(signed_singular_values(F));
    const SignedSvd<d> svd = signed_svd(F);
    // Hh.col(k) = Vᵀ g_{k+1}, g_n the gradient of shape function n (n ≥ 1): g_n = B.row(n−1)ᵀ;
    // node 0's is minus their sum.
    const Mat<d> Hh = svd.V.transpose() * B.transpose();
    if (g) {
      const Vec<d> dpsi = mdl.dpsi(svd.sigma);
      const Mat<d> Gm = (w * (svd.U * dpsi.asDiagonal())) * Hh;  // column k: gradient of node k+1
      g->template head<d>() = -Gm.rowwise().sum();
      for (int k = 0; k < d; ++k) g->template segment<d>((k + 1) * d) = Gm.col(k);
    }
    if (H && projection == Projection::kSlim) {
      if (const std::optional<Vec<d>> c = secant_stiffness<d>(mdl, svd.sigma)) {
        // SLIM's surrogate Hessian: block (a, b) = w (∇N_a · ∇N_b) S, S = U diag(c) Uᵀ.
        const Mat<d> S = svd.U * c->asDiagonal() * svd.U.transpose();
        Eigen::Matrix<double, d + 1, d> G;  // row a: ∇N_a on the rest element
        G.template bottomRows<d>() = B;
        G.row(0) = -B.colwise().sum();
        const Eigen::Matrix<double, d + 1, d + 1> L = G * G.transpose();
        for (int a = 0; a <= d; ++a)
          for (int b = 0; b <= d; ++b) H->template block<d, d>(a * d, b * d) = (w * L(a, b)) * S;
        return w * mdl.psi(svd.sigma);
      }
    }
    if (H) {
      const SigmaSpaceHessian<d> S = sigma_space_hessian<d>(mdl, svd.sigma, projection);
      Eigen::Matrix<double, d * d, d * d> K;
      assemble_modal_hessian<d, d>(svd.U, Hh, S, w, K);
      simplex_hessian_from_nodes<d>(K, *H);
    }
    return w * mdl.psi(svd.sigma);
  }

  std::vector<Simplex> simplices_;
  std::vector<Mat<d>> dm_inverse_;
  Projection projection_ = Projection::kClampNegative;
  std::vector<double> rest_measure_;
  std::vector<Model> models_;
  double scale_ = 1.0;
};

}  // namespace dd_opt::isotropic
