#include "raster.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dd_opt::render::detail {

void check_image_options(const char* who, int width, int height, int supersample, double margin) {
  auto fail = [who](const std::string& what) { throw std::invalid_argument(std::string(who) + ": " + what); };
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    fail("image size " + std::to_string(width) + "x" + std::to_string(height) + " outside 1..16384");
  if (supersample < 1 || supersample > 8) fail("supersample " + std::to_string(supersample) + " outside 1..8");
  if (!(margin >= 0.0 && margin < 0.5)) fail("margin " + std::to_string(margin) + " outside [0, 0.5)");
}

bool setup_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, Tri& t) {
  if (!p0.allFinite() || !p1.allFinite() || !p2.allFinite()) return false;
  const Eigen::Vector3d* p[3] = {&p0, &p1, &p2};
  const double area2 = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p1.y() - p0.y()) * (p2.x() - p0.x());
  if (!std::isfinite(area2) || std::abs(area2) < 1e-10) return false;
  const double inv = 1.0 / area2;
  for (int i = 0; i < 3; ++i) {
    // lambda_i is the signed area of (p_{i+1}, p_{i+2}, x) over the whole area.
    const Eigen::Vector3d& b = *p[(i + 1) % 3];
    const Eigen::Vector3d& c = *p[(i + 2) % 3];
    t.la[i] = -(c.y() - b.y()) * inv;
    t.lb[i] = (c.x() - b.x()) * inv;
    t.lc[i] = ((c.y() - b.y()) * b.x() - (c.x() - b.x()) * b.y()) * inv;
    const double len = std::hypot(c.x() - b.x(), c.y() - b.y());
    t.height[i] = std::abs(area2) / len;
  }
  t.za = t.la[0] * p0.z() + t.la[1] * p1.z() + t.la[2] * p2.z();
  t.zb = t.lb[0] * p0.z() + t.lb[1] * p1.z() + t.lb[2] * p2.z();
  t.zc = t.lc[0] * p0.z() + t.lc[1] * p1.z() + t.lc[2] * p2.z();
  t.minx = std::min({p0.x(), p1.x(), p2.x()});
  t.maxx = std::max({p0.x(), p1.x(), p2.x()});
  t.miny = std::min({p0.y(), p1.y(), p2.y()});
  t.maxy = std::max({p0.y(), p1.y(), p2.y()});
  return std::isfinite(t.za) && std::isfinite(t.zb) && std::isfinite(t.zc);
}

namespace {

// Sample indices i with i + 0.5 in [lo, hi], clipped to [first, last]; empty when .first > .second.
std::pair<int, int> sample_range(double lo, double hi, int first, int last) {
  const double a = std::clamp(std::ceil(lo - 0.5), double(first), double(last) + 1.0);
  const double b = std::clamp(std::floor(hi - 0.5), double(first) - 1.0, double(last));
  return {static_cast<int>(a), static_cast<int>(b)};
}

constexpr double kInsideTol = -1e-9;  // keeps samples exactly on a shared edge from falling through both

void rasterize(Band& band, const Tri& t, std::int32_t id) {
  const auto [x0, x1] = sample_range(t.minx, t.maxx, 0, band.w - 1);
  const auto [y0, y1] = sample_range(t.miny, t.maxy, band.y0, band.y1 - 1);
  if (x0 > x1 || y0 > y1) return;
  const bool depth_test = !band.depth.empty();
  for (int y = y0; y <= y1; ++y) {
    const double sy = y + 0.5;
    // The x interval where every lambda_i = la_i x + r_i >= tol.
    double lo = x0 + 0.5, hi = x1 + 0.5;
    for (int i = 0; i < 3; ++i) {
      const double r = t.lb[i] * sy + t.lc[i];
      if (t.la[i] > 0) {
        lo = std::max(lo, (kInsideTol - r) / t.la[i]);
      } else if (t.la[i] < 0) {
        hi = std::min(hi, (kInsideTol - r) / t.la[i]);
      } else if (r < kInsideTol) {
        hi = -1.0;
      }
    }
    const auto [xa, xb] = sample_range(lo, hi, x0, x1);
    if (xa > xb) continue;
    const std::size_t row = band.index(0, y);
    std::int32_t* ids = band.id.data() + row;
    if (depth_test) {
      float* depth = band.depth.data() + row;
      double z = t.za * (xa + 0.5) + t.zb * sy + t.zc;
      for (int x = xa; x <= xb; ++x, z += t.za) {
        const float zf = static_cast<float>(z);
        if (zf < depth[x]) {
          depth[x] = zf;
          ids[x] = id;
        }
      }
    } else {
      std::fill(ids + xa, ids + xb + 1, id);
    }
  }
}

}  // namespace

Bins::Bins(int h, int band_rows, std::size_t count,
           const std::function<std::pair<double, double>(std::size_t)>& yrange)
    : band_rows_(band_rows) {
  const int nb = (h + band_rows - 1) / band_rows;
  std::vector<std::pair<int, int>> span(count, {1, 0});
  std::vector<std::size_t> n(std::size_t(nb) + 1, 0);
  for (std::size_t k = 0; k < count; ++k) {
    const auto [lo, hi] = yrange(k);
    if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
    const auto [r0, r1] = sample_range(lo, hi, 0, h - 1);
    if (r0 > r1) continue;
    span[k] = {r0 / band_rows, r1 / band_rows};
    for (int b = span[k].first; b <= span[k].second; ++b) ++n[std::size_t(b) + 1];
  }
  for (int b = 0; b < nb; ++b) n[std::size_t(b) + 1] += n[std::size_t(b)];
  offset_ = n;
  items_.resize(n.back());
  for (std::size_t k = 0; k < count; ++k)
    for (int b = span[k].first; b <= span[k].second; ++b) items_[n[std::size_t(b)]++] = static_cast<std::int32_t>(k);
}

