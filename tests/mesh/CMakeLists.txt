# tests for problems/mesh
dd_opt_add_test(test_mesh
  SOURCES
    test_msh.cpp
    test_real_data.cpp
    test_tetgen.cpp
    test_obj.cpp
    test_boundary.cpp
    test_vtu.cpp
    test_robustness.cpp
    test_bad_numbers.cpp
    test_geometry.cpp
  LIBS dd_opt_mesh)
