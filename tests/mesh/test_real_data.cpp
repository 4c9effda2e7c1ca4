// The real meshes of the shared data set (counts from shared/data/README.md) and the copies in
// the project's data/ folder. A missing shared data folder fails these tests.

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/obj.hpp>

#include <chrono>
#include <fstream>

using namespace dd_opt::mesh;
namespace fs = std::filesystem;

namespace {

struct TetCase {
  const char* file;
  Eigen::Index nodes, tets, boundary;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void check_tet_mesh(const fs::path& path, const TetCase& c) {
  CAPTURE(path);
  const auto t0 = std::chrono::steady_clock::now();
  const SimplexMesh m = read_msh(path, 3);
  const double t = seconds_since(t0);
  MESSAGE(path.filename().string() << ": read in " << t << " s");
  CHECK(m.dim == 3);
  CHECK(m.vertices.rows() == c.nodes);
  CHECK(m.elements.rows() == c.tets);
  const Eigen::MatrixXi b = boundary_faces(m.elements);
  CHECK(b.rows() == c.boundary);
  // The readers enforce positive orientation, so the outward boundary encloses the mesh volume.
  const double vol = mesh_test::total_signed_volume(m);
  CHECK(vol > 0);
  CHECK(mesh_test::enclosed_volume(m.vertices, b) == doctest::Approx(vol).epsilon(1e-9));
}

}  // namespace

TEST_CASE("real data: the shared data folder exists") {
  const fs::path dir = mesh_test::shared_data_dir();  // REQUIREs it, with a clear message
  CHECK(fs::exists(dir / "tet" / "bunny5K.msh"));
}

TEST_CASE("real data: MSH 4.0 (DOT) bunny5K, horse7K") {
  const fs::path dir = mesh_test::shared_data_dir() / "tet";
  check_tet_mesh(dir / "bunny5K.msh", {"bunny5K.msh", 4670, 19379, 6266});
  check_tet_mesh(dir / "horse7K.msh", {"horse7K.msh", 7476, 31092, 10000});
}

TEST_CASE("real data: MSH 4.1 (IPC) Armadillo13K") {
  const fs::path dir = mesh_test::shared_data_dir() / "tet";
  check_tet_mesh(dir / "Armadillo13K_ipc.msh", {"Armadillo13K_ipc.msh", 13230, 54985, 17296});
}

TEST_CASE("real data: MSH 2.2 (TetGen) bunny_tetgen102K and armadillo_tetgen310K") {
  const fs::path dir = mesh_test::shared_data_dir() / "tet";
  check_tet_mesh(dir / "bunny_tetgen102K.msh", {"bunny_tetgen102K.msh", 24798, 101819, 33008});
  check_tet_mesh(dir / "armadillo_tetgen310K.msh", {"armadillo_tetgen310K.msh", 71787, 309706, 86482});
}

TEST_CASE("real data: the other DOT meshes") {
  const fs::path dir = mesh_test::shared_data_dir() / "tet";
  check_tet_mesh(dir / "monkey18K.msh", {"monkey18K.msh", 18388, 74511, 21070});
  check_tet_mesh(dir / "kingkong18K.msh", {"kingkong18K.msh", 17866, 81403, 20000});
  check_tet_mesh(dir / "bar17K.msh", {"bar17K.msh", 17315, 86058, 14526});
}

TEST_CASE("real data: surfaces and planar meshes") {
  const fs::path dir = mesh_test::shared_data_dir();
  const SurfaceMesh cat = read_surface(dir / "uv" / "cat_f1500.obj");
  CHECK(cat.vertices.rows() == 767);
  CHECK(cat.faces.rows() == 1499);
  const SurfaceMesh camel = read_surface(dir / "uv" / "camelhead.off");
  CHECK(camel.vertices.rows() == 11381);
  CHECK(camel.faces.rows() == 22704);
  const SurfaceMesh dino = read_obj_surface(dir / "uv" / "dino_2.obj");  // vt lines, f a/a b/b c/c
  CHECK(dino.vertices.rows() == 24605);
  CHECK(dino.faces.rows() == 47960);
  const SimplexMesh gecko = read_planar_obj(dir / "2d" / "gecko.obj");  // all CCW, z = 0
  CHECK(gecko.dim == 2);
  CHECK(gecko.vertices.rows() == 804);
  CHECK(gecko.elements.rows() == 1238);
  const SimplexMesh kangaroo = read_planar_obj(dir / "2d" / "kangaroo_gmsh39K.obj");
  CHECK(kangaroo.vertices.rows() == 20237);
  CHECK(kangaroo.elements.rows() == 39019);
}

TEST_CASE("project data: copies match the shared files and parse") {
  const fs::path shared = mesh_test::shared_data_dir();
  const fs::path data = mesh_test::project_data_dir();
  const std::pair<const char*, const char*> copies[] = {{"bunny5K.msh", "tet/bunny5K.msh"},
                                                        {"gecko.obj", "2d/gecko.obj"},
                                                        {"gecko_constraints.txt", "2d/gecko_constraints.txt"},
                                                        {"cat_f1500.obj", "uv/cat_f1500.obj"}};
  for (const auto& copy : copies) {
    // Named references, not a structured binding: clang 14 cannot capture bindings in CAPTURE's lambda.
    const auto& mine = copy.first;
    const auto& theirs = copy.second;
    CAPTURE(mine);
    REQUIRE(fs::exists(data / mine));
    CHECK(mesh_test::read_text(data / mine) == mesh_test::read_text(shared / theirs));
  }
  CHECK(fs::exists(data / "LICENSES.md"));

  const SimplexMesh b = read_msh(data / "bunny5K.msh", 3);
  CHECK(b.vertices.rows() == 4670);
  CHECK(b.elements.rows() == 19379);
  CHECK(read_planar_obj(data / "gecko.obj").elements.rows() == 1238);
  CHECK(read_obj_surface(data / "cat_f1500.obj").faces.rows() == 1499);

  // gecko_constraints.txt: 60 lines "vertex target_x target_y" after its comment lines.
  std::ifstream f(data / "gecko_constraints.txt");
  std::string line;
  int count = 0;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    int v;
    double x, y;
    REQUIRE(static_cast<bool>(s >> v >> x >> y));
    CHECK(v >= 0);
    CHECK(v < 804);
    ++count;
  }
  CHECK(count == 60);
}
