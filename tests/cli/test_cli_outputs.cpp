// What `dd_opt simulate`, `dd_opt deform` and `dd_opt uv` write holds the solver's positions: the
// tool is run on a small problem, its OBJ / VTU files are read back, and their coordinates are
// compared with a library run of the same problem (the writers print numbers that read back
// exactly, and the solves are deterministic, so the comparison is exact).
#include "dd_opt/deform/deform.hpp"
#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/elastodynamics/simulate.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"
#include "dd_opt/mesh/mesh.hpp"
#include "dd_opt/mesh/obj.hpp"
#include "dd_opt/uv/parameterize.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

using namespace dd_opt;
namespace fs = std::filesystem;

namespace {

const fs::path kData = DD_OPT_PROJECT_DATA_DIR;
const fs::path kScenes = fs::path(DD_OPT_PROJECT_DATA_DIR).parent_path() / "scenes";

fs::path work_dir(const std::string& name) {
  const fs::path dir = fs::path(DD_OPT_CLI_TEST_WORK) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Runs the dd_opt tool with `args` (already quoted), its output to `dir`/log.txt; the exit status.
int dd_opt_cli(const std::string& args, const fs::path& dir) {
  const std::string command = "\"" + std::string(DD_OPT_CLI) + "\" " + args + " > \"" + (dir / "log.txt").string() + "\" 2>&1";
  return std::system(command.c_str());
}

std::string q(const fs::path& p) { return "\"" + p.string() + "\""; }

/// The <Points> array of an ascii VTU file, n × 3.
Eigen::MatrixXd vtu_points(const fs::path& path) {
  std::ifstream in(path);
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xml = ss.str();
  const auto piece = xml.find("NumberOfPoints=\"");
  REQUIRE(piece != std::string::npos);
  const long n = std::stol(xml.substr(piece + 16));
  const auto points = xml.find("<Points>");
  REQUIRE(points != std::string::npos);
  const auto array = xml.find("<DataArray", points);
  const auto body = xml.find('>', array) + 1;
  const auto end = xml.find("</DataArray>", body);
  REQUIRE(xml.substr(array, body - array).find("format=\"ascii\"") != std::string::npos);
  std::istringstream values(xml.substr(body, end - body));
  Eigen::MatrixXd P(n, 3);
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) REQUIRE(static_cast<bool>(values >> P(i, k)));
  double extra;
  CHECK_FALSE(static_cast<bool>(values >> extra));
  return P;
}

/// The rows of `positions` that a compact surface OBJ of `tets` writes, in its order.
Eigen::MatrixXd boundary_rows(const Eigen::MatrixXd& positions, const Eigen::MatrixXi& tets) {
  const Eigen::MatrixXi faces = mesh::boundary_faces(tets);
  std::set<int> used(faces.data(), faces.data() + faces.size());
  Eigen::MatrixXd out(static_cast<Eigen::Index>(used.size()), positions.cols());
  Eigen::Index k = 0;
  for (int v : used) out.row(k++) = positions.row(v);
  return out;
}

/// The `vt` lines of an OBJ file, n × 2.
Eigen::MatrixXd obj_texture_coordinates(const fs::path& path) {
  std::ifstream in(path);
  REQUIRE(in);
  std::vector<std::array<double, 2>> vt;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("vt ", 0) != 0) continue;
    std::istringstream l(line.substr(3));
    std::array<double, 2> t{};
    REQUIRE(static_cast<bool>(l >> t[0] >> t[1]));
    vt.push_back(t);
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(vt.size()), 2);
  for (std::size_t i = 0; i < vt.size(); ++i) out.row(static_cast<Eigen::Index>(i)) << vt[i][0], vt[i][1];
  return out;
}

}  // namespace

