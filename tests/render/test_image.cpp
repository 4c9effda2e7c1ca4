#include "shapes.hpp"

#include <dd_opt/render/image.hpp>

#include <doctest/doctest.h>

#include <fstream>
#include <string>

using namespace dd_opt::render;

TEST_CASE("Image: set, get, fill and bounds") {
  Image img(4, 3, {1, 2, 3});
  CHECK(img.width() == 4);
  CHECK(img.height() == 3);
  CHECK_FALSE(img.empty());
  CHECK(img.get(3, 2) == Rgb{1, 2, 3});
  img.set(2, 1, {200, 100, 50});
  CHECK(img.get(2, 1) == Rgb{200, 100, 50});
  CHECK(img.data()[3 * (1 * 4 + 2) + 1] == 100);  // row-major, interleaved
  CHECK_THROWS_AS(img.get(4, 0), std::out_of_range);
  CHECK_THROWS_AS(img.set(0, -1, {}), std::out_of_range);
  img.fill({9, 9, 9});
  CHECK(render_test::count_pixels(img, {9, 9, 9}) == 12);
  CHECK_THROWS_AS(Image(-1, 2), std::invalid_argument);
  CHECK(Image().empty());
}

TEST_CASE("write_png: round trip through libpng") {
  Image img(37, 23);
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      img.set(x, y, {static_cast<std::uint8_t>(7 * x), static_cast<std::uint8_t>(11 * y),
                     static_cast<std::uint8_t>((x * y) % 256)});
  const auto path = render_test::sample_dir() / "roundtrip.png";
  std::filesystem::remove(path);
  write_png(path, img);
  CHECK(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const Image back = render_test::read_png(path);
  REQUIRE(back.width() == img.width());
  REQUIRE(back.height() == img.height());
  CHECK(back == img);

  // Overwriting an existing file works (rename replaces it).
  img.set(0, 0, {255, 0, 255});
  write_png(path, img);
  CHECK(render_test::read_png(path).get(0, 0) == Rgb{255, 0, 255});
}

TEST_CASE("write_png: failures name the path") {
  const auto bad = render_test::sample_dir() / "no_such_dir" / "x.png";
  try {
    write_png(bad, Image(2, 2));
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(bad.string()) != std::string::npos);
  }
  const auto empty = render_test::sample_dir() / "empty.png";
  try {
    write_png(empty, Image());
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(empty.string()) != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(empty));
}

TEST_CASE("side_by_side: a left, b right, the shorter one centred") {
  const Image a(3, 4, {255, 0, 0});
  const Image b(2, 2, {0, 0, 255});
  const Image c = side_by_side(a, b, 1, {0, 255, 0});
  CHECK(c.width() == 6);
  CHECK(c.height() == 4);
  CHECK(c.get(0, 0) == Rgb{255, 0, 0});
  CHECK(c.get(2, 3) == Rgb{255, 0, 0});
  CHECK(c.get(3, 1) == Rgb{0, 255, 0});  // gap
  CHECK(c.get(4, 0) == Rgb{0, 255, 0});  // above b
  CHECK(c.get(4, 1) == Rgb{0, 0, 255});
  CHECK(c.get(5, 2) == Rgb{0, 0, 255});
  CHECK(c.get(5, 3) == Rgb{0, 255, 0});  // below b
  CHECK(side_by_side(a, a) == side_by_side(a, a, 0));
  CHECK(side_by_side(a, a).width() == 6);
}
