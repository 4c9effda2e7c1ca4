# problems/isotropic: isotropic energies of simplicial elements (header-only).
#   signed SVD, σ-space models (FCR, SNH, symmetric Dirichlet, ARAP, MIPS, AMIPS, conformal),
#   PSD-projected densities, SimplexEnergy<Model, d> and the max non-inverting step.
add_library(dd_opt_isotropic INTERFACE)
add_library(dd_opt::isotropic ALIAS dd_opt_isotropic)
set_target_properties(dd_opt_isotropic PROPERTIES EXPORT_NAME isotropic)  # installed as dd_opt::isotropic (cmake/dd_optInstall.cmake)
target_include_directories(dd_opt_isotropic INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dd_opt_isotropic INTERFACE dd_opt::dd_opt)
target_compile_features(dd_opt_isotropic INTERFACE cxx_std_20)

# Micro-benchmark (built, never run by the tests): ns/element of FCR 3D near rotations.
if(DD_OPT_BUILD_BENCH)
  add_executable(bench_isotropic bench_isotropic.cpp)
  target_link_libraries(bench_isotropic PRIVATE dd_opt_isotropic)
endif()
