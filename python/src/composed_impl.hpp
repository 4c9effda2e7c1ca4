#pragma once
/// @file
/// `build<d>`: the composed objective of composed.hpp as an `ElementObjective`, and its solves
/// through the registry. Included by composed_2d.cpp and composed_3d.cpp, one instantiation each.

#include "composed.hpp"

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "dd_opt/isotropic/distortion_models.hpp"
#include "dd_opt/isotropic/elasticity_models.hpp"
#include "dd_opt/isotropic/simplex_energy.hpp"
#include "dd_opt/isotropic/switched_model.hpp"
#include "dd_opt/solvers/registry.hpp"

#include <Eigen/SparseCore>

#include <memory>
#include <stdexcept>
#include <tuple>

namespace dd_opt::python {

/// The model of one simplex in dimension d. Every one is evaluated as a barrier (see
/// composed.hpp). Conformal is planar only (`parse_model` refuses it in 3D).
template <int d>
struct ModelChoice {
  static constexpr bool kNeedsPositiveDeterminant = true;
  ModelKind kind = ModelKind::kNeoHookean;
  isotropic::FixedCorotational fixed_corotational;
  isotropic::StableNeoHookean stable_neo_hookean;
  isotropic::NeoHookean neo_hookean;
  isotropic::Amips amips;

  template <class F>
  decltype(auto) visit(F&& f) const {
    switch (kind) {
      case ModelKind::kFixedCorotational: return f(fixed_corotational);
      case ModelKind::kStableNeoHookean: return f(stable_neo_hookean);
      case ModelKind::kSymmetricDirichlet: return f(isotropic::SymmetricDirichlet{});
      case ModelKind::kArap: return f(isotropic::Arap{});
      case ModelKind::kMips: return f(isotropic::Mips{});
      case ModelKind::kAmips: return f(amips);
      case ModelKind::kConformal:
        if constexpr (d == 2) return f(isotropic::Conformal{});
        break;
      case ModelKind::kNeoHookean: break;
    }
    return f(neo_hookean);
  }
};
template <int d>
using Model = isotropic::SwitchedModel<ModelChoice<d>>;

template <int d>
Model<d> model_of(const ModelSpec& spec) {
  Model<d> m;
  m.kind = spec.kind;
  switch (spec.kind) {
    case ModelKind::kFixedCorotational: m.fixed_corotational = {spec.mu, spec.lambda}; break;
    case ModelKind::kStableNeoHookean: m.stable_neo_hookean = isotropic::StableNeoHookean::from_lame(spec.mu, spec.lambda); break;
    case ModelKind::kNeoHookean: m.neo_hookean = isotropic::NeoHookean(spec.mu, spec.lambda); break;
    case ModelKind::kAmips: m.amips = isotropic::Amips(spec.s); break;
    default: break;
  }
  return m;
}

/// ½ k (|x_b − x_a| − ℓ)² of spring e, differentiated automatically.
template <int d>
struct SpringValue {
  std::shared_ptr<const std::vector<double>> rest_lengths, stiffness;

  template <class T>
  T value(const Eigen::Matrix<T, 2 * d, 1>& u, Index e) const {
    const Eigen::Matrix<T, d, 1> edge = u.template tail<d>() - u.template head<d>();
    const T stretch = edge.norm() - (*rest_lengths)[static_cast<std::size_t>(e)];
    return 0.5 * (*stiffness)[static_cast<std::size_t>(e)] * stretch * stretch;
  }
};

template <int d>
class Composed final : public TypedObjective {
 public:
  using Simplices = isotropic::SimplexEnergy<Model<d>, d>;
  using Springs = AutoElementEnergy<2, d, SpringValue<d>>;
  using Objective = ElementObjective<Simplices, Springs, NodalQuadratic<d>>;

  explicit Composed(const Pieces& p)
      : objective_(p.num_nodes, simplices(p), springs(p), nodal(p)), simplex_count_(p.simplex_weights.size()) {
    objective_.set_fixed_dofs(p.fixed_dofs);
  }

  double value(const Vector& x) const override { return objective_.value(x); }
  double value_gradient(const Vector& x, Vector& g) const override { return objective_.value_gradient(x, g); }

