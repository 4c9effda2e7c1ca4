# tests for problems/isotropic
dd_opt_add_test(test_isotropic
  SOURCES test_signed_svd.cpp test_models.cpp test_properties.cpp test_max_step.cpp test_simplex_energy.cpp test_auto_simplex_energy.cpp
  LIBS dd_opt_isotropic)
