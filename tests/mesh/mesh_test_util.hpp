#pragma once
// Helpers shared by the mesh tests: temporary folders, files from strings, error capture.

#include <dd_opt/mesh/mesh.hpp>
#include <dd_opt/mesh/mesh_error.hpp>

#include <Eigen/Geometry>

#include <doctest/doctest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace mesh_test {

namespace fs = std::filesystem;

/// A fresh folder under the system temp folder, removed when the object goes away.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("dd_opt_mesh_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline fs::path write_file(const fs::path& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary);
  f << content;
  f.close();
  REQUIRE_MESSAGE(f.good(), "cannot write test file " << path);
  return path;
}

inline std::string read_text(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Runs `f`, which must throw a MeshError, and returns the error's what().
inline std::string mesh_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const dd_opt::mesh::MeshError& e) {
    return e.what();
  } catch (const std::exception& e) {
    FAIL("expected a MeshError, got another exception: " << e.what());
    return {};
  }
  FAIL("expected a MeshError, but nothing was thrown");
  return {};
}

/// Checks that `message` starts with `path:LINE: ` and contains `fragment`.
inline void check_line_error(const std::string& message, const fs::path& path, int line,
                             const std::string& fragment) {
  const std::string prefix = path.string() + ":" + std::to_string(line) + ": ";
  CHECK_MESSAGE(message.rfind(prefix, 0) == 0, "message '" << message << "' should start with '" << prefix << "'");
  CHECK_MESSAGE(message.find(fragment) != std::string::npos,
                "message '" << message << "' should contain '" << fragment << "'");
}

/// Checks that `message` starts with `path: byte ` and contains `fragment`.
inline void check_byte_error(const std::string& message, const fs::path& path, const std::string& fragment) {
  const std::string prefix = path.string() + ": byte ";
  CHECK_MESSAGE(message.rfind(prefix, 0) == 0, "message '" << message << "' should start with '" << prefix << "'");
  CHECK_MESSAGE(message.find(fragment) != std::string::npos,
                "message '" << message << "' should contain '" << fragment << "'");
}

/// The shared data folder; the calling test fails (not skips) when it is missing.
inline fs::path shared_data_dir() {
  const fs::path dir = DD_OPT_SHARED_DATA_DIR;
  REQUIRE_MESSAGE(fs::is_directory(dir / "tet"),
                  "shared data folder " << dir
                                        << " (DD_OPT_SHARED_DATA_DIR) with tet/ not found: these tests need the "
                                           "team's shared meshes; set DD_OPT_SHARED_DATA_DIR when configuring");
  return dir;
}

inline fs::path project_data_dir() {
  const fs::path dir = DD_OPT_PROJECT_DATA_DIR;
  REQUIRE_MESSAGE(fs::is_directory(dir), "project data folder " << dir << " (DD_OPT_PROJECT_DATA_DIR) not found");
  return dir;
}

/// Signed volume of the solid bounded by the closed triangle surface (V, F), by the divergence
/// theorem: sum over faces of x0 . (x1 x x2) / 6.
inline double enclosed_volume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double vol = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose();
    const Eigen::Vector3d b = V.row(F(f, 1)).transpose();
    const Eigen::Vector3d c = V.row(F(f, 2)).transpose();
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

inline double total_signed_volume(const dd_opt::mesh::SimplexMesh& m) {
  double vol = 0;
  for (Eigen::Index e = 0; e < m.elements.rows(); ++e) vol += dd_opt::mesh::signed_measure(m, static_cast<int>(e));
  return vol;
}

}  // namespace mesh_test

namespace mesh_test {

/// Joins lines with '\n' (and a final '\n'), so that lines[i] is line i + 1 of the file.
inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

}  // namespace mesh_test
