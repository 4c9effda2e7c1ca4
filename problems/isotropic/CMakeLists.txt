# problems/isotropic
