# problems/isotropic: isotropic energies of simplicial elements (header-only).
#   signed SVD, σ-space models (FCR, SNH, symmetric Dirichlet, ARAP, MIPS, AMIPS, conformal),
#   PSD-projected densities, SimplexEnergy<Model, d> and the max non-inverting step.
dd_opt_add_library(isotropic HEADER_ONLY LINK dd_opt::dd_opt)

# Micro-benchmark (built, never run by the tests): ns/element of FCR 3D near rotations.
if(DD_OPT_BUILD_BENCH)
  add_executable(bench_isotropic bench_isotropic.cpp)
  target_link_libraries(bench_isotropic PRIVATE dd_opt_isotropic)
endif()
