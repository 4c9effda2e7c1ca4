dd_opt_add_test(test_core SOURCES test_assembly.cpp test_solvers.cpp test_dot.cpp test_baselines.cpp test_auto_energy.cpp)
dd_opt_add_test(test_fallbacks SOURCES test_fallbacks.cpp)
dd_opt_add_test(test_nonfinite SOURCES test_nonfinite.cpp)
