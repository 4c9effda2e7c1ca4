#include "shapes.hpp"

#include <dd_opt/render/surface.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

using namespace dd_opt::render;
using render_test::channel_distance;
using render_test::count_pixels;

namespace {

Rgb scaled(Rgb c, double intensity) {
  auto ch = [intensity](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(std::min(255.0, v * intensity))); };
  return {ch(c.r), ch(c.g), ch(c.b)};
}

// Mean x of the pixels that differ from the background.
double coverage_centroid_x(const Image& img, Rgb bg, int* count = nullptr) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (img.get(x, y) != bg) sum += x, ++n;
  if (count) *count = n;
  return n ? sum / n : -1.0;
}

int pixels_near(const Image& img, Rgb c, int tol) {
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) n += channel_distance(img.get(x, y), c) <= tol;
  return n;
}

RenderOptions straight_on() {
  RenderOptions o;
  o.view_dir = Eigen::Vector3d(0, 0, -1);
  return o;
}

}  // namespace

TEST_CASE("render_surface: cube in the default 3/4 view") {
  const auto cube = render_test::cube();
  const RenderOptions o;
  const Image img = render_surface(cube.V, cube.F, o);
  REQUIRE(img.width() == 800);
  REQUIRE(img.height() == 600);

  // Background in the corners, object in the centre and around it.
  for (auto [x, y] : {std::pair{0, 0}, {799, 0}, {0, 599}, {799, 599}, {5, 300}, {795, 300}})
    CHECK(img.get(x, y) == o.background);
  for (int dy = -60; dy <= 60; dy += 30)
    for (int dx = -60; dx <= 60; dx += 30) CHECK(img.get(400 + dx, 300 + dy) != o.background);
  int covered = 0;
  coverage_centroid_x(img, o.background, &covered);
  CHECK(covered > 800 * 600 / 5);
  CHECK(covered < 800 * 600 * 9 / 10);

  // Three faces are visible (+x, +y, +z), each uniformly lit by |n . view|.
  const double az = 30 * std::numbers::pi / 180, el = 20 * std::numbers::pi / 180;
  const Rgb front = scaled(o.base_color, 0.25 + 0.75 * std::cos(el) * std::cos(az));
  const Rgb side = scaled(o.base_color, 0.25 + 0.75 * std::cos(el) * std::sin(az));
  const Rgb top = scaled(o.base_color, 0.25 + 0.75 * std::sin(el));
  const int nf = pixels_near(img, front, 1), ns = pixels_near(img, side, 1), nt = pixels_near(img, top, 1);
  MESSAGE("front ", nf, " side ", ns, " top ", nt, " of ", covered);
  CHECK(nf > covered / 10);
  CHECK(ns > covered / 10);
  CHECK(nt > covered / 10);
  CHECK(nf + ns + nt > covered * 9 / 10);  // the rest: anti-aliased edges
  CHECK(channel_distance(front, side) > 20);
  CHECK(channel_distance(side, top) > 10);
}

TEST_CASE("render_surface: straight-on framing, edge-on faces skipped, per-face colours") {
  const auto cube = render_test::cube();
  RenderOptions o = straight_on();
  const Image img = render_surface(cube.V, cube.F, o);
  // The front face is a 540-pixel square (90% of the height) centred in the image, lit fully.
  CHECK(img.get(400, 300) == o.base_color);
  CHECK(img.get(132, 32) == o.base_color);
  CHECK(img.get(667, 567) == o.base_color);
  CHECK(img.get(127, 300) == o.background);
  CHECK(img.get(673, 300) == o.background);
  CHECK(img.get(400, 27) == o.background);
  CHECK(img.get(400, 573) == o.background);
  CHECK(count_pixels(img, o.base_color) + count_pixels(img, o.background) >= 800 * 600 - 4 * 542);

  o.face_colors.assign(12, Rgb{0, 0, 255});
  o.face_colors[10] = o.face_colors[11] = Rgb{255, 0, 0};  // +z
  const Image colored = render_surface(cube.V, cube.F, o);
  CHECK(colored.get(400, 300) == Rgb{255, 0, 0});
  CHECK(colored.get(200, 500) == Rgb{255, 0, 0});
  CHECK(count_pixels(colored, Rgb{0, 0, 255}) == 0);  // the blue faces are hidden or edge-on
}

