#pragma once
// Internal rasterisation core shared by the surface and planar renderers.
//
// Coordinates are in samples (the supersampled grid): sample (i, j) has its centre at
// (i + 0.5, j + 0.5), y down. The grid is processed in horizontal bands of a few dozen sample
// rows, in parallel: each band gets small depth / id (/ colour) buffers, the triangles (and lines)
// binned to it are drawn in index order, and the caller turns the band into output pixels before
// the buffers are reused. Results never depend on the number of threads.

#include <dd_opt/render/image.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

namespace dd_opt::render::detail {

/// Throws std::invalid_argument (message prefixed by `who`) for sizes outside 1..16384,
/// supersampling outside 1..8 or a margin outside [0, 0.5).
void check_image_options(const char* who, int width, int height, int supersample, double margin);

/// A triangle ready for scan conversion: barycentrics and depth as affine functions of (x, y).
struct Tri {
  double la[3], lb[3], lc[3];  ///< lambda_i(x, y) = la[i] x + lb[i] y + lc[i]
  double za, zb, zc;           ///< depth(x, y) = za x + zb y + zc
  double height[3];            ///< distance from vertex i to the opposite edge
  double minx, maxx, miny, maxy;
  int face;                    ///< row of F
  int v[3];                    ///< vertex indices

  void lambdas(double x, double y, double out[3]) const {
    for (int i = 0; i < 3; ++i) out[i] = la[i] * x + lb[i] * y + lc[i];
  }
};

/// Fills `t` from three screen points (x, y, depth); false when any is non-finite or the
/// projected area is (numerically) zero.
bool setup_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, Tri& t);

struct Segment {
  Eigen::Vector2d p, q;
};

/// The sample rows [y0, y1) of a w-sample-wide grid.
struct Band {
  int w = 0, y0 = 0, y1 = 0;
  std::vector<float> depth;      ///< smaller is nearer; empty without depth test
  std::vector<std::int32_t> id;  ///< index of the triangle drawn at the sample, -1 for none
  std::vector<float> color;      ///< 3 floats per sample, 0..255; empty unless asked for

  std::size_t index(int x, int y) const { return std::size_t(y - y0) * std::size_t(w) + std::size_t(x); }
};

/// Items (triangles, segments) sorted into the bands their y-range touches, in index order.
class Bins {
 public:
  /// `yrange(k)` gives item k's [ymin, ymax] in samples (reach included); non-finite: no band.
  Bins(int h, int band_rows, std::size_t count, const std::function<std::pair<double, double>(std::size_t)>& yrange);
  int bands() const { return static_cast<int>(offset_.size()) - 1; }
  int band_rows() const { return band_rows_; }
  std::span<const std::int32_t> band(int b) const {
    return {items_.data() + offset_[std::size_t(b)], items_.data() + offset_[std::size_t(b) + 1]};
  }

 private:
  int band_rows_;
  std::vector<std::size_t> offset_;
  std::vector<std::int32_t> items_;
};

/// Rasterises tris[k] for every k in `bins.band(b)` into band `b` of a w x h sample grid and hands
/// the band to `finish`, for all bands in parallel. With `depth_test` the nearer triangle wins a
/// sample (the earlier one on ties), otherwise the later one. `with_color` sizes band.color
/// (contents unspecified) for `finish` to fill and use.
void render_bands(int w, int h, const Bins& bins, const std::vector<Tri>& tris, bool depth_test, bool with_color,
                  const std::function<void(Band&, int band_index)>& finish);

/// Blends an anti-aliased line of half-width `half_width` (samples) onto `band.color`.
void draw_segment(Band& band, const Segment& seg, double half_width, const float rgb[3]);

/// Box-filters the band's colour samples (ss x ss per pixel) into the matching rows of `out`
/// (band rows must be a multiple of ss).
void downsample(const Band& band, int ss, Image& out);

/// Uniform scale and centre mapping the box [xmin, xmax] x [ymin, ymax] (y up) into a w x h
/// sample grid with `margin` of each side left free: screen = (w/2 + scale (x - cx), h/2 - scale (y - cy)).
struct Fit {
  double scale = 1.0, cx = 0.0, cy = 0.0;
};
Fit fit_box(double xmin, double xmax, double ymin, double ymax, int w, int h, double margin);

/// Sample rows per band for supersampling ss (a multiple of ss).
inline int band_rows_for(int ss) { return 16 * ss; }

inline float channel(std::uint8_t c) { return static_cast<float>(c); }

}  // namespace dd_opt::render::detail
