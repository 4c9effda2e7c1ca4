# Reference checks against Ceres Solver (Debian's libceres-dev 2.1): the same energies written
# independently as Ceres cost functions / first-order functions, minimized by Ceres, and the
# minima compared with dd_opt's. Turn off with -DDD_OPT_WITH_CERES_TESTS=OFF.
find_package(Ceres 2.1 REQUIRED)
# test_ceres_neo_hookean.cpp also checks an automatic energy of problems/isotropic.
dd_opt_add_test(test_ceres
  SOURCES test_ceres_springs.cpp test_ceres_neo_hookean.cpp
  LIBS Ceres::ceres dd_opt::isotropic)
if(TARGET dd_opt_deform)
  # problems/deform against Ceres: its own executable, so the others need not rebuild.
  dd_opt_add_test(test_ceres_deform
    SOURCES test_ceres_deform.cpp
    LIBS Ceres::ceres dd_opt_deform)
endif()
if(TARGET dd_opt_uv)
  dd_opt_add_test(test_ceres_uv SOURCES test_ceres_uv.cpp LIBS Ceres::ceres dd_opt::uv)
endif()
if(TARGET dd_opt_elastodynamics)
  # The production time step (problems/elastodynamics' Simulation) against Ceres.
  dd_opt_add_test(test_ceres_elastodynamics NO_ASAN
    SOURCES test_ceres_elastodynamics.cpp
    LIBS Ceres::ceres dd_opt_elastodynamics)
endif()