TEST_CASE("simulate: frame 1's OBJ and VTU hold the positions of a library run of the same scene") {
  const fs::path dir = work_dir("simulate");
  const fs::path scene_path = kScenes / "demo_bunny5K_tss.json";
  REQUIRE(dd_opt_cli("simulate " + q(scene_path) + " --frames 1 --method pn --no-pictures --out " + q(dir / "run"), dir) == 0);

  elastodynamics::Scene scene = elastodynamics::load_scene_json(scene_path);
  scene.solver.method = "pn";
  Eigen::MatrixXd rest;
  Eigen::MatrixXi tets;
  elastodynamics::load_scene_mesh(scene, rest, tets);
  auto sim = elastodynamics::Simulation::create(scene, rest, tets);
  const Eigen::MatrixXd x0 = sim->positions();
  REQUIRE(sim->step().converged);
  const Eigen::MatrixXd x1 = sim->positions();
  REQUIRE((x1 - x0).cwiseAbs().maxCoeff() > 1e-3);  // frame 1 is told apart from the start

  const Eigen::MatrixXd vtu = vtu_points(dir / "run" / "frames" / "0001.vtu");
  REQUIRE(vtu.rows() == x1.rows());
  CHECK((vtu.array() == x1.array()).all());
  const mesh::SurfaceMesh obj = mesh::read_obj_surface(dir / "run" / "frames" / "0001.obj");
  const Eigen::MatrixXd surface = boundary_rows(x1, tets);
  REQUIRE(obj.vertices.rows() == surface.rows());
  CHECK((obj.vertices.array() == surface.array()).all());
  // The start frame holds the start positions.
  const Eigen::MatrixXd vtu0 = vtu_points(dir / "run" / "frames" / "0000.vtu");
  CHECK((vtu0.array() == x0.array()).all());
  // And summary.json reports the frame the library computed.
  std::ifstream in(dir / "run" / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  CHECK(summary.at("frames").size() == 1);
  CHECK(summary["frames"][0].at("grad_norm").get<double>() == sim->last_summary().final_gradient_norm);
}

TEST_CASE("deform: the bar's OBJ and VTU hold the positions of a library run of the same twist") {
  const fs::path dir = work_dir("deform");
  REQUIRE(dd_opt_cli("deform box:6,2,2 --script twist --amount 90 --method pn --quiet -o " + q(dir / "bar"), dir) == 0);

  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  deform::box_tet_mesh(6, 2, 2, 1.0 / 2, V, T);
  const deform::Handles h = deform::handles_from_rules(V, deform::script_rules("twist", 90.0, 0.02, 3, V));
  deform::DeformOptions o;
  o.method = "pn";
  const deform::DeformResult r = deform::deform(V, T, h, o);
  REQUIRE(r.converged);
  REQUIRE((r.positions - V).cwiseAbs().maxCoeff() > 0.1);

  const Eigen::MatrixXd vtu = vtu_points(dir / "bar" / "deformed.vtu");
  REQUIRE(vtu.rows() == r.positions.rows());
  CHECK((vtu.array() == r.positions.array()).all());
  const mesh::SurfaceMesh obj = mesh::read_obj_surface(dir / "bar" / "deformed.obj");
  const Eigen::MatrixXd surface = boundary_rows(r.positions, T);
  REQUIRE(obj.vertices.rows() == surface.rows());
  CHECK((obj.vertices.array() == surface.array()).all());
}

TEST_CASE("deform 2D: the gecko's OBJ holds the positions of a library run with the same handles") {
  const fs::path dir = work_dir("deform2d");
  const fs::path mesh_path = kData / "gecko.obj", handles_path = kData / "gecko_constraints.txt";
  REQUIRE(dd_opt_cli("deform " + q(mesh_path) + " --handles " + q(handles_path) + " --method pn --quiet -o " +
                         q(dir / "gecko"),
                     dir) == 0);
  const mesh::SimplexMesh m = mesh::read_planar_obj(mesh_path);
  const deform::Handles h = deform::read_handles(handles_path, m.vertices.rows(), 2);
  deform::DeformOptions o;
  o.method = "pn";
  const deform::DeformResult r = deform::deform(m.vertices, m.elements, h, o);
  REQUIRE(r.converged);
  const mesh::SimplexMesh out = mesh::read_planar_obj(dir / "gecko" / "deformed.obj");
  REQUIRE(out.vertices.rows() == r.positions.rows());
  CHECK((out.vertices.array() == r.positions.array()).all());
  CHECK((out.elements.array() == m.elements.array()).all());
}

TEST_CASE("uv: the OBJ's vt lines hold the UV map of a library run, one per vertex") {
  const fs::path dir = work_dir("uv");
  const fs::path mesh_path = kData / "cat_f1500.obj";
  REQUIRE(dd_opt_cli("uv " + q(mesh_path) + " --method pn --no-pictures --quiet -o " + q(dir / "cat.obj"), dir) == 0);
  const mesh::SurfaceMesh cat = mesh::read_surface(mesh_path);
  uv::UvOptions o;
  o.method = "pn";
  const uv::UvResult r = uv::parameterize(cat, o);
  REQUIRE(r.summary.converged());
  const Eigen::MatrixXd vt = obj_texture_coordinates(dir / "cat.obj");
  REQUIRE(vt.rows() == r.uv.rows());
  CHECK((vt.array() == r.uv.array()).all());
  // The OBJ's own positions are the input's.
  const mesh::SurfaceMesh written = mesh::read_obj_surface(dir / "cat.obj");
  CHECK((written.vertices.array() == cat.vertices.array()).all());
  std::ifstream in(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  CHECK(summary.at("energy").get<double>() == r.energy);
}
