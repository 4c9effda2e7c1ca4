dd_opt_add_test(test_core SOURCES test_assembly.cpp test_solvers.cpp test_dot.cpp test_baselines.cpp test_plug_points.cpp)
# The automatic energies' derivatives (Dual<9, true> Hessians): about three minutes of compilation
# with the sanitizers for arithmetic on fixed-size stack arrays, so they run in the release
# preset only.
dd_opt_add_test(test_auto_energy NO_ASAN SOURCES test_auto_energy.cpp)
dd_opt_add_test(test_fallbacks SOURCES test_fallbacks.cpp)
dd_opt_add_test(test_nonfinite SOURCES test_nonfinite.cpp)
