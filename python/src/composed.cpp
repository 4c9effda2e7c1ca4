#include "composed.hpp"

#include "composed_impl.hpp"

#include <array>

namespace dd_opt::python {

namespace {
constexpr std::array<std::string_view, 8> kModelNames = {"fixed-corotational", "stable-neo-hookean", "neo-hookean",
                                                         "symmetric-dirichlet", "arap", "mips", "amips", "conformal"};
constexpr std::array<ModelKind, 8> kModelKinds = {ModelKind::kFixedCorotational, ModelKind::kStableNeoHookean,
                                                  ModelKind::kNeoHookean, ModelKind::kSymmetricDirichlet,
                                                  ModelKind::kArap, ModelKind::kMips, ModelKind::kAmips,
                                                  ModelKind::kConformal};
}  // namespace

std::span<const std::string_view> model_names() { return kModelNames; }

ModelSpec parse_model(std::string_view name, int dim, std::optional<double> mu_given,
                      std::optional<double> lambda_given, std::optional<double> s_given) {
  for (std::size_t k = 0; k < kModelNames.size(); ++k) {
    if (kModelNames[k] != name) continue;
    const ModelKind kind = kModelKinds[k];
    const bool elastic = kind == ModelKind::kFixedCorotational || kind == ModelKind::kStableNeoHookean ||
                         kind == ModelKind::kNeoHookean;
    auto refuse = [&](const char* parameter) {
      throw std::invalid_argument(std::string(name) + " takes no parameter " + parameter);
    };
    if (!elastic && mu_given) refuse("mu");
    if (!elastic && lambda_given) refuse("lambda_");
    if (kind != ModelKind::kAmips && s_given) refuse("s");
    const double mu = mu_given.value_or(1.0), lambda = lambda_given.value_or(1.0);
    const ModelSpec spec{kind, mu, lambda, s_given.value_or(1.0)};
    if (spec.kind == ModelKind::kFixedCorotational &&
        !(mu >= 0.0 && lambda >= 0.0 && std::isfinite(mu) && std::isfinite(lambda)))
      throw std::invalid_argument("fixed-corotational: need finite mu >= 0 and lambda >= 0, got mu = " +
                                  std::to_string(mu) + ", lambda = " + std::to_string(lambda));
    if (spec.kind == ModelKind::kConformal && dim != 2)
      throw std::invalid_argument("conformal is a model of triangles (dim 2), not of tets");
    (void)model_of<2>(spec);  // the models' own checks (neo-Hookean, stable neo-Hookean, AMIPS)
    return spec;
  }
  std::string known;
  for (std::string_view n : kModelNames) known += (known.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("unknown model \"" + std::string(name) + "\" (known: " + known + ")");
}

}  // namespace dd_opt::python
