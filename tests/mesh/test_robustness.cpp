// The readers never crash on damaged input: every prefix of small valid files, and randomly
// corrupted copies, either read or raise a MeshError (never another exception).

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/obj.hpp>
#include <dd_opt/mesh/tetgen.hpp>
#include <dd_opt/mesh/vtu.hpp>

#include <random>

using namespace dd_opt::mesh;
using mesh_test::TempDir;
using mesh_test::write_file;
namespace fs = std::filesystem;

namespace {

SimplexMesh small_mesh() {
  SimplexMesh m;
  m.dim = 3;
  m.vertices.resize(5, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  m.elements.resize(2, 4);
  m.elements << 0, 1, 2, 3, 1, 4, 2, 3;
  return m;
}

// Runs `read` on damaged versions of `original` written to `path`.
void torture(const fs::path& path, const std::string& original, const std::function<void()>& read) {
  auto attempt = [&](const std::string& content, const char* what, std::size_t k) {
    write_file(path, content);
    try {
      read();
    } catch (const MeshError& e) {
      const std::string msg = e.what();
      // The message names the damaged file (or, for TetGen, its partner file in the same folder).
      CHECK_MESSAGE(msg.rfind(path.parent_path().string(), 0) == 0,
                    what << " " << k << ": message does not start with the path: " << msg);
    } catch (const std::exception& e) {
      FAIL(what << " " << k << " of " << path << ": unexpected exception: " << e.what());
    }
  };
  // Every prefix of the first 160 bytes (headers), then every 7th.
  for (std::size_t len = 0; len < original.size(); len += len < 160 ? 1 : 7)
    attempt(original.substr(0, len), "prefix", len);
  std::mt19937 rng(12345);
  const char pool[] = "0123456789 \n\t-+.e$/#nafINE\x01\xff";
  for (std::size_t k = 0; k < 150; ++k) {
    std::string s = original;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int i = 0; i < edits && !s.empty(); ++i) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] = pool[rng() % (sizeof pool - 1)]; break;
        case 1: s.insert(at, 1, pool[rng() % (sizeof pool - 1)]); break;
        default: s.erase(at, 1); break;
      }
    }
    attempt(s, "mutation", k);
  }
}

}  // namespace

TEST_CASE("robustness: damaged MSH files of every version raise MeshError only") {
  TempDir tmp;
  const SimplexMesh m = small_mesh();
  struct Case {
    MshVersion v;
    bool binary;
    int size;
  };
  for (const Case c : {Case{MshVersion::v2_2, false, 8}, Case{MshVersion::v2_2, true, 8}, Case{MshVersion::v4_0, false, 8},
                       Case{MshVersion::v4_0, true, 8}, Case{MshVersion::v4_1, false, 8}, Case{MshVersion::v4_1, true, 8},
                       Case{MshVersion::v4_1, true, 4}}) {
    const auto src = tmp / "src.msh";
    write_msh(src, m, c.v, c.binary, c.size);
    const std::string original = mesh_test::read_text(src);
    REQUIRE(read_msh(src, 3).elements == m.elements);
    const auto path = tmp / "damaged.msh";
    torture(path, original, [&] { read_msh(path, 3); });
  }
}

TEST_CASE("robustness: damaged TetGen, OBJ, OFF and PVD files raise MeshError only") {
  TempDir tmp;
  const SimplexMesh m = small_mesh();
  write_tetgen(tmp / "src", m);
  const std::string node = mesh_test::read_text(tmp / "src.node");
  const std::string ele = mesh_test::read_text(tmp / "src.ele");
  write_file(tmp / "t.ele", ele);
  torture(tmp / "t.node", node, [&] { read_tetgen(tmp / "t"); });
  write_file(tmp / "u.node", node);
  torture(tmp / "u.ele", ele, [&] { read_tetgen(tmp / "u"); });

  const std::string obj = "# c\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 2//1 4//1 -2//1\n";
  torture(tmp / "s.obj", obj, [&] { read_obj_surface(tmp / "s.obj"); });
  torture(tmp / "p.obj", obj, [&] { read_planar_obj(tmp / "p.obj"); });
  const std::string off = "OFF\n# c\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2 255 0 0\n";
  torture(tmp / "s.off", off, [&] { read_off_surface(tmp / "s.off"); });

  {
    PvdSeries s(tmp / "src.pvd");
    s.add(0.5, "a.vtu");
    s.add(1.5, "b&c.vtu");
  }
  const std::string pvd = mesh_test::read_text(tmp / "src.pvd");
  torture(tmp / "r.pvd", pvd, [&] { PvdSeries s(tmp / "r.pvd", true); });
}
