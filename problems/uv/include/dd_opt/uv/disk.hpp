#pragma once
/// @file
/// Disk-topology checks and per-triangle rest frames of a surface to be parameterized.

#include <dd_opt/core/types.hpp>
#include <dd_opt/mesh/mesh.hpp>

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace dd_opt::uv {

/// A surface that cannot be parameterized as a disk. `what()` is
/// `NAME: not a disk: <what is wrong> (expected ...)`, naming the offending vertex, edge or count.
class TopologyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What `check_disk` found on a valid disk.
struct DiskInfo {
  Index num_vertices = 0;
  Index num_faces = 0;
  Index num_edges = 0;
  /// The boundary loop, in the order of the faces' orientation (each consecutive pair (b_k, b_k+1)
  /// is an edge (a, b) of some face written a → b).
  std::vector<Index> boundary;
};

/// Checks that `mesh` (faces m × 3, indices already in range and non-repeating, as the readers
/// guarantee) is a topological disk: every vertex used by a face; every edge used by one or two
/// faces, and the two faces of an interior edge orienting it oppositely (consistently oriented);
/// every vertex's faces forming one fan (manifold vertices); one connected component; exactly one
/// boundary loop; Euler characteristic V − E + F = 1; no face of zero area.
/// @throws TopologyError naming `name` and the first problem found.
DiskInfo check_disk(const mesh::SurfaceMesh& mesh, const std::string& name = "<surface>");

/// Per-triangle rest frames: face t = (p0, p1, p2) is laid out in its own plane as
/// D_m = [[|e1|, e2·ê1], [0, |ê1 × e2|]] (e1 = p1 − p0, e2 = p2 − p0), so det D_m = 2·area > 0.
/// `areas` receives the face areas.
std::vector<Eigen::Matrix2d> rest_frames(const mesh::SurfaceMesh& mesh, std::vector<double>& areas);

/// Number of faces whose UV image has non-positive signed area (`uv` n × 2); mesh::count_inverted.
Index count_flipped(const Eigen::MatrixXi& faces, const Eigen::MatrixXd& uv);

}  // namespace dd_opt::uv
