#include <dd_opt/render/image.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dd_opt::render {

Image::Image(int width, int height, Rgb fill_color) {
  if (width < 0 || height < 0)
    throw std::invalid_argument("dd_opt::render::Image: negative size " + std::to_string(width) + "x" +
                                std::to_string(height));
  width_ = width;
  height_ = height;
  pixels_.resize(std::size_t(3) * std::size_t(width) * std::size_t(height));
  fill(fill_color);
}

void Image::check(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw std::out_of_range("dd_opt::render::Image: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside " + std::to_string(width_) + "x" + std::to_string(height_));
}

Rgb Image::get(int x, int y) const {
  check(x, y);
  const std::uint8_t* p = pixels_.data() + 3 * (std::size_t(y) * std::size_t(width_) + std::size_t(x));
  return {p[0], p[1], p[2]};
}

void Image::set(int x, int y, Rgb c) {
  check(x, y);
  std::uint8_t* p = pixels_.data() + 3 * (std::size_t(y) * std::size_t(width_) + std::size_t(x));
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

void Image::fill(Rgb c) {
  for (std::size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = c.r;
    pixels_[i + 1] = c.g;
    pixels_[i + 2] = c.b;
  }
}

Image side_by_side(const Image& a, const Image& b, int gap, Rgb fill) {
  if (gap < 0) throw std::invalid_argument("dd_opt::render::side_by_side: negative gap");
  const int h = std::max(a.height(), b.height());
  Image out(a.width() + gap + b.width(), h, fill);
  auto blit = [&out](const Image& src, int x0, int y0) {
    for (int y = 0; y < src.height(); ++y)
      std::copy_n(src.data() + 3 * std::size_t(y) * std::size_t(src.width()), 3 * std::size_t(src.width()),
                  out.data() + 3 * (std::size_t(y + y0) * std::size_t(out.width()) + std::size_t(x0)));
  };
  blit(a, 0, (h - a.height()) / 2);
  blit(b, a.width() + gap, (h - b.height()) / 2);
  return out;
}

}  // namespace dd_opt::render
