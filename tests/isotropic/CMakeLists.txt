# tests for problems/isotropic
dd_opt_add_test(test_isotropic
  SOURCES test_signed_svd.cpp test_models.cpp test_properties.cpp test_max_step.cpp test_simplex_energy.cpp
  LIBS dd_opt_isotropic)
# BCQN on a barrier energy: its own executable, so that its solver instantiations compile beside
# test_isotropic rather than inside its unity unit; release only (the domain constraints it uses
# are also exercised under the sanitizers by test_simplex_energy.cpp).
dd_opt_add_test(test_bcqn NO_ASAN SOURCES test_bcqn.cpp LIBS dd_opt_isotropic)
# Automatic simplex energies against the hand-written ones (Dual<9, true>): release preset only,
# like tests/core's test_auto_energy (minutes of compilation with the sanitizers).
dd_opt_add_test(test_isotropic_auto NO_ASAN SOURCES test_auto_simplex_energy.cpp LIBS dd_opt_isotropic)