TEST_CASE("render_surface: two-sided lighting and depth order") {
  const auto cube = render_test::cube();
  Eigen::MatrixXi inward = cube.F;
  inward.col(1).swap(inward.col(2));
  CHECK(render_surface(cube.V, cube.F) == render_surface(cube.V, inward));

  // A single triangle looked at from behind is lit like from the front.
  Eigen::MatrixXd V(3, 3);
  V << -1, -1, 0, 1, -1, 0, 0, 1, 0;
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 2;
  RenderOptions front = straight_on(), back = straight_on();
  back.view_dir = Eigen::Vector3d(0, 0, 1);
  CHECK(render_surface(V, F, front).get(400, 320) == front.base_color);
  CHECK(render_surface(V, F, back).get(400, 320) == back.base_color);

  // Two squares, the red one nearer the camera: red wins whatever the order of the faces.
  Eigen::MatrixXd Q(8, 3);
  Q << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0,  // far, z = 0
      -0.5, -0.5, 0.5, 0.5, -0.5, 0.5, 0.5, 0.5, 0.5, -0.5, 0.5, 0.5;  // near, z = 0.5
  Eigen::MatrixXi far_first(4, 3), near_first(4, 3);
  far_first << 0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7;
  near_first << 4, 5, 6, 4, 6, 7, 0, 1, 2, 0, 2, 3;
  RenderOptions o = straight_on();
  o.face_colors = {{0, 0, 255}, {0, 0, 255}, {255, 0, 0}, {255, 0, 0}};
  const Image a = render_surface(Q, far_first, o);
  o.face_colors = {{255, 0, 0}, {255, 0, 0}, {0, 0, 255}, {0, 0, 255}};
  const Image b = render_surface(Q, near_first, o);
  CHECK(a.get(400, 300) == Rgb{255, 0, 0});
  CHECK(b.get(400, 300) == Rgb{255, 0, 0});
  CHECK(a.get(150, 300) == Rgb{0, 0, 255});
  CHECK(a == b);
}

TEST_CASE("render_surface: Gouraud shading is brightest where the normal faces the camera") {
  const auto s = render_test::sphere(48, 24);
  RenderOptions o = straight_on();
  o.shading = Shading::gouraud;
  const Image smooth = render_surface(s.V, s.F, o);
  const Rgb centre = smooth.get(400, 300);
  CHECK(channel_distance(centre, o.base_color) <= 3);
  // Near the rim (radius 270 px) the normal is almost perpendicular to the view.
  const Rgb rim = smooth.get(400 + 262, 300);
  CHECK(rim != o.background);
  CHECK(int(rim.b) < int(centre.b) - 60);
  // Intensity decreases monotonically from the centre outwards along a row.
  int prev = 256, rises = 0;
  for (int x = 400; x < 660; x += 4) {
    const int v = smooth.get(x, 300).b;
    rises += v > prev + 1;
    prev = v;
  }
  CHECK(rises == 0);
  o.shading = Shading::flat;
  CHECK(render_surface(s.V, s.F, o) != smooth);
}

TEST_CASE("render_surface: wireframe overlay") {
  const auto cube = render_test::cube();
  RenderOptions o;
  const int plain = pixels_near(render_surface(cube.V, cube.F, o), o.wire_color, 30);
  o.wireframe = true;
  const Image wired = render_surface(cube.V, cube.F, o);
  const int lines = pixels_near(wired, o.wire_color, 30);
  CHECK(plain == 0);
  CHECK(lines > 1000);  // 9 visible edges (+ the 3 visible diagonals), several hundred pixels each
  CHECK(lines < 20000);
}

TEST_CASE("render_surface: a fixed frame box keeps the camera still") {
  const auto cube = render_test::cube();
  Eigen::MatrixXd moved = cube.V;
  moved.col(0).array() += 0.5;
  RenderOptions o;
  const double c0 = coverage_centroid_x(render_surface(cube.V, cube.F, o), o.background);
  const double c1 = coverage_centroid_x(render_surface(moved, cube.F, o), o.background);
  CHECK(std::abs(c0 - c1) < 2.0);  // refitted: the same picture
  o.frame_box = padded(bounding_box_3d(cube.V), 0.25);
  int n0 = 0, n1 = 0;
  const double f0 = coverage_centroid_x(render_surface(cube.V, cube.F, o), o.background, &n0);
  const double f1 = coverage_centroid_x(render_surface(moved, cube.F, o), o.background, &n1);
  CHECK(f1 - f0 > 40.0);  // the camera stayed, the cube moved right
  CHECK(std::abs(n0 - n1) < n0 / 50);
}

TEST_CASE("render_surface: degenerate, NaN and out-of-range input is skipped") {
  const auto cube = render_test::cube();
  const Image reference = render_surface(cube.V, cube.F);

  Eigen::MatrixXd V(11, 3);
  V.topRows(8) = cube.V;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  V.row(8) << 0, -1, -1;  // on the edge 0-1
  V.row(9) << nan, 0, 0;
  V.row(10) << 0, inf, 0;
  Eigen::MatrixXi F(19, 3);
  F.topRows(12) = cube.F;
  F.bottomRows(7) << 0, 1, 8,  // collinear
      2, 2, 5,                 // repeated vertex
      0, 9, 5,                 // NaN
      10, 1, 2,                // infinite
      0, 1, 11,                // index past the end
      -1, 1, 2,                // negative index
      9, 9, 9;
  CHECK(render_surface(V, F) == reference);
  RenderOptions o;
  o.wireframe = true;
  o.shading = Shading::gouraud;
  CHECK(render_surface(V, F, o) == render_surface(cube.V, cube.F, o));

  const RenderOptions plain;
  Eigen::MatrixXd all_nan = Eigen::MatrixXd::Constant(4, 3, nan);
  const Image blank = render_surface(all_nan, render_test::tetrahedron().F);
  CHECK(count_pixels(blank, plain.background) == 800 * 600);
  const Image empty = render_surface(Eigen::MatrixXd(0, 3), Eigen::MatrixXi(0, 3));
  CHECK(count_pixels(empty, plain.background) == 800 * 600);
  // A single point, everything collapsed.
  const Image point = render_surface(Eigen::MatrixXd::Zero(4, 3), render_test::tetrahedron().F);
  CHECK(count_pixels(point, plain.background) == 800 * 600);
  // Huge but finite coordinates.
  Eigen::MatrixXd huge = cube.V * 1e300;
  CHECK_NOTHROW(render_surface(huge, cube.F));
}

