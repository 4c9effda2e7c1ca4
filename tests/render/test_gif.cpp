#include "shapes.hpp"

#include <dd_opt/render/gif.hpp>

#include <doctest/doctest.h>

#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <vector>

using namespace dd_opt::render;

namespace {

std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A small GIF reader written from the format description, enough for what GifWriter produces
// (global or local palette, full-size frames, no interlacing).
struct Decoded {
  int width = 0, height = 0;
  std::vector<Image> frames;
  std::vector<int> delays;
};

Decoded decode_gif(const std::vector<std::uint8_t>& d) {
  std::size_t pos = 0;
  auto need = [&](std::size_t n) {
    if (pos + n > d.size()) throw std::runtime_error("truncated GIF");
  };
  auto u8 = [&]() { need(1); return int(d[pos++]); };
  auto u16 = [&]() { const int lo = u8(); return lo | (u8() << 8); };
  need(6);
  if (std::string(d.begin(), d.begin() + 6) != "GIF89a") throw std::runtime_error("not GIF89a");
  pos = 6;
  Decoded out;
  out.width = u16();
  out.height = u16();
  const int packed = u8();
  u8();
  u8();
  std::vector<Rgb> global;
  auto read_table = [&](int bits) {
    std::vector<Rgb> t(std::size_t(1) << bits);
    for (auto& c : t) c.r = std::uint8_t(u8()), c.g = std::uint8_t(u8()), c.b = std::uint8_t(u8());
    return t;
  };
  if (packed & 0x80) global = read_table((packed & 7) + 1);
  auto sub_blocks = [&]() {
    std::vector<std::uint8_t> data;
    for (int n = u8(); n != 0; n = u8()) {
      need(std::size_t(n));
      data.insert(data.end(), d.begin() + std::ptrdiff_t(pos), d.begin() + std::ptrdiff_t(pos + n));
      pos += std::size_t(n);
    }
    return data;
  };
  int delay = 0;
  for (;;) {
    const int tag = u8();
    if (tag == 0x3B) break;
    if (tag == 0x21) {
      const int label = u8();
      const auto body = sub_blocks();
      if (label == 0xF9 && body.size() >= 3) delay = body[1] | (body[2] << 8);
      continue;
    }
    if (tag != 0x2C) throw std::runtime_error("unexpected block");
    const int left = u16(), top = u16(), w = u16(), h = u16(), ipacked = u8();
    if (left != 0 || top != 0 || w != out.width || h != out.height || (ipacked & 0x40))
      throw std::runtime_error("unsupported frame layout");
    const std::vector<Rgb> palette = (ipacked & 0x80) ? read_table((ipacked & 7) + 1) : global;
    const int min_code = u8();
    const auto data = sub_blocks();

    // LZW: codes of `width` bits, least significant bit first.
    const int clear = 1 << min_code, end = clear + 1;
    std::vector<std::vector<std::uint8_t>> dict;
    auto reset = [&]() {
      dict.assign(std::size_t(end) + 1, {});
      for (int i = 0; i < clear; ++i) dict[std::size_t(i)] = {std::uint8_t(i)};
    };
    reset();
    int width = min_code + 1, prev = -1;
    std::size_t bitpos = 0;
    std::vector<std::uint8_t> indices;
    for (;;) {
      if (bitpos + std::size_t(width) > 8 * data.size()) throw std::runtime_error("LZW data ran out");
      int code = 0;
      for (int b = 0; b < width; ++b, ++bitpos) code |= ((data[bitpos / 8] >> (bitpos % 8)) & 1) << b;
      if (code == clear) {
        reset();
        width = min_code + 1;
        prev = -1;
        continue;
      }
      if (code == end) break;
      std::vector<std::uint8_t> entry;
      if (code < int(dict.size())) {
        entry = dict[std::size_t(code)];
      } else if (code == int(dict.size()) && prev >= 0) {
        entry = dict[std::size_t(prev)];
        entry.push_back(entry.front());
      } else {
        throw std::runtime_error("bad LZW code");
      }
      if (prev >= 0 && dict.size() < 4096) {
        auto added = dict[std::size_t(prev)];
        added.push_back(entry.front());
        dict.push_back(std::move(added));
        if (int(dict.size()) == (1 << width) && width < 12) ++width;
      }
      indices.insert(indices.end(), entry.begin(), entry.end());
      prev = code;
    }
    if (indices.size() != std::size_t(w) * std::size_t(h)) throw std::runtime_error("wrong pixel count");
    Image img(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) img.set(x, y, palette.at(indices[std::size_t(y) * std::size_t(w) + std::size_t(x)]));
    out.frames.push_back(std::move(img));
    out.delays.push_back(delay);
  }
  if (pos != d.size()) throw std::runtime_error("bytes after the trailer");
  return out;
}

// An image of colours from the 6x6x6 cube, so that quantisation keeps it exactly.
Image cube_colour_image(int w, int h, unsigned seed, bool noisy) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, 5);
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Rgb c = noisy ? Rgb{std::uint8_t(51 * level(rng)), std::uint8_t(51 * level(rng)), std::uint8_t(51 * level(rng))}
                          : Rgb{std::uint8_t(51 * ((x / 8) % 6)), std::uint8_t(51 * ((y / 8) % 6)), 102};
      img.set(x, y, c);
    }
  return img;
}

}  // namespace

