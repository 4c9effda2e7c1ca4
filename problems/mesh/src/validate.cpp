#include "io_util.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>

namespace dd_opt::mesh {

namespace {

std::string fmt_g(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

template <class Matrix>
double bbox_diagonal(const Matrix& v) {
  if (v.rows() == 0) return 0.0;
  return (v.colwise().maxCoeff() - v.colwise().minCoeff()).norm();
}

// Builds the error for element e: at its recorded line / byte if known, else by index.
MeshError element_error(const std::string& path, const std::vector<std::uint64_t>* where, bool bytes,
                        Index e, const std::string& kind, const std::string& message,
                        const std::string& expected) {
  const std::string what = kind + " " + std::to_string(e) + " (0-based)";
  if (where != nullptr && static_cast<std::size_t>(e) < where->size()) {
    const std::uint64_t pos = (*where)[static_cast<std::size_t>(e)];
    return bytes ? MeshError::at_byte(path, pos, what + " " + message, expected)
                 : MeshError::at_line(path, pos, what + " " + message, expected);
  }
  return MeshError::in_file(path, what + " " + message, expected);
}

double det3(const Eigen::MatrixXd& V, int a, int b, int c, int d) {
  const Eigen::Vector3d x0 = V.row(a).transpose();
  const Eigen::Vector3d e1 = V.row(b).transpose() - x0;
  const Eigen::Vector3d e2 = V.row(c).transpose() - x0;
  const Eigen::Vector3d e3 = V.row(d).transpose() - x0;
  return e1.dot(e2.cross(e3));
}
double det2(const Eigen::MatrixXd& V, int a, int b, int c) {
  const double ux = V(b, 0) - V(a, 0), uy = V(b, 1) - V(a, 1);
  const double vx = V(c, 0) - V(a, 0), vy = V(c, 1) - V(a, 1);
  return ux * vy - uy * vx;
}

void check_finite(const Eigen::MatrixXd& V, const std::string& name) {
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index j = 0; j < V.cols(); ++j)
      if (!std::isfinite(V(i, j)))
        throw MeshError::in_file(name, "vertex " + std::to_string(i) + " has a non-finite coordinate",
                                 "finite coordinates");
}

}  // namespace

double signed_measure(const SimplexMesh& mesh, Index e) {
  const auto& T = mesh.elements;
  if (mesh.dim == 3) return det3(mesh.vertices, T(e, 0), T(e, 1), T(e, 2), T(e, 3)) / 6.0;
  return det2(mesh.vertices, T(e, 0), T(e, 1), T(e, 2)) / 2.0;
}

namespace detail {

void validate_elements(const SimplexMesh& mesh, const ReadOptions& options, const std::string& path,
                       const std::vector<std::uint64_t>* where, bool bytes) {
  const int dim = mesh.dim;
  const int k = dim + 1;
  const auto& V = mesh.vertices;
  const auto& T = mesh.elements;
  const Index n = static_cast<Index>(V.rows());
  const std::string kind = dim == 3 ? "tetrahedron" : "triangle";
  const double diag = bbox_diagonal(V);
  const double tol = 1e-14 * std::pow(diag, dim);
  const double fact = dim == 3 ? 6.0 : 2.0;
  for (Index e = 0; e < T.rows(); ++e) {
    int v[4] = {0, 0, 0, 0};
    for (int j = 0; j < k; ++j) {
      v[j] = T(e, j);
      if (v[j] < 0 || v[j] >= n)
        throw element_error(path, where, bytes, e, kind,
                            "uses vertex " + std::to_string(v[j]) + " (0-based), out of range",
                            "indices below the vertex count " + std::to_string(n));
    }
    for (int a = 0; a < k; ++a)
      for (int b = a + 1; b < k; ++b)
        if (v[a] == v[b])
          throw element_error(path, where, bytes, e, kind,
                              "repeats vertex " + std::to_string(v[a]) + " (0-based)",
                              std::to_string(k) + " distinct vertices");
    const double det = dim == 3 ? det3(V, v[0], v[1], v[2], v[3]) : det2(V, v[0], v[1], v[2]);
    const double measure = std::abs(det) / fact;
    if (!options.allow_degenerate && !(measure > tol))
      throw element_error(path, where, bytes, e, kind,
                          std::string("is degenerate: ") + (dim == 3 ? "volume " : "area ") + fmt_g(measure) +
                              " <= 1e-14 * (bbox diagonal " + fmt_g(diag) + ")^" + std::to_string(dim),
                          "a non-degenerate element, or ReadOptions::allow_degenerate");
    if (!options.allow_inverted && det < 0)
      throw element_error(path, where, bytes, e, kind,
                          std::string("is inverted: ") +
                              (dim == 3 ? "det[x1-x0, x2-x0, x3-x0] = " : "det[x1-x0, x2-x0] = ") + fmt_g(det),
                          dim == 3 ? "positive orientation, or ReadOptions::allow_inverted"
                                   : "counter-clockwise triangles, or ReadOptions::allow_inverted");
  }
}

void validate_faces(const SurfaceMesh& mesh, const ReadOptions& options, const std::string& path,
                    const std::vector<std::uint64_t>* where) {
  const auto& V = mesh.vertices;
  const auto& F = mesh.faces;
  const Index n = static_cast<Index>(V.rows());
  const double diag = bbox_diagonal(V);
  const double tol = 1e-14 * diag * diag;
  for (Index f = 0; f < F.rows(); ++f) {
    int v[3] = {0, 0, 0};
    for (int j = 0; j < 3; ++j) {
      v[j] = F(f, j);
      if (v[j] < 0 || v[j] >= n)
        throw element_error(path, where, false, f, "face",
                            "uses vertex " + std::to_string(v[j]) + " (0-based), out of range",
                            "indices below the vertex count " + std::to_string(n));
    }
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
      throw element_error(path, where, false, f, "face", "repeats a vertex", "3 distinct vertices");
    const Eigen::Vector3d a = V.row(v[0]).transpose();
    const Eigen::Vector3d b = V.row(v[1]).transpose();
    const Eigen::Vector3d c = V.row(v[2]).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (!options.allow_degenerate && !(area > tol))
      throw element_error(path, where, false, f, "face",
                          "is degenerate: area " + fmt_g(area) + " <= 1e-14 * (bbox diagonal " + fmt_g(diag) +
                              ")^2",
                          "a non-degenerate face, or ReadOptions::allow_degenerate");
  }
}

}  // namespace detail

void validate(const SimplexMesh& mesh, const ReadOptions& options, const std::string& name) {
  if (mesh.dim != 2 && mesh.dim != 3)
    throw MeshError::in_file(name, "dim is " + std::to_string(mesh.dim), "2 or 3");
  if (mesh.vertices.cols() != mesh.dim)
    throw MeshError::in_file(name, "vertices have " + std::to_string(mesh.vertices.cols()) + " columns",
                             std::to_string(mesh.dim) + " columns (dim)");
  if (mesh.elements.cols() != mesh.dim + 1)
    throw MeshError::in_file(name, "elements have " + std::to_string(mesh.elements.cols()) + " columns",
                             std::to_string(mesh.dim + 1) + " columns (dim + 1)");
  check_finite(mesh.vertices, name);
  detail::validate_elements(mesh, options, name, nullptr, false);
}

void validate(const SurfaceMesh& mesh, const ReadOptions& options, const std::string& name) {
  if (mesh.vertices.cols() != 3)
    throw MeshError::in_file(name, "vertices have " + std::to_string(mesh.vertices.cols()) + " columns",
                             "3 columns");
  if (mesh.faces.cols() != 3)
    throw MeshError::in_file(name, "faces have " + std::to_string(mesh.faces.cols()) + " columns", "3 columns");
  check_finite(mesh.vertices, name);
  detail::validate_faces(mesh, options, name, nullptr);
}

}  // namespace dd_opt::mesh
