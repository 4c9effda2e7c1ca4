#pragma once
/// @file
/// All isotropic models: `FixedCorotational`, `StableNeoHookean`, `NeoHookean` (elasticity_models.hpp) and
/// `SymmetricDirichlet`, `Arap`, `Mips`, `Amips`, `Conformal` (distortion_models.hpp).

#include "dd_opt/isotropic/distortion_models.hpp"
#include "dd_opt/isotropic/elasticity_models.hpp"
#include "dd_opt/isotropic/model.hpp"
