# tests for problems/isotropic