TEST_CASE("GifWriter: GIF89a header, trailer, frames decode back exactly") {
  const auto path = render_test::sample_dir() / "roundtrip.gif";
  std::filesystem::remove(path);
  const Image a = cube_colour_image(160, 120, 1, false);
  const Image b = cube_colour_image(160, 120, 2, true);  // noise: many codes, several table resets
  const Image c(160, 120, {255, 255, 255});
  {
    GifWriter gif(path, 160, 120, 7);
    gif.add_frame(a);
    gif.add_frame(b);
    gif.add_frame(c);
    CHECK(gif.frames() == 3);
    CHECK_FALSE(std::filesystem::exists(path));  // still in the .tmp file
    gif.finish();
    gif.finish();  // no-op
    CHECK_THROWS_AS(gif.add_frame(a), std::logic_error);
  }
  CHECK_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const auto bytes = slurp(path);
  REQUIRE(bytes.size() > 13);
  CHECK(std::string(bytes.begin(), bytes.begin() + 6) == "GIF89a");
  CHECK(bytes.back() == 0x3B);
  const Decoded d = decode_gif(bytes);
  CHECK(d.width == 160);
  CHECK(d.height == 120);
  REQUIRE(d.frames.size() == 3);
  CHECK(d.frames[0] == a);
  CHECK(d.frames[1] == b);
  CHECK(d.frames[2] == c);
  CHECK(d.delays == std::vector<int>{7, 7, 7});
}

TEST_CASE("GifWriter: arbitrary colours land on the nearest cube levels") {
  const auto path = render_test::sample_dir() / "quantise.gif";
  Image img(64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) img.set(x, y, {std::uint8_t(4 * x), std::uint8_t(4 * y), 77});
  for (bool dither : {true, false}) {
    GifWriter gif(path, 64, 64, 5, dither);
    gif.add_frame(img);
    gif.finish();
    const Decoded d = decode_gif(slurp(path));
    REQUIRE(d.frames.size() == 1);
    double err = 0;
    int worst = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const int e = render_test::channel_distance(d.frames[0].get(x, y), img.get(x, y));
        worst = std::max(worst, e);
        err += e;
      }
    CHECK(worst <= (dither ? 51 : 26));
    CHECK(err / (64 * 64) < 30);
  }
}

TEST_CASE("GifWriter: unfinished files are discarded, bad input throws") {
  const auto path = render_test::sample_dir() / "unfinished.gif";
  std::filesystem::remove(path);
  {
    GifWriter gif(path, 8, 8);
    gif.add_frame(Image(8, 8));
    CHECK_THROWS_AS(gif.add_frame(Image(9, 8)), std::invalid_argument);
  }
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  CHECK_THROWS_AS(GifWriter(path, 0, 8), std::invalid_argument);
  const auto bad = render_test::sample_dir() / "no_such_dir" / "x.gif";
  try {
    GifWriter gif(bad, 8, 8);
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(bad.string()) != std::string::npos);
  }
  GifWriter empty(path, 8, 8);
  CHECK_THROWS_AS(empty.finish(), std::runtime_error);
  CHECK_FALSE(std::filesystem::exists(path));
}
