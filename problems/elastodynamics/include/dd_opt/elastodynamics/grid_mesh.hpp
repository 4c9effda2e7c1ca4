#pragma once
/// @file
/// The 2D procedural grid of the original DOT code (`shape grid`): the rest mesh
/// of a scene whose /mesh/grid is set (docs/scene-format.md, "The 2D grid").

#include "dd_opt/core/types.hpp"

#include <Eigen/Core>

#include <vector>

namespace dd_opt::elastodynamics {

/// The 2D procedural grid of the original (`shape grid`).
///
/// Rule: c = ⌊√(resolution / 2)⌋ cells per side (resolution is the target triangle count; at
/// least 1 cell), (c+1)² nodes, 2c² triangles; resolution 1000 → 22 cells, 23 × 23 nodes, 968
/// triangles. Node (row, col) has index row·(c+1) + col and position (col, row)·size/c, so rows run
/// bottom to top and x grows fastest. Cell (row, col) with corners a = (row, col), b = (row, col+1),
/// c = (row+1, col+1), d = (row+1, col) is split along its a–c diagonal (lower-left to upper-right)
/// into the counter-clockwise triangles (a, b, c) and (a, c, d).
struct GridMesh {
  Eigen::MatrixXd nodes;      ///< (c+1)² × 2
  Eigen::MatrixXi triangles;  ///< 2c² × 3, counter-clockwise, 0-based
  int cells_per_side = 0;
  int nodes_per_side() const { return cells_per_side + 1; }
  /// First / last grid column, bottom to top (the original's 2D scripts use them as borders).
  std::vector<Index> left_column() const;
  std::vector<Index> right_column() const;
};
int grid_cells_per_side(int resolution);
GridMesh make_grid_mesh(int resolution, double size);

}  // namespace dd_opt::elastodynamics
