#include <dd_opt/mesh/mesh.hpp>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace dd_opt::mesh {

Eigen::MatrixXi boundary_faces(const Eigen::MatrixXi& tets) {
  if (tets.cols() != 4 && tets.rows() != 0) throw std::invalid_argument("boundary_faces: tets must be m x 4");
  // Outward faces of a positively oriented tet (a, b, c, d) = (0, 1, 2, 3).
  static constexpr int local[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  const Eigen::Index m = tets.rows();
  const std::size_t nf = static_cast<std::size_t>(4 * m);
  if (nf == 0) return Eigen::MatrixXi(0, 3);
  // Bucket the faces by their smallest vertex (counting sort), then match within each bucket
  // by the other two vertices: linear time apart from sorting the small buckets.
  struct Rest {
    int b, c;  // the two larger vertices, b < c
    int id;    // 4 * tet + local face
  };
  std::vector<int> lo(nf);
  std::vector<Rest> rest(nf);
  int max_vertex = 0;
  for (Eigen::Index t = 0; t < m; ++t) {
    for (int l = 0; l < 4; ++l) {
      int k[3] = {tets(t, local[l][0]), tets(t, local[l][1]), tets(t, local[l][2])};
      if (k[0] > k[1]) std::swap(k[0], k[1]);
      if (k[1] > k[2]) std::swap(k[1], k[2]);
      if (k[0] > k[1]) std::swap(k[0], k[1]);
      if (k[0] < 0) throw std::invalid_argument("boundary_faces: negative vertex index");
      const std::size_t f = static_cast<std::size_t>(4 * t + l);
      lo[f] = k[0];
      rest[f] = Rest{k[1], k[2], static_cast<int>(f)};
      max_vertex = std::max(max_vertex, k[2]);
    }
  }
  std::vector<std::size_t> start(static_cast<std::size_t>(max_vertex) + 2, 0);
  for (std::size_t f = 0; f < nf; ++f) ++start[static_cast<std::size_t>(lo[f]) + 1];
  for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<Rest> bucketed(nf);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < nf; ++f) bucketed[fill[static_cast<std::size_t>(lo[f])]++] = rest[f];
  }
  std::vector<char> single(nf, 0);
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    const auto b = bucketed.begin() + static_cast<std::ptrdiff_t>(start[v]);
    const auto e = bucketed.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
    std::sort(b, e, [](const Rest& x, const Rest& y) { return x.b != y.b ? x.b < y.b : x.c < y.c; });
    for (auto i = b; i != e;) {
      auto j = i + 1;
      while (j != e && j->b == i->b && j->c == i->c) ++j;
      if (j - i == 1) single[static_cast<std::size_t>(i->id)] = 1;
      i = j;
    }
  }
  Eigen::Index count = 0;
  for (char s : single) count += s;
  Eigen::MatrixXi out(count, 3);
  Eigen::Index r = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    if (!single[f]) continue;
    const Eigen::Index t = static_cast<Eigen::Index>(f / 4);
    const int l = static_cast<int>(f % 4);
    for (int j = 0; j < 3; ++j) out(r, j) = tets(t, local[l][j]);
    ++r;
  }
  return out;
}

}  // namespace dd_opt::mesh
