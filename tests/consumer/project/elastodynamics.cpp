// Uses the installed dd_opt::mesh and dd_opt::elastodynamics: writes a small tet box (6 × 2 × 2
// cubes, 6 tets each) as a TetGen .node/.ele pair, reads it back with the mesh library, and runs
// three backward-Euler time steps of a Fixed Corotational bar being stretched, each solved by DOT
// on 2 subdomains; every step must converge to DOT's characteristic-norm target.
#include <dd_opt/elastodynamics/scene.hpp>
#include <dd_opt/elastodynamics/simulate.hpp>
#include <dd_opt/elastodynamics/simulation.hpp>
#include <dd_opt/mesh/mesh.hpp>

#include <Eigen/Dense>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

// Kuhn subdivision of an nx × ny × nz grid of cubes of edge h: conforming, positively oriented.
void write_box_tetgen(const fs::path& base, int nx, int ny, int nz, double h) {
  auto node = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  std::vector<std::array<double, 3>> vertices;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) vertices.push_back({i * h, j * h, k * h});
  std::vector<std::array<int, 4>> tets;
  const int axes[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& order : axes) {
          std::array<int, 3> c{i, j, k};
          std::array<int, 4> t{};
          t[0] = node(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[order[s]];
            t[s + 1] = node(c[0], c[1], c[2]);
          }
          Eigen::Matrix3d d;
          for (int s = 0; s < 3; ++s)
            for (int a = 0; a < 3; ++a) d(a, s) = vertices[t[s + 1]][a] - vertices[t[0]][a];
          if (d.determinant() < 0) std::swap(t[1], t[2]);
          tets.push_back(t);
        }
  std::ofstream n(base.string() + ".node"), e(base.string() + ".ele");
  n << vertices.size() << " 3 0 0\n";
  for (size_t v = 0; v < vertices.size(); ++v)
    n << v + 1 << ' ' << vertices[v][0] << ' ' << vertices[v][1] << ' ' << vertices[v][2] << '\n';
  e << tets.size() << " 4 0\n";
  for (size_t t = 0; t < tets.size(); ++t)
    e << t + 1 << ' ' << tets[t][0] + 1 << ' ' << tets[t][1] + 1 << ' ' << tets[t][2] + 1 << ' ' << tets[t][3] + 1
      << '\n';
}

}  // namespace

int main() {
  namespace ed = dd_opt::elastodynamics;
  const fs::path dir = fs::temp_directory_path() / ("dd_opt_consumer_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_box_tetgen(dir / "box", 6, 2, 2, 0.1);

  const dd_opt::mesh::SimplexMesh mesh = dd_opt::mesh::read_volume_mesh(dir / "box.ele", 3);
  const bool read_ok = mesh.vertices.rows() == 7 * 3 * 3 && mesh.elements.rows() == 6 * 6 * 2 * 2;
  std::printf("dd_opt consumer (elastodynamics): read %lld nodes, %lld tets: %s\n",
              static_cast<long long>(mesh.vertices.rows()), static_cast<long long>(mesh.elements.rows()),
              read_ok ? "ok" : "WRONG");

  ed::Scene scene;
  scene.name = "consumer";
  scene.mesh.path = (dir / "box.ele").string();
  scene.mesh.dimension = 3;
  scene.material.model = ed::MaterialModel::kFCR;
  scene.time.frames = 3;
  scene.script.name = "stretch";
  scene.solver.method = "dot";
  scene.solver.subdomains = 2;
  Eigen::MatrixXd rest;
  Eigen::MatrixXi elements;
  ed::load_scene_mesh(scene, rest, elements);
  auto sim = ed::Simulation::create(scene, rest, elements);
  bool converged = read_ok && sim->method() == "dot";
  for (int k = 0; k < scene.time.frames; ++k) {
    const ed::FrameRecord r = sim->step();
    std::printf("dd_opt consumer (elastodynamics): frame %d, %d DOT iterations, |g| %.3e (target %.3e), %s\n",
                r.frame, r.iterations, r.grad_norm, r.target, r.termination.c_str());
    converged = converged && r.converged && r.grad_norm <= r.target && r.iterations >= 1;
  }
  fs::remove_all(dir);
  std::printf("dd_opt consumer (elastodynamics): %s\n", converged ? "ok" : "WRONG");
  return converged ? 0 : 1;
}
