#include <algorithm>
#include <array>
#include <baresa/atomic_file.hpp>
#include <baresa/error.hpp>
#include <baresa/image.hpp>

namespace baresa {

Image::Image(int w, int h, unsigned char r, unsigned char g, unsigned char b)
    : width(w), height(h) {
  if (w < 0 || h < 0) throw InputError("Image: negative size " + std::to_string(w) + "x" + std::to_string(h));
  rgb.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

namespace {

const std::array<std::uint32_t, 256>& crc_table() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  return table;
}

void put_u32_be(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>((v >> 24) & 0xFF));
  out.push_back(static_cast<char>((v >> 16) & 0xFF));
  out.push_back(static_cast<char>((v >> 8) & 0xFF));
  out.push_back(static_cast<char>(v & 0xFF));
}

// length, type, data, CRC over type and data.
void put_chunk(std::string& out, const char type[4], const std::string& data) {
  put_u32_be(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out += body;
  put_u32_be(out, crc32(reinterpret_cast<const unsigned char*>(body.data()), body.size()));
}

}  // namespace

std::uint32_t crc32(const unsigned char* data, size_t size, std::uint32_t crc) {
  const auto& t = crc_table();
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = t[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t adler32(const unsigned char* data, size_t size, std::uint32_t adler) {
  constexpr std::uint32_t mod = 65521;
  std::uint32_t a = adler & 0xFFFFu, b = adler >> 16;
  while (size > 0) {
    // 5552 is the largest block for which the sums cannot overflow 32 bits (zlib's NMAX).
    const size_t n = std::min<size_t>(size, 5552);
    for (size_t i = 0; i < n; ++i) {
      a += data[i];
      b += a;
    }
    a %= mod;
    b %= mod;
    data += n;
    size -= n;
  }
  return (b << 16) | a;
}

std::string encode_png(const Image& img) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * 3)
    throw InputError("encode_png: image of " + std::to_string(img.width) + "x" +
                     std::to_string(img.height) + " pixels with " + std::to_string(img.rgb.size()) +
                     " bytes is malformed");
  // Raw scanlines: filter type 0 (None), then the row's RGB bytes.
  const size_t row = static_cast<size_t>(img.width) * 3;
  std::string raw;
  raw.reserve((row + 1) * img.height);
  for (int y = 0; y < img.height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(img.pixel(0, y)), row);
  }
  // zlib stream: CMF 0x78 (deflate, 32 KiB window), FLG 0x01 (no dictionary, fastest;
  // 0x7801 is a multiple of 31), stored blocks of at most 65535 bytes, Adler-32 of raw.
  std::string z;
  z.reserve(raw.size() + raw.size() / 65535 * 5 + 16);
  z.push_back(static_cast<char>(0x78));
  z.push_back(static_cast<char>(0x01));
  size_t pos = 0;
  do {
    const size_t n = std::min<size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(static_cast<char>(last ? 1 : 0));  // BFINAL, BTYPE = 00 (stored)
    z.push_back(static_cast<char>(n & 0xFF));       // LEN, little-endian
    z.push_back(static_cast<char>((n >> 8) & 0xFF));
    z.push_back(static_cast<char>(~n & 0xFF));      // NLEN = ~LEN
    z.push_back(static_cast<char>((~n >> 8) & 0xFF));
    z.append(raw, pos, n);
    pos += n;
  } while (pos < raw.size());
  put_u32_be(z, adler32(reinterpret_cast<const unsigned char*>(raw.data()), raw.size()));

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32_be(ihdr, static_cast<std::uint32_t>(img.width));
  put_u32_be(ihdr, static_cast<std::uint32_t>(img.height));
  ihdr.push_back(8);  // bit depth
  ihdr.push_back(2);  // colour type: truecolour RGB
  ihdr.push_back(0);  // compression: deflate
  ihdr.push_back(0);  // filter method 0
  ihdr.push_back(0);  // no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", z);
  put_chunk(png, "IEND", std::string());
  return png;
}

void write_png(const std::string& path, const Image& img) {
  write_file_atomically(path, encode_png(img));
}

}  // namespace baresa
