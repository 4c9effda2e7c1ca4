# problems/elastodynamics
