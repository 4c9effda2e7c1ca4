# problems/isotropic: isotropic energies of simplicial elements (header-only).
#   signed SVD, σ-space models (FCR, SNH, symmetric Dirichlet, ARAP, MIPS, AMIPS, conformal),
#   PSD-projected densities, SimplexEnergy<Model, d> and the max non-inverting step.
dd_opt_add_library(isotropic HEADER_ONLY LINK dd_opt::dd_opt)

# Micro-benchmark (not a test): ns/element of FCR 3D near rotations. Not part of the default
# build (two minutes of compilation that no test runs): `make bench-isotropic` builds and runs it.
if(DD_OPT_BUILD_BENCH)
  add_executable(bench_isotropic EXCLUDE_FROM_ALL bench_isotropic.cpp)
  target_link_libraries(bench_isotropic PRIVATE dd_opt_isotropic)
endif()
