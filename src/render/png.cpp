// PNG encoding: our own adaptive row filters, zlib (RFC 1950/1951) for the compression.
#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/render/image.hpp>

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

// zlib takes lengths as uInt (32 bits): longer inputs go in pieces.
constexpr size_t kMaxPiece = std::numeric_limits<uInt>::max() / 2;

}  // namespace

namespace {

// A zlib checksum (::crc32 or ::adler32) of data, continued from `value`, fed in pieces.
template <class Checksum>
std::uint32_t checksum_in_pieces(Checksum update, const unsigned char* data, size_t size, std::uint32_t value) {
  uLong c = value;
  do {
    const size_t n = std::min(size, kMaxPiece);
    c = update(c, data, static_cast<uInt>(n));
    data += n;
    size -= n;
  } while (size > 0);
  return static_cast<std::uint32_t>(c);
}

}  // namespace

std::uint32_t crc32(const unsigned char* data, size_t size, std::uint32_t crc) {
  return checksum_in_pieces(::crc32, data, size, crc);
}

std::uint32_t adler32(const unsigned char* data, size_t size, std::uint32_t adler) {
  return checksum_in_pieces(::adler32, data, size, adler);
}

namespace {

// PNG filter types (PNG spec, section 9): the predictor of a byte from its left (a), upper (b)
// and upper-left (c) neighbours; the filtered byte is the difference mod 256.
int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Scanlines with a filter byte each: the filter with the smallest sum of |filtered byte| taken
// as signed (the PNG spec's recommended heuristic); ties go to the lower filter type.
std::string filtered_scanlines(const Image& img) {
  constexpr size_t bpp = 3;
  const size_t row = static_cast<size_t>(img.width) * bpp;
  std::string raw;
  raw.reserve((row + 1) * img.height);
  std::vector<unsigned char> zero(row, 0), candidate[5];
  for (auto& c : candidate) c.resize(row);
  for (int y = 0; y < img.height; ++y) {
    const unsigned char* cur = img.pixel(0, y);
    const unsigned char* up = y > 0 ? img.pixel(0, y - 1) : zero.data();
    for (size_t i = 0; i < row; ++i) {
      const int a = i >= bpp ? cur[i - bpp] : 0, b = up[i], c = i >= bpp ? up[i - bpp] : 0;
      candidate[0][i] = cur[i];
      candidate[1][i] = static_cast<unsigned char>(cur[i] - a);
      candidate[2][i] = static_cast<unsigned char>(cur[i] - b);
      candidate[3][i] = static_cast<unsigned char>(cur[i] - (a + b) / 2);
      candidate[4][i] = static_cast<unsigned char>(cur[i] - paeth(a, b, c));
    }
    int best = 0;
    std::uint64_t best_sum = ~std::uint64_t(0);
    for (int f = 0; f < 5; ++f) {
      std::uint64_t sum = 0;
      for (unsigned char v : candidate[f]) sum += v < 128 ? v : 256 - v;
      if (sum < best_sum) {
        best_sum = sum;
        best = f;
      }
    }
    raw.push_back(static_cast<char>(best));
    raw.append(reinterpret_cast<const char*>(candidate[best].data()), row);
  }
  return raw;
}

void check_image(const Image& img) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * 3)
    throw InputError("encode_png: image of " + std::to_string(img.width) + "x" +
                     std::to_string(img.height) + " pixels with " + std::to_string(img.rgb.size()) +
                     " bytes is malformed");
}

}  // namespace

std::string zlib_compress(const unsigned char* data, size_t size) {
  // zlib's default level (6), 32 KiB window, default memory level and strategy; zlib chooses
  // per block between stored, fixed and dynamic Huffman codes. Measured on 800x800 renders:
  // level 9 saves 1-8 % of the bytes for 3.5x the time. The output depends only on the input
  // (for one zlib version).
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error("zlib: deflateInit2 failed");
  std::string z;
  z.resize(static_cast<size_t>(deflateBound(&zs, static_cast<uLong>(std::min(size, kMaxPiece)))) + 64);
  size_t produced = 0;
  int status = Z_OK;
  zs.next_in = const_cast<Bytef*>(data);
  size_t left = size;
  do {
    if (zs.avail_in == 0 && left > 0) {
      const size_t n = std::min(left, kMaxPiece);
      zs.avail_in = static_cast<uInt>(n);
      left -= n;
    }
    if (produced == z.size()) z.resize(z.size() * 2);
    zs.next_out = reinterpret_cast<Bytef*>(&z[produced]);
    zs.avail_out = static_cast<uInt>(std::min(z.size() - produced, kMaxPiece));
    const uInt before = zs.avail_out;
    status = deflate(&zs, left == 0 ? Z_FINISH : Z_NO_FLUSH);
    produced += before - zs.avail_out;
  } while (status == Z_OK || status == Z_BUF_ERROR);
  deflateEnd(&zs);
  if (status != Z_STREAM_END) throw Error("zlib: deflate failed (" + std::to_string(status) + ")");
  z.resize(produced);
  return z;
}

std::string encode_png(const Image& img) {
  check_image(img);
  const std::string raw = filtered_scanlines(img);
  const std::string z = zlib_compress(reinterpret_cast<const unsigned char*>(raw.data()), raw.size());
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32_be(ihdr, static_cast<std::uint32_t>(img.width));
  put_u32_be(ihdr, static_cast<std::uint32_t>(img.height));
  ihdr.push_back(8);  // bit depth
  ihdr.push_back(2);  // colour type: truecolour RGB
  ihdr.push_back(0);  // compression: deflate
  ihdr.push_back(0);  // filter method 0 (adaptive, five filter types)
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
