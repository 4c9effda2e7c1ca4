// Uses the installed dd_opt::uv: parameterizes a small disk (a spherical cap, 8 × 8 quads split
// into triangles) with symmetric Dirichlet and DOT, and checks that the solve converged and that
// no triangle of the result is flipped.
#include <dd_opt/mesh/mesh.hpp>
#include <dd_opt/uv/parameterize.hpp>

#include <cmath>
#include <cstdio>
#include <string>

int main() {
  const int nx = 8, ny = 8;
  const double radius = 1.6;
  dd_opt::mesh::SurfaceMesh cap;
  cap.vertices.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = -1.0 + 2.0 * i / nx, y = -1.0 + 2.0 * j / ny;
      cap.vertices.row(j * (nx + 1) + i) << x, y, std::sqrt(radius * radius - x * x - y * y);
    }
  cap.faces.resize(2 * nx * ny, 3);
  int t = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      cap.faces.row(t++) << a, b, d;
      cap.faces.row(t++) << a, d, c;
    }

  dd_opt::uv::UvOptions options;
  options.method = "dot";
  options.subdomains = 2;
  const dd_opt::uv::UvResult r = dd_opt::uv::parameterize(cap, options, "cap");
  const bool ok = r.summary.converged() && r.flipped == 0 && r.max_flipped_iterate == 0 &&
                  r.uv.rows() == cap.vertices.rows() && r.energy_normalized >= 4.0 - 1e-9;
  std::printf("dd_opt consumer (uv): %s, %d iterations, normalized energy %.6f, %lld flipped: %s\n",
              std::string(dd_opt::to_string(r.summary.termination)).c_str(), r.summary.iterations,
              r.energy_normalized, static_cast<long long>(r.flipped), ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
