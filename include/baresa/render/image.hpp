#pragma once
// An 8-bit RGB image and its PNG encoding: each row gets the PNG filter (None, Sub, Up,
// Average, Paeth) with the smallest sum of absolute filtered values, and the rows are
// compressed by zlib (default level 6) into the IDAT stream. The output is deterministic (for
// one zlib version).
#include <cstdint>
#include <string>
#include <vector>

namespace baresa {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> rgb;  // row-major from the top row, 3 bytes per pixel

  Image() = default;
  Image(int w, int h, unsigned char r = 0, unsigned char g = 0, unsigned char b = 0);
  unsigned char* pixel(int x, int y) { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
  const unsigned char* pixel(int x, int y) const {
    return rgb.data() + 3 * (static_cast<size_t>(y) * width + x);
  }
};

// CRC-32 (ISO 3309, polynomial 0xEDB88320, as PNG chunks use) and Adler-32 (RFC 1950), by zlib.
std::uint32_t crc32(const unsigned char* data, size_t size, std::uint32_t crc = 0);
std::uint32_t adler32(const unsigned char* data, size_t size, std::uint32_t adler = 1);

// A zlib stream (RFC 1950) holding data deflated (RFC 1951) by zlib at its default level.
std::string zlib_compress(const unsigned char* data, size_t size);

// The PNG file's bytes: signature, IHDR (8-bit RGB, no interlace), IDAT, IEND.
std::string encode_png(const Image& img);
// Written atomically; throws InputError naming the path.
void write_png(const std::string& path, const Image& img);

}  // namespace baresa
