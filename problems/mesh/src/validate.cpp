// The element and face checks every reader applies (ReadOptions, mesh.hpp). Beyond the rules
// documented there, measures are computed on edge vectors scaled by a power of two near the
// bounding-box diagonal, so that neither the measure nor the relative degeneracy test
// |measure| <= 1e-14 * diag^dim over- or underflows whatever the size of the coordinates, and:
//   - a measure that overflows (tet edges beyond about 1e102, triangle edges beyond about
//     1e154) is refused, always, naming the element and its line; it is not called degenerate;
//   - a measure below the smallest normal double (DBL_MIN, 2.2e-308: tet edges below about
//     1e-102, triangle edges below about 1e-154) is refused unless ReadOptions::allow_degenerate:
//     a subnormal measure has lost precision, and its inverse, the rest shape's, overflows where
//     it is used;
//   - coordinates whose differences overflow (a span of more than DBL_MAX along an axis) are
//     refused for the file as a whole, naming the axis and the two vertices.
// For coordinates of ordinary size the scaling is exact, so every measure and decision is the
// same bit for bit as computing on the raw coordinates.
#include "io_util.hpp"

#include <Eigen/Geometry>

#include <cfloat>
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

/// The bounding box of the vertices as the measure checks use it: its diagonal, and the
/// power-of-two exponent of that diagonal. Edge vectors are scaled by 2^-exponent before their
/// determinants (or cross products) are taken, so that a measure is computed without over- or
/// underflow whatever the size of the coordinates; scaling by a power of two is exact, so for
/// coordinates of ordinary size every measure and every decision is the same, bit for bit, as
/// without it. Throws if the coordinates span more than the largest double along an axis.
struct BoxScale {
  double diagonal = 0.0;
  int exponent = 0;
  double scaled_diagonal() const { return std::ldexp(diagonal, -exponent); }
};

BoxScale box_scale(const Eigen::MatrixXd& V, const std::string& path) {
  BoxScale b;
  if (V.rows() == 0) return b;
  const Eigen::RowVectorXd lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const Eigen::RowVectorXd extent = hi - lo;
  for (Eigen::Index j = 0; j < extent.size(); ++j)
    if (!std::isfinite(extent[j])) {
      Eigen::Index vmin = 0, vmax = 0;
      V.col(j).minCoeff(&vmin);
      V.col(j).maxCoeff(&vmax);
      const char axis[] = {'x', 'y', 'z'};
      throw MeshError::in_file(path,
                               std::string("the coordinates span more than the largest double along ") + axis[j] +
                                   " (from vertex " + std::to_string(vmin) + " (0-based) at " + fmt_g(lo[j]) +
                                   " to vertex " + std::to_string(vmax) + " at " + fmt_g(hi[j]) +
                                   "): coordinate differences overflow",
                               "coordinate differences below 1.8e308 (scale the mesh down)");
    }
  b.diagonal = extent.norm();
  // The plain norm squares the extents: past 1e154 or below 1e-154 that over- or underflows.
  if (!std::isfinite(b.diagonal) || b.diagonal < 1e-150) b.diagonal = extent.stableNorm();
  if (b.diagonal > 0.0 && std::isfinite(b.diagonal)) b.exponent = std::ilogb(b.diagonal);
  return b;
}

Eigen::Vector3d scaled_edge(const Eigen::MatrixXd& V, int from, int to, int exponent) {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (Eigen::Index j = 0; j < V.cols(); ++j) e[j] = std::ldexp(V(to, j) - V(from, j), -exponent);
  return e;
}

/// det[x1-x0, x2-x0(, x3-x0)] of the edges scaled by 2^-exponent (the formulas of det3 / det2).
double scaled_det(const Eigen::MatrixXd& V, const int* v, int dim, int exponent) {
  const Eigen::Vector3d e1 = scaled_edge(V, v[0], v[1], exponent);
  const Eigen::Vector3d e2 = scaled_edge(V, v[0], v[2], exponent);
  if (dim == 2) return e1.x() * e2.y() - e1.y() * e2.x();
  const Eigen::Vector3d e3 = scaled_edge(V, v[0], v[3], exponent);
  return e1.dot(e2.cross(e3));
}