  SolverSummary solve(Vector& x, const SolveRequest& r) const override {
    static const MethodRegistry<Objective> registry = MethodRegistry<Objective>::with_defaults();
    // A keyword the caller gave for a field the method does not use is refused, also at the
    // field's default value (the registry itself refuses only values that differ from it).
    for (const auto& [given, field, keyword] :
         {std::tuple{r.history.has_value(), "options.history", "history"},
          std::tuple{r.overlap_layers.has_value(), "overlap_layers", "overlap_layers"}})
      if (given && !registry.uses(r.method, field))
        throw std::invalid_argument(std::string(keyword) + ": method \"" + r.method + "\" does not use it");
    MethodContext<Objective> context;
    context.objective = &objective_;
    context.options = registry.default_options(r.method);
    auto& stopping = context.options.stopping;
    if (r.gradient_tolerance) stopping.gradient_tolerance = *r.gradient_tolerance;
    if (r.relative_gradient_tolerance) stopping.relative_gradient_tolerance = *r.relative_gradient_tolerance;
    if (r.function_tolerance) stopping.function_tolerance = *r.function_tolerance;
    if (r.max_iterations) stopping.max_iterations = *r.max_iterations;
    if (r.min_iterations) stopping.min_iterations = *r.min_iterations;
    if (r.armijo) context.options.line_search.armijo = *r.armijo;
    if (r.history) context.options.history = *r.history;
    if (r.overlap_layers) context.overlap_layers = *r.overlap_layers;
    if (r.subdomains) context.parts = PartCount{*r.subdomains, 0};
    context.options.keep_records = r.keep_records;
    context.options.callback = r.callback;
    // The decomposing methods split the simplices, or the springs when there are none.
    context.incidence = simplex_count_ > 0 ? incidence_of(objective_.template term<0>(), objective_.num_nodes())
                                           : incidence_of(objective_.template term<1>(), objective_.num_nodes());
    context.constant_matrix = coordinate_average_hessian(x);
    context.constant_matrix_components = d;
    const std::unique_ptr<Method<Objective>> method = registry.create(r.method, context);
    if (r.subdomains && method->decomposition() == nullptr)
      throw std::invalid_argument("subdomains: method \"" + r.method + "\" does not decompose the objective");
    return method->solve(x);
  }

 private:
  static Simplices simplices(const Pieces& p) {
    const std::size_t m = p.simplex_weights.size();
    std::vector<typename Simplices::Simplex> nodes(m);
    std::vector<isotropic::Mat<d>> rest(m);
    std::vector<Model<d>> models;
    models.reserve(m);
    for (std::size_t e = 0; e < m; ++e) {
      for (int a = 0; a <= d; ++a) nodes[e][a] = p.simplex_nodes[e * (d + 1) + a];
      rest[e] = Eigen::Map<const isotropic::Mat<d>>(p.simplex_rest_edges.data() + e * d * d);
      models.push_back(model_of<d>(p.simplex_models[e]));
    }
    return Simplices(std::move(nodes), rest, p.simplex_weights, std::move(models));
  }
  static Springs springs(const Pieces& p) {
    std::vector<std::array<Index, 2>> edges(p.spring_rest_lengths.size());
    for (std::size_t s = 0; s < edges.size(); ++s) edges[s] = {p.spring_nodes[2 * s], p.spring_nodes[2 * s + 1]};
    SpringValue<d> value{std::make_shared<const std::vector<double>>(p.spring_rest_lengths),
                         std::make_shared<const std::vector<double>>(p.spring_stiffness)};
    return make_auto_energy<2, d>(std::move(edges), std::move(value));
  }
  static NodalQuadratic<d> nodal(const Pieces& p) {
    if (p.nodal_weights.empty()) return {};
    return NodalQuadratic<d>(p.nodal_weights, p.nodal_targets);
  }

  /// The constant matrix of lbfgs-pd and aqp: C_ij = (1/d) Σ_c H_(di+c),(dj+c), the average over
  /// the coordinates of the Hessian at the start (lower triangle). A sum of principal
  /// submatrices of the PSD (projected) Hessian, so PSD, and definite where H is; fixed nodes
  /// keep the identity's 1.
  SparseMatrix coordinate_average_hessian(const Vector& x) const {
    Vector g;
    SparseMatrix H = objective_.hessian_pattern();
    objective_.value_gradient_hessian(x, g, H);
    std::vector<Eigen::Triplet<double, Index>> entries;
    entries.reserve(static_cast<std::size_t>(H.nonZeros()) / d + 1);
    for (Index col = 0; col < H.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(H, col); it; ++it)
        if (it.row() % d == it.col() % d) entries.emplace_back(it.row() / d, it.col() / d, it.value() / d);
    SparseMatrix C(objective_.num_nodes(), objective_.num_nodes());
    C.setFromTriplets(entries.begin(), entries.end());
    return C;
  }

  Objective objective_;
  std::size_t simplex_count_;
};

template <int d>
std::unique_ptr<TypedObjective> build(const Pieces& pieces) {
  return std::make_unique<Composed<d>>(pieces);
}

}  // namespace dd_opt::python
