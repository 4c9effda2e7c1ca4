#pragma once
// Scenes the elastodynamics tests share: the shipped bunny5K under DOT's tb scene settings, and
// the original's small 2D `shape grid`.

#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/elastodynamics/simulate.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"

#include <filesystem>
#include <memory>
#include <string>

namespace test_support {

inline const std::filesystem::path kBunny = std::filesystem::path(DD_OPT_PROJECT_DATA_DIR) / "bunny5K.msh";

/// bunny5K, FCR, E = 1e5, ν = 0.4, ρ = 1000, h = 25 ms, 3 frames, 4 subdomains.
inline dd_opt::elastodynamics::Scene bunny_scene(const std::string& script, const std::string& method) {
  dd_opt::elastodynamics::Scene s;
  s.name = "test";
  s.mesh.path = kBunny.string();
  s.mesh.dimension = 3;
  s.material.model = dd_opt::elastodynamics::MaterialModel::kFCR;
  s.material.young = 1e5;
  s.material.poisson = 0.4;
  s.material.density = 1000;
  s.time.dt = 0.025;
  s.time.frames = 3;
  s.script.name = script;
  s.solver.method = method;
  s.solver.subdomains = 4;
  return s;
}

/// A small 2D grid (resolution 200), E = 100, ρ = 1, 5 frames, 3 subdomains.
inline dd_opt::elastodynamics::Scene grid_scene(const std::string& script, const std::string& method) {
  dd_opt::elastodynamics::Scene s;
  s.mesh.grid_resolution = 200;
  s.mesh.dimension = 2;
  s.material.young = 100;
  s.material.density = 1;
  s.time.frames = 5;
  s.script.name = script;
  s.solver.method = method;
  s.solver.subdomains = 3;
  return s;
}

/// The scene's mesh loaded and its simulation created.
inline std::unique_ptr<dd_opt::elastodynamics::Simulation> make_simulation(
    const dd_opt::elastodynamics::Scene& scene) {
  Eigen::MatrixXd rest;
  Eigen::MatrixXi elements;
  dd_opt::elastodynamics::load_scene_mesh(scene, rest, elements);
  return dd_opt::elastodynamics::Simulation::create(scene, rest, elements);
}

}  // namespace test_support
