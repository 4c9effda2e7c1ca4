#pragma once
/// @file
/// RGB8 images, PNG output and horizontal composition.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace dd_opt::render {

/// One 8-bit-per-channel RGB colour.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// A width x height RGB8 image, row-major, row 0 at the top, 3 bytes per pixel.
class Image {
 public:
  Image() = default;
  /// Throws std::invalid_argument for negative sizes.
  Image(int width, int height, Rgb fill = {});

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  bool empty() const noexcept { return width_ == 0 || height_ == 0; }

  /// Pixel access; throws std::out_of_range outside [0, width) x [0, height).
  Rgb get(int x, int y) const;
  void set(int x, int y, Rgb c);
  void fill(Rgb c);

  /// Raw interleaved RGB bytes, 3 * width * height of them.
  std::uint8_t* data() noexcept { return pixels_.data(); }
  const std::uint8_t* data() const noexcept { return pixels_.data(); }

  friend bool operator==(const Image&, const Image&) = default;

 private:
  void check(int x, int y) const;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> pixels_;
};

/// Writes `image` as an 8-bit RGB PNG (libpng). The data goes to `path` + ".tmp" first, which is
/// then renamed onto `path`, so readers never see a half-written file. Throws std::runtime_error
/// naming `path` when the image is empty or the file cannot be written or renamed.
void write_png(const std::filesystem::path& path, const Image& image);

/// `a` and `b` next to each other (a left, b right), `gap` pixels of `fill` between them; the
/// shorter one is centred vertically on `fill`.
Image side_by_side(const Image& a, const Image& b, int gap = 0, Rgb fill = {255, 255, 255});

}  // namespace dd_opt::render
