#include "shapes.hpp"

#include <dd_opt/render/colors.hpp>
#include <dd_opt/render/planar.hpp>

#include <doctest/doctest.h>

#include <limits>
#include <set>
#include <tuple>

using namespace dd_opt::render;
using render_test::channel_distance;
using render_test::count_pixels;

namespace {

// The unit square as two triangles: 0 lower-left, 1 upper-right.
void unit_square(Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  V.resize(4, 2);
  V << 0, 0, 1, 0, 1, 1, 0, 1;
  F.resize(2, 3);
  F << 0, 1, 3, 1, 2, 3;
}

// Pixel of the point (x, y) of the unit square in the default 800x600 framing (scale 540, y up).
std::pair<int, int> pixel(double x, double y) {
  return {static_cast<int>(400 + 540 * (x - 0.5)), static_cast<int>(300 - 540 * (y - 0.5))};
}

}  // namespace

TEST_CASE("render_planar_mesh: face colours at the centroids, edges, background") {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unit_square(V, F);
  Planar2DOptions o;
  o.face_colors = {{255, 0, 0}, {0, 0, 255}};
  const Image img = render_planar_mesh(V, F, o);
  REQUIRE(img.width() == 800);
  REQUIRE(img.height() == 600);
  const auto [x0, y0] = pixel(1.0 / 3, 1.0 / 3);
  const auto [x1, y1] = pixel(2.0 / 3, 2.0 / 3);
  CHECK(img.get(x0, y0) == Rgb{255, 0, 0});
  CHECK(img.get(x1, y1) == Rgb{0, 0, 255});
  CHECK(img.get(0, 0) == o.background);
  CHECK(img.get(799, 599) == o.background);
  CHECK(img.get(120, 300) == o.background);
  // The shared diagonal passes through the centre; the boundary edges frame the square.
  CHECK(channel_distance(img.get(400, 300), o.edge_color) < 60);
  // (an edge on a pixel boundary darkens the pixels on both sides by about half)
  const int fill_to_edge = channel_distance(o.fill, o.edge_color);
  CHECK(channel_distance(img.get(130, 300), o.edge_color) < fill_to_edge - 40);
  CHECK(channel_distance(img.get(129, 300), o.edge_color) < channel_distance(o.background, o.edge_color) - 40);
  CHECK(channel_distance(img.get(400, 30), o.edge_color) < channel_distance(Rgb{0, 0, 255}, o.edge_color) - 40);
  // Red fills the lower-left half, blue the upper-right.
  const int red = count_pixels(img, {255, 0, 0}), blue = count_pixels(img, {0, 0, 255});
  CHECK(red > 540 * 540 / 2 * 95 / 100);
  CHECK(blue > 540 * 540 / 2 * 95 / 100);

  o.draw_edges = false;
  const Image bare = render_planar_mesh(V, F, o);
  CHECK(channel_distance(bare.get(400, 300), o.edge_color) > 60);
  CHECK(bare.get(131, 300) == Rgb{255, 0, 0});

  o.face_colors.clear();
  const Image uniform = render_planar_mesh(V, F, o);
  CHECK(uniform.get(x0, y0) == o.fill);
  CHECK(uniform.get(x1, y1) == o.fill);
}

TEST_CASE("render_planar_mesh: frame box, flipped triangles") {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unit_square(V, F);
  Planar2DOptions o;
  o.frame_box = Eigen::AlignedBox2d(Eigen::Vector2d(-1, -1), Eigen::Vector2d(2, 2));
  const Image framed = render_planar_mesh(V, F, o);
  CHECK(framed.get(400, 300) != o.background);  // the square's centre is still the box's centre
  CHECK(framed.get(400 + 100, 300) == o.background);  // a third of the size: 180 pixels wide
  CHECK(framed.get(400 + 80, 300) != o.background);

  // Fold vertex 2 across the diagonal: triangle 1 becomes clockwise (flipped).
  Eigen::MatrixXd folded = V;
  folded.row(2) << 0.3, 0.3;
  const auto colors = flipped_face_colors(folded, F, {200, 200, 200}, {220, 40, 40});
  REQUIRE(colors.size() == 2);
  CHECK(colors[0] == Rgb{200, 200, 200});
  CHECK(colors[1] == Rgb{220, 40, 40});
  o = {};
  o.face_colors = colors;
  o.draw_edges = false;
  const Image img = render_planar_mesh(folded, F, o);
  // The flipped triangle (1, 2, 3) is drawn after triangle 0 and covers it where they overlap.
  const Eigen::Vector2d c = (folded.row(1) + folded.row(2) + folded.row(3)).transpose() / 3.0;
  const double s = 540.0;  // the bbox of the folded mesh is still the unit square
  CHECK(img.get(int(400 + s * (c.x() - 0.5)), int(300 - s * (c.y() - 0.5))) == Rgb{220, 40, 40});
  CHECK(img.get(int(400 + s * (0.1 - 0.5)), int(300 - s * (0.1 - 0.5))) == Rgb{200, 200, 200});
}

TEST_CASE("render_planar_mesh: degenerate and NaN input does not crash") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd V(5, 2);
  V << 0, 0, 1, 0, 2, 0, nan, 1, 0, 1;
  Eigen::MatrixXi F(5, 3);
  F << 0, 1, 2,  // collinear: no fill, edges drawn
      0, 1, 3,   // NaN vertex: skipped
      0, 1, 7,   // out of range: skipped
      0, 0, 0,   // a point
      0, 1, 4;   // a real triangle
  Image img;
  CHECK_NOTHROW(img = render_planar_mesh(V, F));
  CHECK(img.width() == 800);
  CHECK(count_pixels(img, Planar2DOptions{}.fill) > 1000);
  CHECK_NOTHROW(render_planar_mesh(Eigen::MatrixXd::Constant(3, 2, nan), F.topRows(1)));
  CHECK(count_pixels(render_planar_mesh(Eigen::MatrixXd(0, 2), Eigen::MatrixXi(0, 3)), {255, 255, 255}) == 800 * 600);
  CHECK_NOTHROW(render_planar_mesh(Eigen::MatrixXd::Zero(3, 2), F.topRows(1)));
  Planar2DOptions o;
  o.face_colors.assign(2, Rgb{1, 2, 3});
  CHECK_THROWS_AS(render_planar_mesh(V, F, o), std::invalid_argument);
  CHECK_THROWS_AS(render_planar_mesh(V.leftCols(1), F), std::invalid_argument);
  // Extra columns (e.g. z = 0) are ignored.
  Eigen::MatrixXd V3(5, 3);
  V3 << V, Eigen::VectorXd::Zero(5);
  CHECK(render_planar_mesh(V3, F) == img);
}

TEST_CASE("colors: categorical colours are distinct") {
  std::set<std::tuple<int, int, int>> seen;
  for (int k = 0; k < 32; ++k) {
    const Rgb c = categorical_color(k);
    seen.insert({c.r, c.g, c.b});
    if (k > 0) CHECK(channel_distance(c, categorical_color(k - 1)) > 30);
  }
  CHECK(seen.size() == 32);
  Eigen::VectorXi labels(3);
  labels << 0, 2, -1;
  const auto lc = label_colors(labels);
  REQUIRE(lc.size() == 3);
  CHECK(lc[1] == categorical_color(2));
  CHECK(lc[2] == categorical_color(-1));
}
