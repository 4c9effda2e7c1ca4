#pragma once
/// @file
/// Umbrella header of `dd_opt::isotropic`: isotropic energies of simplicial elements.
///
/// | header | contents |
/// |---|---|
/// | `symmetric_eigen.hpp` | closed-form symmetric 2×2 / 3×3 eigen-decomposition |
/// | `signed_svd.hpp` | signed SVD F = U diag(σ) Vᵀ, U, V ∈ SO(d) |
/// | `model.hpp` | the `IsotropicModel` concept, pair order, DOT's sum-quotient guard |
/// | `elasticity_models.hpp` | `FixedCorotational`, `StableNeoHookean`, `lame_from_young_poisson` |
/// | `distortion_models.hpp` | `SymmetricDirichlet`, `Arap`, `Mips`, `Amips`, `Conformal` |
/// | `density.hpp` | Ψ(F), P, exact / PSD-projected ∂P/∂F, `rest_tangent_frobenius_sq` |
/// | `max_step.hpp` | largest non-inverting step of a triangle / tetrahedron |
/// | `simplex_energy.hpp` | `SimplexEnergy<Model, d>`, an `ElementEnergy` over a simplicial mesh |
/// | `switched_model.hpp` | `SwitchedModel<Choice>`, one of several models chosen at run time |

#include "dd_opt/isotropic/density.hpp"
#include "dd_opt/isotropic/laplacian.hpp"
#include "dd_opt/isotropic/max_step.hpp"
#include "dd_opt/isotropic/models.hpp"
#include "dd_opt/isotropic/signed_svd.hpp"
#include "dd_opt/isotropic/simplex_energy.hpp"
#include "dd_opt/isotropic/switched_model.hpp"
#include "dd_opt/isotropic/symmetric_eigen.hpp"