TEST_CASE("render_surface: invalid arguments throw") {
  const auto cube = render_test::cube();
  RenderOptions o;
  CHECK_THROWS_AS(render_surface(cube.V.leftCols(2), cube.F), std::invalid_argument);
  CHECK_THROWS_AS(render_surface(cube.V, cube.F.leftCols(2)), std::invalid_argument);
  o.face_colors.assign(3, Rgb{1, 2, 3});
  CHECK_THROWS_AS(render_surface(cube.V, cube.F, o), std::invalid_argument);
  o = {};
  o.width = 0;
  CHECK_THROWS_AS(render_surface(cube.V, cube.F, o), std::invalid_argument);
  o = {};
  o.supersample = 0;
  CHECK_THROWS_AS(render_surface(cube.V, cube.F, o), std::invalid_argument);
  o = {};
  o.view_dir = Eigen::Vector3d::Zero();
  CHECK_THROWS_AS(render_surface(cube.V, cube.F, o), std::invalid_argument);
  o = {};
  o.view_dir = Eigen::Vector3d(0, -1, 0);  // parallel to up: falls back to another up vector
  CHECK(render_surface(cube.V, cube.F, o).get(400, 300) == o.base_color);
  o = {};
  o.supersample = 1;
  CHECK(render_surface(cube.V, cube.F, o).width() == 800);
}

TEST_CASE("render_checkerboard_surface: both colours, the requested number of squares") {
  auto plane = render_test::grid(10, 10);
  Eigen::MatrixXd V(plane.V.rows(), 3);
  V << plane.V, Eigen::VectorXd::Zero(plane.V.rows());
  const RenderOptions o = straight_on();
  const Checkerboard checker;
  const Image img = render_checkerboard_surface(V, plane.F, plane.V, o, checker);
  const int na = count_pixels(img, checker.color_a), nb = count_pixels(img, checker.color_b);
  CHECK(na > 540 * 540 * 4 / 10);
  CHECK(nb > 540 * 540 * 4 / 10);
  // Along a row: 20 runs of alternating colours.
  int runs = 0, last = -1;
  for (int x = 0; x < 800; ++x) {
    const Rgb c = img.get(x, 313);
    const int cls = c == checker.color_a ? 0 : (c == checker.color_b ? 1 : -1);
    if (cls >= 0 && cls != last) ++runs, last = cls;
  }
  CHECK(runs == 20);

  Checkerboard coarse;
  coarse.squares = 4;
  const Image img4 = render_checkerboard_surface(V, plane.F, plane.V, o, coarse);
  CHECK(img4.get(400 - 67, 300 - 67) != img4.get(400 + 67, 300 - 67));
  CHECK(img4.get(400 - 67, 300 - 67) == img4.get(400 + 67, 300 + 67));

  Eigen::MatrixXd bad_uv = plane.V.topRows(3);
  CHECK_THROWS_AS(render_checkerboard_surface(V, plane.F, bad_uv), std::invalid_argument);
  Eigen::MatrixXd nan_uv = plane.V;
  nan_uv(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_NOTHROW(render_checkerboard_surface(V, plane.F, nan_uv, o));
}

// Optimised, uninstrumented builds only are held to a time limit.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RENDER_TEST_INSTRUMENTED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define RENDER_TEST_INSTRUMENTED 1
#endif
#endif

TEST_CASE("render_surface: 20K triangles at 800x600 is fast") {
  const auto t = render_test::torus(100, 100);
  REQUIRE(t.F.rows() == 20000);
  RenderOptions o;
  o.shading = Shading::gouraud;
#if defined(NDEBUG) && !defined(RENDER_TEST_INSTRUMENTED)
  constexpr bool timed = true;
#else
  constexpr bool timed = false;
#endif
  double best = 1e30;
  for (int k = 0; k < (timed ? 3 : 1); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const Image img = render_surface(t.V, t.F, o);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    CHECK(count_pixels(img, o.background) < 800 * 600 * 9 / 10);
  }
  MESSAGE("render_surface, 20K triangles, 800x600: ", best * 1e3, " ms");
  // Typically a few tens of ms; the bound is loose so that a busy machine does not fail it.
  if (timed) CHECK(best < 2.0);
}