void render_bands(int w, int h, const Bins& bins, const std::vector<Tri>& tris, bool depth_test, bool with_color,
                  const std::function<void(Band&, int)>& finish) {
  tbb::enumerable_thread_specific<Band> buffers;
  tbb::parallel_for(tbb::blocked_range<int>(0, bins.bands(), 1), [&](const tbb::blocked_range<int>& r) {
    Band& band = buffers.local();
    for (int b = r.begin(); b < r.end(); ++b) {
      band.w = w;
      band.y0 = b * bins.band_rows();
      band.y1 = std::min(h, band.y0 + bins.band_rows());
      const std::size_t n = std::size_t(w) * std::size_t(band.y1 - band.y0);
      band.id.assign(n, -1);
      if (depth_test) band.depth.assign(n, std::numeric_limits<float>::infinity());
      if (with_color) band.color.resize(3 * n);  // the caller fills it
      for (const std::int32_t k : bins.band(b)) rasterize(band, tris[std::size_t(k)], k);
      finish(band, b);
    }
  });
}

void draw_segment(Band& band, const Segment& seg, double half_width, const float rgb[3]) {
  const Eigen::Vector2d& p = seg.p;
  const Eigen::Vector2d& q = seg.q;
  if (!p.allFinite() || !q.allFinite() || !(half_width > 0)) return;
  const Eigen::Vector2d d = q - p;
  const double len2 = d.squaredNorm();
  const double r = half_width + 1.0;  // reach of the anti-aliased fringe
  const double outer2 = (half_width + 0.5) * (half_width + 0.5);
  const auto [y0, y1] = sample_range(std::min(p.y(), q.y()) - r, std::max(p.y(), q.y()) + r, band.y0, band.y1 - 1);
  for (int y = y0; y <= y1; ++y) {
    const double sy = y + 0.5;
    // x extent of the part of the segment within r of this row
    double xlo = std::min(p.x(), q.x()), xhi = std::max(p.x(), q.x());
    if (std::abs(d.y()) > 1e-12) {
      const double ta = std::clamp((sy - r - p.y()) / d.y(), 0.0, 1.0);
      const double tb = std::clamp((sy + r - p.y()) / d.y(), 0.0, 1.0);
      xlo = std::min(p.x() + ta * d.x(), p.x() + tb * d.x());
      xhi = std::max(p.x() + ta * d.x(), p.x() + tb * d.x());
    }
    const auto [x0, x1] = sample_range(xlo - r, xhi + r, 0, band.w - 1);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d c(x + 0.5, sy);
      const double tt = len2 > 0 ? std::clamp((c - p).dot(d) / len2, 0.0, 1.0) : 0.0;
      const double dist2 = (c - (p + tt * d)).squaredNorm();
      if (dist2 >= outer2) continue;
      const float a = static_cast<float>(std::min(1.0, half_width + 0.5 - std::sqrt(dist2)));
      float* out = band.color.data() + 3 * band.index(x, y);
      for (int ch = 0; ch < 3; ++ch) out[ch] += a * (rgb[ch] - out[ch]);
    }
  }
}

void downsample(const Band& band, int ss, Image& out) {
  const int W = out.width();
  const float norm = 1.0f / float(ss * ss);
  std::vector<float> acc(3 * std::size_t(W));
  for (int Y = band.y0 / ss; Y < band.y1 / ss; ++Y) {
    std::fill(acc.begin(), acc.end(), 0.0f);
    for (int j = 0; j < ss; ++j) {
      const float* row = band.color.data() + 3 * band.index(0, Y * ss + j);
      for (int X = 0; X < W; ++X)
        for (int i = 0; i < ss; ++i)
          for (int ch = 0; ch < 3; ++ch) acc[3 * std::size_t(X) + ch] += row[3 * std::size_t(X * ss + i) + ch];
    }
    std::uint8_t* dst = out.data() + 3 * std::size_t(Y) * std::size_t(W);
    for (std::size_t k = 0; k < 3 * std::size_t(W); ++k)
      dst[k] = static_cast<std::uint8_t>(std::clamp(acc[k] * norm + 0.5f, 0.0f, 255.0f));
  }
}

Fit fit_box(double xmin, double xmax, double ymin, double ymax, int w, int h, double margin) {
  Fit fit;
  if (!(xmin <= xmax) || !(ymin <= ymax) || !std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin)) return fit;
  fit.cx = 0.5 * (xmin + xmax);
  fit.cy = 0.5 * (ymin + ymax);
  const double ex = xmax - xmin, ey = ymax - ymin;
  double scale = std::numeric_limits<double>::infinity();
  if (ex > 0) scale = w * (1 - 2 * margin) / ex;
  if (ey > 0) scale = std::min(scale, h * (1 - 2 * margin) / ey);
  fit.scale = (std::isfinite(scale) && scale > 0) ? scale : 1.0;
  return fit;
}

}  // namespace dd_opt::render::detail
