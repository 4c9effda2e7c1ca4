#pragma once
// Small generated disk-topology surfaces for the UV tests (no files needed).
#include "dd_opt/mesh/mesh.hpp"

#include <cmath>

namespace uv_test {

/// An (nx × ny)-quad grid over [-1, 1]² lifted onto the sphere of radius `radius` (a cap), each
/// quad split into two counter-clockwise triangles: 2·nx·ny faces, one boundary loop.
inline dd_opt::mesh::SurfaceMesh spherical_cap(int nx, int ny, double radius = 1.6) {
  dd_opt::mesh::SurfaceMesh m;
  m.vertices.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = -1.0 + 2.0 * i / nx, y = -1.0 + 2.0 * j / ny;
      m.vertices.row(j * (nx + 1) + i) << x, y, std::sqrt(radius * radius - x * x - y * y);
    }
  m.faces.resize(2 * nx * ny, 3);
  int t = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      m.faces.row(t++) << a, b, d;
      m.faces.row(t++) << a, d, c;
    }
  return m;
}

}  // namespace uv_test