std::string article(const std::string& word) { return word.front() == 'a' ? "an" : "a"; }

/// Messages for a measure that is not a normal double although the element is not degenerate
/// relative to the bounding box: its coordinates are too large or too small for doubles.
std::string overflow_message(const std::string& measure_name, double measure) {
  return "has " + article(measure_name) + " " + measure_name + " that overflows (" + fmt_g(measure) +
         "): its coordinates are too large for double precision";
}
std::string underflow_message(const std::string& measure_name, double measure, double diag) {
  return "has " + article(measure_name) + " " + measure_name + " of " + fmt_g(measure) +
         ", below the smallest normal double (2.22507e-308): its coordinates (bbox diagonal " + fmt_g(diag) +
         ") are too small for double precision";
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
  const std::string measure_name = dim == 3 ? "volume" : "area";
  const BoxScale box = box_scale(V, path);
  const double diag = box.diagonal;
  // Measures and the tolerance 1e-14 * diag^dim in units of 2^(dim * exponent) (exact).
  const double tol = 1e-14 * std::pow(box.scaled_diagonal(), dim);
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
    const double scaled = scaled_det(V, v, dim, box.exponent);
    const double det = std::ldexp(scaled, dim * box.exponent);
    const double measure = std::abs(det) / fact;
    if (!std::isfinite(measure))
      throw element_error(path, where, bytes, e, kind, overflow_message(measure_name, measure),
                          "element " + measure_name + "s below 1.8e308 (scale the mesh down)");
    if (!options.allow_degenerate && !(std::abs(scaled) / fact > tol))
      throw element_error(path, where, bytes, e, kind,
                          std::string("is degenerate: ") + measure_name + " " + fmt_g(measure) +
                              " <= 1e-14 * (bbox diagonal " + fmt_g(diag) + ")^" + std::to_string(dim),
                          "a non-degenerate element, or ReadOptions::allow_degenerate");
    // Not degenerate for its size, but too small to be a normal double: a subnormal measure has
    // lost precision (and 1 / measure, the rest shape's inverse, overflows where it is used).
    if (!options.allow_degenerate && measure < DBL_MIN)
      throw element_error(path, where, bytes, e, kind, underflow_message(measure_name, measure, diag),
                          "element " + measure_name + "s of at least 2.22507e-308 (scale the mesh up), or "
                          "ReadOptions::allow_degenerate");
    if (!options.allow_inverted && scaled < 0)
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
  const BoxScale box = box_scale(V, path);
  const double diag = box.diagonal, scaled_diag = box.scaled_diagonal();
  const double tol = 1e-14 * scaled_diag * scaled_diag;  // in units of 2^(2 * exponent), as the areas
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
    const Eigen::Vector3d b = scaled_edge(V, v[0], v[1], box.exponent);
    const Eigen::Vector3d c = scaled_edge(V, v[0], v[2], box.exponent);
    const double scaled = 0.5 * b.cross(c).norm();
    const double area = std::ldexp(scaled, 2 * box.exponent);
    if (!std::isfinite(area))
      throw element_error(path, where, false, f, "face", overflow_message("area", area),
                          "face areas below 1.8e308 (scale the mesh down)");
    if (!options.allow_degenerate && !(scaled > tol))
      throw element_error(path, where, false, f, "face",
                          "is degenerate: area " + fmt_g(area) + " <= 1e-14 * (bbox diagonal " + fmt_g(diag) +
                              ")^2",
                          "a non-degenerate face, or ReadOptions::allow_degenerate");
    if (!options.allow_degenerate && area < DBL_MIN)
      throw element_error(path, where, false, f, "face", underflow_message("area", area, diag),
                          "face areas of at least 2.22507e-308 (scale the mesh up), or "
                          "ReadOptions::allow_degenerate");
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
