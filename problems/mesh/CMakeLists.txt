# problems/mesh
