#pragma once
/// @file
/// Animated GIF output (GIF89a, looping). Every frame is quantised to a fixed 6x6x6 colour cube
/// (levels 0, 51, ..., 255 per channel; ordered 4x4 dithering unless disabled) and LZW-encoded.

#include <dd_opt/render/image.hpp>

#include <filesystem>
#include <memory>

namespace dd_opt::render {

class GifWriter {
 public:
  /// Starts writing `path` + ".tmp". `delay_cs`: time per frame in 1/100 s; `loop_count`: 0 loops
  /// forever. Throws std::invalid_argument for sizes outside 1..65535 or a negative delay, and
  /// std::runtime_error naming the path if the file cannot be opened.
  GifWriter(const std::filesystem::path& path, int width, int height, int delay_cs = 5, bool dither = true,
            int loop_count = 0);
  GifWriter(GifWriter&&) noexcept;
  GifWriter& operator=(GifWriter&&) noexcept;
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;
  /// Without finish(), the unfinished ".tmp" file is removed and `path` left untouched.
  ~GifWriter();

  /// Appends one frame; throws std::invalid_argument if its size differs from the writer's,
  /// std::logic_error after finish(), std::runtime_error on a write error.
  void add_frame(const Image& frame);
  /// Writes the trailer and renames the ".tmp" file onto `path`. Throws std::runtime_error naming
  /// the path if no frame was added or writing / renaming fails. A second call does nothing.
  void finish();

  int frames() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dd_opt::render
