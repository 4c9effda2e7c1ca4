# tests for problems/mesh
