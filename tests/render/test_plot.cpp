// Line plots: where series, references and text land, and the errors.
#include <doctest/doctest.h>

#include "dd_opt/render/plot.hpp"

#include <cmath>
#include <limits>

using namespace dd_opt::render;

namespace {
int count(const Image& im, Rgb c, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = im.width() - 1;
  if (y1 < 0) y1 = im.height() - 1;
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) n += im.get(x, y) == c ? 1 : 0;
  return n;
}
}  // namespace

TEST_CASE("a rising series runs from the lower left to the upper right of the plot area") {
  const Rgb red{200, 0, 0};
  PlotSeries s{"rising", {0, 1, 2, 3}, {1, 10, 100, 1000}, red};
  PlotOptions o;
  o.log_y = true;
  const Image im = plot_lines({s}, o);
  CHECK(im.width() == o.width);
  const int w = im.width(), h = im.height();
  const int lower_left = count(im, red, 0, h / 2, w / 2, h - 1);
  const int upper_right = count(im, red, w / 2, 0, w - 1, h / 2);
  CHECK(lower_left > 50);
  CHECK(upper_right > 50);
  CHECK(count(im, red, 0, 0, w / 3, h / 3) == 0);  // nothing in the upper left
}

TEST_CASE("a reference line spans the plot at its height; log axes skip non-positive points") {
  const Rgb blue{0, 0, 200}, grey{120, 120, 120};
  PlotSeries s{"g", {0, 1, 2, 3, 4}, {1e-2, 0.0, 1e-4, -1.0, 1e-6}, blue, true};
  PlotOptions o;
  o.log_y = true;
  o.references.push_back({1e-5, "", grey});
  const Image im = plot_lines({s}, o);
  CHECK(count(im, grey) > 100);
  CHECK(count(im, blue) > 0);
}

TEST_CASE("text is drawn with the built-in font, and its width is predicted") {
  Image im(200, 40, {255, 255, 255});
  const Rgb ink{0, 0, 0};
  const int w = draw_text(im, 2, 2, "dot 1e-5 (pn)", ink, 2);
  CHECK(w == text_width("dot 1e-5 (pn)", 2) + 2);  // advance includes the last glyph's gap
  CHECK(count(im, ink) > 100);
  Image blank(20, 20, {255, 255, 255});
  draw_text(blank, 0, 0, " ", ink);
  CHECK(count(blank, ink) == 0);
  draw_text(blank, 0, 0, "~", ink);  // unknown characters are a box, not nothing
  CHECK(count(blank, ink) > 10);
}

TEST_CASE("plot_lines rejects impossible input with a reason") {
  PlotOptions o;
  CHECK_THROWS_WITH_AS(plot_lines({PlotSeries{"a", {0, 1}, {1}}}, o), doctest::Contains("\"a\" has 2 x values"),
                       std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(plot_lines({PlotSeries{"a", {nan}, {nan}}}, o), doctest::Contains("no plottable point"),
                       std::invalid_argument);
  o.width = 100;
  CHECK_THROWS_WITH_AS(plot_lines({PlotSeries{"a", {0, 1}, {0, 1}}}, o), doctest::Contains("200 x 150"),
                       std::invalid_argument);
}
