#include "dd_opt/elastodynamics/grid_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dd_opt::elastodynamics {

int grid_cells_per_side(int resolution) {
  if (resolution < 2) throw std::invalid_argument("grid_cells_per_side: resolution must be >= 2");
  const int c = static_cast<int>(std::floor(std::sqrt(static_cast<double>(resolution) / 2.0)));
  return std::max(1, c);
}

GridMesh make_grid_mesh(int resolution, double size) {
  if (!(size > 0.0) || !std::isfinite(size)) throw std::invalid_argument("make_grid_mesh: size must be > 0");
  GridMesh g;
  const int c = grid_cells_per_side(resolution);
  const int m = c + 1;
  g.cells_per_side = c;
  g.nodes.resize(static_cast<Eigen::Index>(m) * m, 2);
  for (int row = 0; row < m; ++row)
    for (int col = 0; col < m; ++col) {
      const Eigen::Index v = static_cast<Eigen::Index>(row) * m + col;
      g.nodes(v, 0) = size * col / c;
      g.nodes(v, 1) = size * row / c;
    }
  g.triangles.resize(2 * static_cast<Eigen::Index>(c) * c, 3);
  Eigen::Index t = 0;
  for (int row = 0; row < c; ++row)
    for (int col = 0; col < c; ++col) {
      const int a = row * m + col, b = a + 1, cc = a + m + 1, dd = a + m;
      g.triangles.row(t++) << a, b, cc;
      g.triangles.row(t++) << a, cc, dd;
    }
  return g;
}

std::vector<Index> GridMesh::left_column() const {
  std::vector<Index> v;
  const int m = nodes_per_side();
  for (int row = 0; row < m; ++row) v.push_back(row * m);
  return v;
}

std::vector<Index> GridMesh::right_column() const {
  std::vector<Index> v;
  const int m = nodes_per_side();
  for (int row = 0; row < m; ++row) v.push_back(row * m + m - 1);
  return v;
}

}  // namespace dd_opt::elastodynamics
