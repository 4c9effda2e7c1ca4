#pragma once
/// @file
/// An objective composed at run time from the shipped element energies, for the module's
/// `Objective` and `solve`:
///
///     E(x) = Σ_simplices w_e Ψ_e(F_e) + Σ_springs ½ k_s (|x_b − x_a| − ℓ_s)² + ½ Σ_i m_i ‖x_i − t_i‖²
///
/// over n nodes in d = 2 or 3 dimensions, with fixed DOFs. Ψ_e is one of the isotropic models
/// of problems/isotropic, chosen per element; every simplex is kept positively oriented (each
/// model is evaluated as a barrier, Ψ = +∞ for det F ≤ 0, and the line search is clamped to the
/// largest non-inverting step), so a start must have no inverted simplex. The pieces are
/// stored here dimension-free; `build` turns them into one `ElementObjective` of three terms
/// (`SimplexEnergy` of a switched model, automatically differentiated springs, `NodalQuadratic`),
/// compiled once per dimension, and the methods of its `MethodRegistry`.

#include "dd_opt/core/types.hpp"
#include "dd_opt/solvers/solve_book.hpp"
#include "dd_opt/solvers/summary.hpp"

#include <Eigen/Core>

#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dd_opt::python {

enum class ModelKind {
  kFixedCorotational,
  kStableNeoHookean,
  kNeoHookean,
  kSymmetricDirichlet,
  kArap,
  kMips,
  kAmips,
  kConformal
};

/// A model and its parameters (μ, λ: Lamé parameters of the three elasticity models; s: AMIPS's
/// exponent scale).
struct ModelSpec {
  ModelKind kind = ModelKind::kNeoHookean;
  double mu = 1.0, lambda = 1.0, s = 1.0;
};

/// The accepted names: "fixed-corotational", "stable-neo-hookean", "neo-hookean",
/// "symmetric-dirichlet", "arap", "mips", "amips", "conformal".
std::span<const std::string_view> model_names();
/// `mu` and `lambda` (default 1) are the elasticity models' parameters, `s` (default 1) AMIPS's.
/// @throws std::invalid_argument for an unknown name (listing the known ones), a parameter the
///         model does not take or refuses, or conformal in 3D (it is a model of triangles).
ModelSpec parse_model(std::string_view name, int dim, std::optional<double> mu, std::optional<double> lambda,
                      std::optional<double> s);

/// What a solve is asked: the method and the options the caller set (unset ones keep the
/// method's defaults); a field the method does not use is refused by the registry.
struct SolveRequest {
  std::string method = "pn";
  std::optional<double> gradient_tolerance, relative_gradient_tolerance, function_tolerance, armijo;
  std::optional<int> max_iterations, min_iterations, history, subdomains, overlap_layers;
  bool keep_records = true;
  IterationCallback callback;
};

/// One objective of fixed dimension built from `Pieces`.
class TypedObjective {
 public:
  virtual ~TypedObjective() = default;
  /// Held by whoever evaluates or solves: the evaluation buffers serve one caller at a time.
  /// Recursive, so that a solve's callback, which runs on the solving thread, may evaluate.
  std::recursive_mutex in_use;
  virtual double value(const Vector& x) const = 0;
  virtual double value_gradient(const Vector& x, Vector& g) const = 0;
  virtual SolverSummary solve(Vector& x, const SolveRequest& request) const = 0;
};

struct Pieces {
  int dim = 2;
  Index num_nodes = 0;
  // Simplices: d + 1 nodes, the rest edge matrix D_m (column-major d × d) and the weight
  // (rest measure × the term's weight) of each, and its model.
  std::vector<Index> simplex_nodes;
  std::vector<double> simplex_rest_edges;
  std::vector<double> simplex_weights;
  std::vector<ModelSpec> simplex_models;
  // Springs: two nodes, rest length and stiffness (× the term's weight) of each.
  std::vector<Index> spring_nodes;
  std::vector<double> spring_rest_lengths, spring_stiffness;
  // The nodal quadratic term: one weight per node, node-major targets (empty: no term).
  std::vector<double> nodal_weights;
  Vector nodal_targets;
  std::vector<std::uint8_t> fixed_dofs;  ///< one flag per DOF
};

template <int d>
std::unique_ptr<TypedObjective> build(const Pieces& pieces);
extern template std::unique_ptr<TypedObjective> build<2>(const Pieces&);
extern template std::unique_ptr<TypedObjective> build<3>(const Pieces&);

}  // namespace dd_opt::python
