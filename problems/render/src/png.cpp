// PNG output through libpng's simplified write API (no setjmp/longjmp crosses C++ frames).
#include <dd_opt/render/image.hpp>

#include <png.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace dd_opt::render {

void write_png(const std::filesystem::path& path, const Image& image) {
  auto fail = [&path](const std::string& why) {
    throw std::runtime_error("dd_opt::render::write_png: cannot write '" + path.string() + "': " + why);
  };
  if (image.empty()) fail("the image is empty (" + std::to_string(image.width()) + "x" +
                          std::to_string(image.height()) + ")");

  std::filesystem::path tmp = path;
  tmp += ".tmp";

  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width());
  png.height = static_cast<png_uint_32>(image.height());
  png.format = PNG_FORMAT_RGB;
#ifdef PNG_IMAGE_FLAG_FAST
  png.flags = PNG_IMAGE_FLAG_FAST;  // these pictures compress well anyway; favour speed
#endif
  errno = 0;
  const int ok = png_image_write_to_file(&png, tmp.string().c_str(), 0, image.data(),
                                         static_cast<png_int_32>(3 * image.width()), nullptr);
  if (!ok) {
    std::string why = png.message;
    if (errno != 0) why += std::string(" (") + std::strerror(errno) + ")";
    png_image_free(&png);
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail(why);
  }
  png_image_free(&png);

  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail("rename from '" + tmp.string() + "' failed: " + ec.message());
  }
}

}  // namespace dd_opt::render
