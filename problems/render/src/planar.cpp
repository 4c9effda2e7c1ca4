#include <dd_opt/render/planar.hpp>

#include "raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace dd_opt::render {

Image render_planar_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Planar2DOptions& o) {
  constexpr const char* who = "dd_opt::render::render_planar_mesh";
  detail::check_image_options(who, o.width, o.height, o.supersample, o.margin);
  if (V.cols() < 2 && V.rows() > 0)
    throw std::invalid_argument(std::string(who) + ": V must be n x 2, got " + std::to_string(V.cols()) + " columns");
  if (F.cols() != 3 && F.rows() > 0)
    throw std::invalid_argument(std::string(who) + ": F must be m x 3, got " + std::to_string(F.cols()) + " columns");
  if (!o.face_colors.empty() && o.face_colors.size() != std::size_t(F.rows()))
    throw std::invalid_argument(std::string(who) + ": face_colors has " + std::to_string(o.face_colors.size()) +
                                " entries for " + std::to_string(F.rows()) + " faces");
  if (o.draw_edges && !(o.edge_width >= 0 && std::isfinite(o.edge_width)))
    throw std::invalid_argument(std::string(who) + ": edge_width must be finite and >= 0");

  const int ss = o.supersample;
  const int sw = o.width * ss, sh = o.height * ss;  // the sample grid
  const Eigen::Index n = V.rows(), m = F.rows();

  auto finite = [&](Eigen::Index i) { return std::isfinite(V(i, 0)) && std::isfinite(V(i, 1)); };
  auto drawable = [&](Eigen::Index f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= n || !finite(F(f, k))) return false;
    return true;
  };
  std::vector<char> used(std::size_t(n), 0);
  for (Eigen::Index f = 0; f < m; ++f)
    if (drawable(f))
      for (int k = 0; k < 3; ++k) used[std::size_t(F(f, k))] = 1;

  Eigen::AlignedBox2d box;
  if (o.frame_box && !o.frame_box->isEmpty() && o.frame_box->min().allFinite() && o.frame_box->max().allFinite()) {
    box = *o.frame_box;
  } else {
    for (Eigen::Index i = 0; i < n; ++i)
      if (used[std::size_t(i)]) box.extend(Eigen::Vector2d(V(i, 0), V(i, 1)));
  }
  const detail::Fit fit = box.isEmpty() ? detail::Fit{}
                                        : detail::fit_box(box.min().x(), box.max().x(), box.min().y(),
                                                          box.max().y(), sw, sh, o.margin);
  std::vector<Eigen::Vector3d> P(std::size_t(n), Eigen::Vector3d::Zero());
  for (Eigen::Index i = 0; i < n; ++i)
    if (used[std::size_t(i)])
      P[std::size_t(i)] = Eigen::Vector3d(0.5 * sw + fit.scale * (V(i, 0) - fit.cx),
                                          0.5 * sh - fit.scale * (V(i, 1) - fit.cy), 0.0);

  // Fill in index order: a later triangle covers an earlier one.
  std::vector<detail::Tri> tris;
  tris.reserve(std::size_t(m));
  for (Eigen::Index f = 0; f < m; ++f) {
    detail::Tri t;
    if (!drawable(f) ||
        !detail::setup_triangle(P[std::size_t(F(f, 0))], P[std::size_t(F(f, 1))], P[std::size_t(F(f, 2))], t))
      continue;
    t.face = static_cast<int>(f);
    tris.push_back(t);
  }

  // Every edge once, drawn over the fills.
  std::vector<detail::Segment> segments;
  if (o.draw_edges && o.edge_width > 0) {
    std::vector<std::pair<int, int>> edges;
    edges.reserve(3 * std::size_t(m));
    for (Eigen::Index f = 0; f < m; ++f) {
      if (!drawable(f)) continue;
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    segments.reserve(edges.size());
    for (const auto& [a, b] : edges) segments.push_back({P[std::size_t(a)].head<2>(), P[std::size_t(b)].head<2>()});
  }
  const double half = 0.5 * o.edge_width * ss;
  const float edge_rgb[3] = {detail::channel(o.edge_color.r), detail::channel(o.edge_color.g),
                             detail::channel(o.edge_color.b)};

  Image img(o.width, o.height);
  const int band_rows = detail::band_rows_for(ss);
  const detail::Bins tri_bins(sh, band_rows, tris.size(), [&](std::size_t k) {
    return std::pair{tris[k].miny, tris[k].maxy};
  });
  const detail::Bins seg_bins(sh, band_rows, segments.size(), [&](std::size_t k) {
    const auto& sg = segments[k];
    return std::pair{std::min(sg.p.y(), sg.q.y()) - half - 1.0, std::max(sg.p.y(), sg.q.y()) + half + 1.0};
  });
  detail::render_bands(sw, sh, tri_bins, tris, false, true, [&](detail::Band& band, int b) {
    const std::size_t n = band.id.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t id = band.id[k];
      const Rgb c = id < 0 ? o.background
                           : (o.face_colors.empty() ? o.fill : o.face_colors[std::size_t(tris[std::size_t(id)].face)]);
      band.color[3 * k] = detail::channel(c.r);
      band.color[3 * k + 1] = detail::channel(c.g);
      band.color[3 * k + 2] = detail::channel(c.b);
    }
    if (b < seg_bins.bands())
      for (const std::int32_t k : seg_bins.band(b)) detail::draw_segment(band, segments[std::size_t(k)], half, edge_rgb);
    detail::downsample(band, ss, img);
  });
  return img;
}

}  // namespace dd_opt::render
