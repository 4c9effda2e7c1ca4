// GIF89a writer: one global 256-entry palette (a 6x6x6 colour cube, the rest black), a looping
// NETSCAPE2.0 extension, and per frame a graphic control extension, an image descriptor and the
// LZW-coded indices (8-bit minimum code size, variable code width 9..12, clear code when full).
#include <dd_opt/render/gif.hpp>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace dd_opt::render {

namespace {

constexpr int kClear = 256;
constexpr int kEnd = 257;
constexpr int kMaxCodes = 4096;

// Packs variable-width codes LSB-first into bytes and those into sub-blocks of at most 255 bytes.
class CodeWriter {
 public:
  explicit CodeWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void put(int code, int width) {
    bits_ |= std::uint32_t(code) << nbits_;
    nbits_ += width;
    while (nbits_ >= 8) {
      byte(static_cast<std::uint8_t>(bits_ & 0xFF));
      bits_ >>= 8;
      nbits_ -= 8;
    }
  }
  void finish() {
    if (nbits_ > 0) byte(static_cast<std::uint8_t>(bits_ & 0xFF));
    bits_ = 0;
    nbits_ = 0;
    flush_block();
    out_.push_back(0);  // block terminator
  }

 private:
  void byte(std::uint8_t b) {
    block_[block_len_++] = b;
    if (block_len_ == 255) flush_block();
  }
  void flush_block() {
    if (block_len_ == 0) return;
    out_.push_back(static_cast<std::uint8_t>(block_len_));
    out_.insert(out_.end(), block_, block_ + block_len_);
    block_len_ = 0;
  }
  std::vector<std::uint8_t>& out_;
  std::uint32_t bits_ = 0;
  int nbits_ = 0;
  std::uint8_t block_[255] = {};
  int block_len_ = 0;
};

// LZW over 8-bit indices. `child[prefix * 256 + c]` is the code of prefix + c, 0 when absent
// (no real entry can be 0: entries start at 258).
void lzw_encode(const std::vector<std::uint8_t>& pixels, std::vector<std::uint8_t>& out,
                std::vector<std::uint16_t>& child, std::vector<std::uint32_t>& touched) {
  if (child.size() != std::size_t(kMaxCodes) * 256) child.assign(std::size_t(kMaxCodes) * 256, 0);
  for (std::uint32_t t : touched) child[t] = 0;  // left over from the previous frame
  touched.clear();
  out.push_back(8);  // minimum code size
  CodeWriter w(out);
  int width = 9, next = 258;
  w.put(kClear, width);
  if (pixels.empty()) {
    w.put(kEnd, width);
    w.finish();
    return;
  }
  int prefix = pixels[0];
  for (std::size_t i = 1; i < pixels.size(); ++i) {
    const int c = pixels[i];
    const std::uint32_t slot = std::uint32_t(prefix) * 256u + std::uint32_t(c);
    if (child[slot] != 0) {
      prefix = child[slot];
      continue;
    }
    w.put(prefix, width);
    child[slot] = static_cast<std::uint16_t>(next++);
    touched.push_back(slot);
    // The decoder defines each code one step later, so it widens when it has defined
    // 2^width codes; the encoder is then one code ahead, hence "> 2^width".
    if (next > (1 << width) && width < 12) ++width;
    if (next == kMaxCodes) {  // table full: start over
      w.put(kClear, width);
      for (std::uint32_t t : touched) child[t] = 0;
      touched.clear();
      width = 9;
      next = 258;
    }
    prefix = c;
  }
  w.put(prefix, width);
  w.put(kEnd, width);
  w.finish();
}

void put(std::vector<std::uint8_t>& out, std::initializer_list<std::uint8_t> bytes) {
  for (std::uint8_t b : bytes) out.push_back(b);
}

void put16(std::vector<std::uint8_t>& out, int v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
}

}  // namespace

struct GifWriter::Impl {
  std::filesystem::path path, tmp;
  std::ofstream file;
  int width = 0, height = 0, delay = 0;
  bool dither = true;
  bool done = false;
  int frames = 0;
  std::vector<std::uint8_t> indices, bytes;
  std::vector<std::uint16_t> child;
  std::vector<std::uint32_t> touched;

  [[noreturn]] void fail(const std::string& why) {
    if (file.is_open()) file.close();
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    done = true;
    throw std::runtime_error("dd_opt::render::GifWriter: cannot write '" + path.string() + "': " + why);
  }
  void write(const std::vector<std::uint8_t>& data) {
    file.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    if (!file) fail("write to '" + tmp.string() + "' failed");
  }
};

