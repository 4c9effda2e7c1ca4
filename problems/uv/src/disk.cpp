#include "dd_opt/uv/disk.hpp"
#include "dd_opt/mesh/geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace dd_opt::uv {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what, const std::string& expected = {}) {
  throw TopologyError(name + ": not a disk: " + what + (expected.empty() ? "" : " (expected " + expected + ")"));
}

std::uint64_t edge_key(Index a, Index b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

// Union-find over vertices, for the component count.
struct Components {
  std::vector<Index> parent;
  explicit Components(Index n) : parent(static_cast<size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  Index find(Index v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void join(Index a, Index b) { parent[find(a)] = find(b); }
};

}  // namespace

DiskInfo check_disk(const mesh::SurfaceMesh& mesh, const std::string& name) {
  const Eigen::MatrixXi& F = mesh.faces;
  const Index n = static_cast<Index>(mesh.vertices.rows());
  const Index m = static_cast<Index>(F.rows());
  if (F.cols() != 3) fail(name, "faces must be triangles");
  if (m == 0) fail(name, "no faces", "at least one triangle");
  for (Index t = 0; t < m; ++t)
    for (int a = 0; a < 3; ++a)
      if (F(t, a) < 0 || F(t, a) >= n) fail(name, "face " + std::to_string(t) + " refers to a missing vertex");

  // Unreferenced vertices would be free nodes without any energy.
  std::vector<char> used(static_cast<size_t>(n), 0);
  for (Index t = 0; t < m; ++t)
    for (int a = 0; a < 3; ++a) used[F(t, a)] = 1;
  for (Index v = 0; v < n; ++v)
    if (!used[v]) fail(name, "vertex " + std::to_string(v + 1) + " (1-based) is not used by any face");

  // Zero-area faces: no rest frame exists. (The readers reject them too; meshes built in memory
  // come here directly.)
  for (Index t = 0; t < m; ++t) {
    const Eigen::Vector3d p0 = mesh.vertices.row(F(t, 0)).transpose(), p1 = mesh.vertices.row(F(t, 1)).transpose(),
                          p2 = mesh.vertices.row(F(t, 2)).transpose();
    // stableNorm: the squared components of the cross product over- or underflow for coordinates
    // beyond about 1e±77, though the area itself is a normal double.
    const double area2 = (p1 - p0).cross(p2 - p0).stableNorm();
    if (!std::isfinite(area2))
      fail(name, "face " + std::to_string(t + 1) + " (1-based) has an area that is not finite",
           "coordinates whose products are doubles");
    if (!(area2 > 0.0))
      fail(name, "face " + std::to_string(t + 1) + " (1-based) has zero area", "non-degenerate triangles");
  }

  // Directed half-edges: each (a → b) may appear once; an edge has one or two faces, and two
  // faces must traverse it in opposite directions.
  std::unordered_map<std::uint64_t, std::array<Index, 2>> edge_faces;  // face of a→b with a<b, of b→a
  edge_faces.reserve(static_cast<size_t>(m) * 2);
  for (Index t = 0; t < m; ++t) {
    for (int k = 0; k < 3; ++k) {
      const Index a = F(t, k), b = F(t, (k + 1) % 3);
      auto [it, inserted] = edge_faces.try_emplace(edge_key(a, b), std::array<Index, 2>{-1, -1});
      Index& slot = it->second[a < b ? 0 : 1];
      if (slot >= 0) {
        const Index other = it->second[a < b ? 1 : 0];
        if (other >= 0)
          fail(name, "edge (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) +
                         ") is shared by more than two faces (non-manifold edge)");
        fail(name, "faces " + std::to_string(slot + 1) + " and " + std::to_string(t + 1) +
                       " traverse edge (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) +
                       ") in the same direction (inconsistent orientation or non-manifold edge)",
             "consistently oriented faces");
      }
      slot = t;
    }
  }
  const Index num_edges = static_cast<Index>(edge_faces.size());

  // Boundary half-edges (a → b) whose twin is missing; each boundary vertex must start exactly one.
  std::vector<Index> next(static_cast<size_t>(n), -1);
  Index boundary_edges = 0;
  for (const auto& [key, faces] : edge_faces) {
    if (faces[0] >= 0 && faces[1] >= 0) continue;
    const Index lo = static_cast<Index>(key & 0xffffffffu), hi = static_cast<Index>(key >> 32);
    const Index a = faces[0] >= 0 ? lo : hi, b = faces[0] >= 0 ? hi : lo;
    if (next[a] >= 0)
      fail(name, "vertex " + std::to_string(a + 1) + " lies on more than one boundary loop (non-manifold vertex)");
    next[a] = b;
    ++boundary_edges;
  }
  if (boundary_edges == 0) fail(name, "the surface is closed: no boundary loop", "exactly one boundary loop");

  // Manifold vertices: the faces around each vertex form one fan. Count, per vertex, the fans
  // reached by walking across interior edges; a manifold vertex has exactly one.
  {
    // For face t and local corner k, the opposite-direction neighbour across edge (v, next).
    std::vector<Index> degree(static_cast<size_t>(n), 0);
    for (Index t = 0; t < m; ++t)
      for (int k = 0; k < 3; ++k) ++degree[F(t, k)];
    // Fans per vertex = (#faces around v) − (#interior edges at v) for interior vertices gives 0
    // for a closed fan; for a boundary vertex an open fan has one more face than interior edges.
    std::vector<Index> interior_edges(static_cast<size_t>(n), 0);
    for (const auto& [key, faces] : edge_faces) {
      if (faces[0] < 0 || faces[1] < 0) continue;
      ++interior_edges[static_cast<Index>(key & 0xffffffffu)];
      ++interior_edges[static_cast<Index>(key >> 32)];
    }
    for (Index v = 0; v < n; ++v) {
      const Index open_fans = degree[v] - interior_edges[v];
      const bool on_boundary = next[v] >= 0;
      // An interior vertex with all edges interior has degree == interior edges (one closed fan,
      // or several closed fans: detected by the Euler test below); a boundary vertex has one more.
      if (on_boundary ? open_fans != 1 : open_fans != 0)
        fail(name, "vertex " + std::to_string(v + 1) + " is non-manifold (its faces form " +
                       std::to_string(std::max<Index>(open_fans, 1)) + " separate fans)");
    }
  }

  // Components.
  Components comp(n);
  for (Index t = 0; t < m; ++t) {
    comp.join(F(t, 0), F(t, 1));
    comp.join(F(t, 1), F(t, 2));
  }
  Index components = 0;
  for (Index v = 0; v < n; ++v) components += comp.find(v) == v ? 1 : 0;
  if (components != 1)
    fail(name, std::to_string(components) + " connected components", "one connected component");

  // Boundary loops.
  DiskInfo info;
  std::vector<char> seen(static_cast<size_t>(n), 0);
  Index loops = 0;
  for (Index v = 0; v < n; ++v) {
    if (next[v] < 0 || seen[v]) continue;
    ++loops;
    std::vector<Index> loop;
    Index w = v;
    while (!seen[w]) {
      seen[w] = 1;
      loop.push_back(w);
      w = next[w];
      if (w < 0) fail(name, "a boundary loop does not close");
    }
    if (loops == 1) info.boundary = std::move(loop);
  }
  if (loops != 1) fail(name, std::to_string(loops) + " boundary loops", "exactly one boundary loop");

  const Index euler = n - num_edges + m;
  if (euler != 1)
    fail(name, "Euler characteristic V - E + F = " + std::to_string(n) + " - " + std::to_string(num_edges) + " + " +
                   std::to_string(m) + " = " + std::to_string(euler) + " (a surface of genus > 0 or a non-manifold vertex)",
         "1");
  info.num_vertices = n;
  info.num_faces = m;
  info.num_edges = num_edges;
  return info;
}

std::vector<Eigen::Matrix2d> rest_frames(const mesh::SurfaceMesh& mesh, std::vector<double>& areas) {
  const Eigen::MatrixXi& F = mesh.faces;
  std::vector<Eigen::Matrix2d> frames(static_cast<size_t>(F.rows()));
  areas.resize(static_cast<size_t>(F.rows()));
  for (Eigen::Index t = 0; t < F.rows(); ++t) {
    const Eigen::Vector3d p0 = mesh.vertices.row(F(t, 0)).transpose();
    const Eigen::Vector3d e1 = mesh.vertices.row(F(t, 1)).transpose() - p0;
    const Eigen::Vector3d e2 = mesh.vertices.row(F(t, 2)).transpose() - p0;
    const double l1 = e1.norm();
    const Eigen::Vector3d x = e1 / l1;
    Eigen::Matrix2d Dm;
    Dm << l1, e2.dot(x), 0.0, x.cross(e2).norm();
    frames[static_cast<size_t>(t)] = Dm;
    areas[static_cast<size_t>(t)] = 0.5 * Dm(0, 0) * Dm(1, 1);
  }
  return frames;
}

Index count_flipped(const Eigen::MatrixXi& faces, const Eigen::MatrixXd& uv) { return mesh::count_inverted(uv, faces); }

}  // namespace dd_opt::uv
