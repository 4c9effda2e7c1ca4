#pragma once
/// @file
/// The objective of an elastodynamics time step and the material models the library is
/// compiled for. The method registry of each such objective is instantiated once, in the
/// elastodynamics library (time_step_registry.cpp): a program that names
/// `MethodRegistry<TimeStepObjective<Model, d>>` for one of these models links it instead of
/// compiling every method again.

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "dd_opt/isotropic/elasticity_models.hpp"
#include "dd_opt/isotropic/simplex_energy.hpp"
#include "dd_opt/solvers/registry.hpp"

namespace dd_opt::elastodynamics {

/// The objective of a time step: inertia (term 0, weights = lumped masses, targets = x̃) plus the
/// elastic energy (term 1, weighted h²).
template <class Model, int d>
using TimeStepObjective = ElementObjective<NodalQuadratic<d>, isotropic::SimplexEnergy<Model, d>>;

}  // namespace dd_opt::elastodynamics

/// Calls X(Model, d) for each material model and dimension the elastodynamics library is
/// compiled for (FCR and stable neo-Hookean, 2D and 3D): the explicit instantiations of the
/// method registries (below), of Simulation and of the ADMM solvers.
#define DD_OPT_ELASTODYNAMICS_MODELS(X)                                                      \
  X(dd_opt::isotropic::FixedCorotational, 2)                                                 \
  X(dd_opt::isotropic::FixedCorotational, 3)                                                 \
  X(dd_opt::isotropic::StableNeoHookean, 2)                                                  \
  X(dd_opt::isotropic::StableNeoHookean, 3)

#define DD_OPT_EXTERN_TIME_STEP_REGISTRY(MODEL, D) \
  extern template class dd_opt::MethodRegistry<dd_opt::elastodynamics::TimeStepObjective<MODEL, D>>;
DD_OPT_ELASTODYNAMICS_MODELS(DD_OPT_EXTERN_TIME_STEP_REGISTRY)
#undef DD_OPT_EXTERN_TIME_STEP_REGISTRY