GifWriter::GifWriter(const std::filesystem::path& path, int width, int height, int delay_cs, bool dither,
                     int loop_count)
    : impl_(std::make_unique<Impl>()) {
  if (width < 1 || height < 1 || width > 65535 || height > 65535)
    throw std::invalid_argument("dd_opt::render::GifWriter: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside 1..65535");
  if (delay_cs < 0 || delay_cs > 65535 || loop_count < 0 || loop_count > 65535)
    throw std::invalid_argument("dd_opt::render::GifWriter: delay and loop count must be in 0..65535");
  Impl& s = *impl_;
  s.path = path;
  s.tmp = path;
  s.tmp += ".tmp";
  s.width = width;
  s.height = height;
  s.delay = delay_cs;
  s.dither = dither;
  s.file.open(s.tmp, std::ios::binary | std::ios::trunc);
  if (!s.file) s.fail("cannot open '" + s.tmp.string() + "'");

  std::vector<std::uint8_t> head = {'G', 'I', 'F', '8', '9', 'a'};
  put16(head, width);
  put16(head, height);
  head.push_back(0xF7);  // global colour table, 8 bits colour resolution, 256 entries
  head.push_back(0);     // background index
  head.push_back(0);     // no aspect ratio
  for (int i = 0; i < 256; ++i) {
    if (i < 216) {
      head.push_back(static_cast<std::uint8_t>(51 * (i / 36)));
      head.push_back(static_cast<std::uint8_t>(51 * ((i / 6) % 6)));
      head.push_back(static_cast<std::uint8_t>(51 * (i % 6)));
    } else {
      put(head, {0, 0, 0});
    }
  }
  const char* app = "NETSCAPE2.0";
  put(head, {0x21, 0xFF, 0x0B});
  head.insert(head.end(), app, app + 11);
  put(head, {0x03, 0x01});
  put16(head, loop_count);
  head.push_back(0);
  s.write(head);
}

GifWriter::GifWriter(GifWriter&&) noexcept = default;
GifWriter& GifWriter::operator=(GifWriter&&) noexcept = default;

GifWriter::~GifWriter() {
  if (!impl_ || impl_->done) return;
  impl_->file.close();
  std::error_code ignored;
  std::filesystem::remove(impl_->tmp, ignored);
}

int GifWriter::frames() const noexcept { return impl_ ? impl_->frames : 0; }

void GifWriter::add_frame(const Image& frame) {
  if (!impl_ || impl_->done) throw std::logic_error("dd_opt::render::GifWriter::add_frame after finish()");
  Impl& s = *impl_;
  if (frame.width() != s.width || frame.height() != s.height)
    throw std::invalid_argument("dd_opt::render::GifWriter::add_frame: frame is " + std::to_string(frame.width()) +
                                "x" + std::to_string(frame.height()) + ", the animation " + std::to_string(s.width) +
                                "x" + std::to_string(s.height));
  // Quantise to the cube: level = floor(v / 51 + t), t a 4x4 Bayer threshold in (0, 1) (0.5 without
  // dithering), so the cube's own levels 0, 51, ..., 255 map to themselves exactly.
  static constexpr int bayer[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
  s.indices.resize(std::size_t(s.width) * std::size_t(s.height));
  const std::uint8_t* px = frame.data();
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const std::size_t k = std::size_t(y) * std::size_t(s.width) + std::size_t(x);
      const float t = s.dither ? (bayer[y & 3][x & 3] + 0.5f) / 16.0f : 0.5f;
      int level[3];
      for (int c = 0; c < 3; ++c) level[c] = std::min(5, static_cast<int>(px[3 * k + c] / 51.0f + t));
      s.indices[k] = static_cast<std::uint8_t>(36 * level[0] + 6 * level[1] + level[2]);
    }

  s.bytes.clear();
  put(s.bytes, {0x21, 0xF9, 0x04, 0x04});  // graphic control: disposal "leave in place"
  put16(s.bytes, s.delay);
  put(s.bytes, {0x00, 0x00});  // no transparency, terminator
  s.bytes.push_back(0x2C);                      // image descriptor
  put16(s.bytes, 0);
  put16(s.bytes, 0);
  put16(s.bytes, s.width);
  put16(s.bytes, s.height);
  s.bytes.push_back(0);  // no local table, not interlaced
  lzw_encode(s.indices, s.bytes, s.child, s.touched);
  s.write(s.bytes);
  ++s.frames;
}

void GifWriter::finish() {
  if (!impl_ || impl_->done) return;
  Impl& s = *impl_;
  if (s.frames == 0) s.fail("no frames were added");
  s.write({0x3B});
  s.file.close();
  if (!s.file) s.fail("closing '" + s.tmp.string() + "' failed");
  std::error_code ec;
  std::filesystem::rename(s.tmp, s.path, ec);
  if (ec) s.fail("rename from '" + s.tmp.string() + "' failed: " + ec.message());
  s.done = true;
}

}  // namespace dd_opt::render
