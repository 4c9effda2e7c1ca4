# tests for problems/elastodynamics
