# tests for problems/deform: handle input and its errors, slab rules, increments, the gecko
# (DOT and PN), a 3D bar twist.
dd_opt_add_test(test_deform
  NO_ASAN
  SOURCES test_deform.cpp
  LIBS dd_opt_deform dd_opt_mesh)
