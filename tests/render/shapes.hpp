#pragma once
// Procedural test meshes and small image helpers for the render tests.

#include <dd_opt/render/image.hpp>

#include <Eigen/Core>

#include <png.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>

namespace render_test {

struct Mesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  Eigen::MatrixXd UV;  // per-vertex, when the shape has a natural parametrisation
};

/// Axis-aligned cube [-1, 1]^3, 12 outward-oriented triangles; faces 2k, 2k+1 share a side:
/// k = 0: -x, 1: +x, 2: -y, 3: +y, 4: -z, 5: +z.
inline Mesh cube() {
  Mesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << ((i & 1) ? 1 : -1), ((i & 2) ? 1 : -1), ((i & 4) ? 1 : -1);
  m.F.resize(12, 3);
  m.F << 0, 4, 6, 0, 6, 2,  // -x
      1, 3, 7, 1, 7, 5,     // +x
      0, 1, 5, 0, 5, 4,     // -y
      2, 6, 7, 2, 7, 3,     // +y
      0, 2, 3, 0, 3, 1,     // -z
      4, 5, 7, 4, 7, 6;     // +z
  return m;
}

inline Mesh tetrahedron() {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2;
  return m;
}

/// Torus (major radius 1, minor r) with nu x nv quads, 2 nu nv triangles. The seams carry
/// duplicated vertices so that UV in [0, 1]^2 is continuous on every triangle.
inline Mesh torus(int nu, int nv, double r = 0.4) {
  Mesh m;
  const int cols = nv + 1;
  m.V.resize((nu + 1) * cols, 3);
  m.UV.resize((nu + 1) * cols, 2);
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double a = 2 * std::numbers::pi * i / nu, b = 2 * std::numbers::pi * j / nv;
      m.V.row(i * cols + j) << (1 + r * std::cos(b)) * std::cos(a), r * std::sin(b), (1 + r * std::cos(b)) * std::sin(a);
      m.UV.row(i * cols + j) << double(i) / nu, double(j) / nv;
    }
  m.F.resize(2 * nu * nv, 3);
  int f = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int p = i * cols + j, q = p + cols, s = q + 1, t = p + 1;
      m.F.row(f++) << p, t, s;
      m.F.row(f++) << p, s, q;
    }
  return m;
}

/// Unit sphere as a latitude-longitude grid with a seam (so UV = (longitude, latitude) / pi is continuous).
inline Mesh sphere(int nlon, int nlat) {
  Mesh m;
  const int cols = nlon + 1, rows = nlat + 1;
  m.V.resize(cols * rows, 3);
  m.UV.resize(cols * rows, 2);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const double th = std::numbers::pi * i / nlat, ph = 2 * std::numbers::pi * j / nlon;
      m.V.row(i * cols + j) << std::sin(th) * std::sin(ph), std::cos(th), std::sin(th) * std::cos(ph);
      m.UV.row(i * cols + j) << 2.0 * j / nlon, 1.0 - double(i) / nlat;
    }
  m.F.resize(2 * nlon * nlat, 3);
  int f = 0;
  for (int i = 0; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      const int a = i * cols + j, b = a + 1, c = a + cols, d = c + 1;
      m.F.row(f++) << a, c, d;
      m.F.row(f++) << a, d, b;
    }
  return m;
}

/// Planar grid of (nx x ny) squares over [0, w] x [0, h], each split into 2 CCW triangles.
inline Mesh grid(int nx, int ny, double w = 1.0, double h = 1.0) {
  Mesh m;
  m.V.resize((nx + 1) * (ny + 1), 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.V.row(j * (nx + 1) + i) << w * i / nx, h * j / ny;
  m.F.resize(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  return m;
}

/// Where the tests leave their pictures (so a person can look at them).
inline std::filesystem::path sample_dir() {
  const char* env = std::getenv("DD_OPT_RENDER_SAMPLES");
  std::filesystem::path dir = env && *env ? std::filesystem::path(env)
                                          : std::filesystem::temp_directory_path() / "dd_opt_render";
  std::filesystem::create_directories(dir);
  return dir;
}

/// Reads an 8-bit RGB PNG through libpng's simplified API.
inline dd_opt::render::Image read_png(const std::filesystem::path& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.string().c_str()))
    throw std::runtime_error("read_png " + path.string() + ": " + png.message);
  png.format = PNG_FORMAT_RGB;
  dd_opt::render::Image img(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, img.data(), 0, nullptr)) {
    std::string why = png.message;
    png_image_free(&png);
    throw std::runtime_error("read_png " + path.string() + ": " + why);
  }
  return img;
}

inline int count_pixels(const dd_opt::render::Image& img, dd_opt::render::Rgb c) {
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) n += img.get(x, y) == c;
  return n;
}

inline int channel_distance(dd_opt::render::Rgb a, dd_opt::render::Rgb b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

}  // namespace render_test
