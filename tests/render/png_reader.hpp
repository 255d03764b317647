#pragma once
// An independent PNG reader for the tests: checks the signature, every chunk CRC, IHDR,
// the zlib header and Adler-32, and inflates stored (BTYPE 00) deflate blocks only, which is
// what baresa writes. Throws std::runtime_error describing the first defect.
#include <baresa/image.hpp>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace baresa::test {

inline std::uint32_t be32(const std::string& s, size_t at) {
  if (at + 4 > s.size()) throw std::runtime_error("truncated");
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

// Bitwise CRC-32, deliberately not table-driven (independent of the encoder's table).
inline std::uint32_t slow_crc32(const std::string& s) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char ch : s) {
    c ^= ch;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

struct PngInfo {
  Image image;
  int idat_chunks = 0;
  int deflate_blocks = 0;
};

inline PngInfo decode_png(const std::string& png) {
  if (png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) throw std::runtime_error("bad signature");
  size_t pos = 8;
  PngInfo info;
  std::string idat;
  bool ihdr = false, iend = false;
  while (pos < png.size()) {
    const std::uint32_t len = be32(png, pos);
    if (pos + 12 + len > png.size()) throw std::runtime_error("chunk overruns the file");
    const std::string type = png.substr(pos + 4, 4);
    const std::string body = png.substr(pos + 4, 4 + len);
    if (slow_crc32(body) != be32(png, pos + 8 + len)) throw std::runtime_error("bad CRC in " + type);
    const std::string data = body.substr(4);
    if (type == "IHDR") {
      if (len != 13 || ihdr) throw std::runtime_error("bad IHDR");
      ihdr = true;
      info.image.width = static_cast<int>(be32(data, 0));
      info.image.height = static_cast<int>(be32(data, 4));
      if (data[8] != 8 || data[9] != 2 || data[10] != 0 || data[11] != 0 || data[12] != 0)
        throw std::runtime_error("IHDR is not 8-bit RGB, deflate, no interlace");
    } else if (type == "IDAT") {
      if (!ihdr) throw std::runtime_error("IDAT before IHDR");
      idat += data;
      ++info.idat_chunks;
    } else if (type == "IEND") {
      iend = true;
      if (pos + 12 + len != png.size()) throw std::runtime_error("data after IEND");
    }
    pos += 12 + len;
  }
  if (!ihdr || !iend || idat.size() < 6) throw std::runtime_error("missing IHDR, IDAT or IEND");
  const unsigned cmf = std::uint8_t(idat[0]), flg = std::uint8_t(idat[1]);
  if ((cmf & 0x0F) != 8 || ((cmf << 8) | flg) % 31 != 0 || (flg & 0x20))
    throw std::runtime_error("bad zlib header");
  std::string raw;
  size_t p = 2;
  for (;;) {
    if (p + 5 > idat.size()) throw std::runtime_error("truncated deflate block");
    const unsigned hdr = std::uint8_t(idat[p]);
    if (((hdr >> 1) & 3) != 0) throw std::runtime_error("not a stored block");
    const unsigned n = std::uint8_t(idat[p + 1]) | (unsigned(std::uint8_t(idat[p + 2])) << 8);
    const unsigned nn = std::uint8_t(idat[p + 3]) | (unsigned(std::uint8_t(idat[p + 4])) << 8);
    if ((n ^ 0xFFFFu) != nn) throw std::runtime_error("NLEN is not ~LEN");
    if (p + 5 + n > idat.size()) throw std::runtime_error("stored block overruns");
    raw += idat.substr(p + 5, n);
    p += 5 + n;
    ++info.deflate_blocks;
    if (hdr & 1) break;
  }
  // Adler-32 by its definition, independent of the encoder.
  std::uint64_t a = 1, b = 0;
  for (unsigned char ch : raw) {
    a = (a + ch) % 65521;
    b = (b + a) % 65521;
  }
  if (p + 4 != idat.size() || be32(idat, p) != ((b << 16) | a)) throw std::runtime_error("bad Adler-32");
  const size_t row = static_cast<size_t>(info.image.width) * 3;
  if (raw.size() != (row + 1) * info.image.height) throw std::runtime_error("wrong amount of pixel data");
  info.image.rgb.resize(row * info.image.height);
  for (int y = 0; y < info.image.height; ++y) {
    if (raw[y * (row + 1)] != 0) throw std::runtime_error("row filter is not None");
    for (size_t i = 0; i < row; ++i) info.image.rgb[y * row + i] = std::uint8_t(raw[y * (row + 1) + 1 + i]);
  }
  return info;
}

}  // namespace baresa::test
