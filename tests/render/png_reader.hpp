#pragma once
// An independent PNG reader for the tests: checks the signature, every chunk CRC, IHDR, the
// zlib header and Adler-32, inflates every deflate block type (stored, fixed and dynamic
// Huffman with back-references; written from RFC 1951 in the style of zlib's puff.c, sharing
// nothing with the encoder) and undoes the five PNG row filters. Rejects over-subscribed or
// incomplete Huffman codes, distances before the start, and reserved symbols. Throws
// std::runtime_error describing the first defect.
#include <baresa/render/image.hpp>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>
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

// Deflate decoding, bit by bit (RFC 1951).
class BitStream {
 public:
  BitStream(const std::string& s, size_t pos) : s_(s), pos_(pos) {}
  unsigned bits(int n) {  // n bits, least significant first
    unsigned v = 0;
    for (int i = 0; i < n; ++i) {
      if (bit_ == 0) {
        if (pos_ >= s_.size()) throw std::runtime_error("deflate stream runs out");
        byte_ = std::uint8_t(s_[pos_++]);
      }
      v |= ((byte_ >> bit_) & 1u) << i;
      bit_ = (bit_ + 1) & 7;
    }
    return v;
  }
  void to_byte() { bit_ = 0; }  // drop the rest of the current byte
  size_t byte_pos() const { return pos_; }
  unsigned char byte() {
    if (bit_ != 0) throw std::runtime_error("unaligned byte read");
    if (pos_ >= s_.size()) throw std::runtime_error("stored block overruns");
    return std::uint8_t(s_[pos_++]);
  }

 private:
  const std::string& s_;
  size_t pos_;
  unsigned byte_ = 0;
  int bit_ = 0;
};

// A canonical Huffman code as counts per length and symbols in code order.
struct Canonical {
  int count[16] = {};
  std::vector<int> symbol;
};
// Builds the code; returns 0 when complete, > 0 when incomplete, < 0 when over-subscribed.
inline int build_code(Canonical& h, const std::vector<int>& length) {
  for (int l : length) {
    if (l < 0 || l > 15) throw std::runtime_error("code length out of range");
    ++h.count[l];
  }
  if (h.count[0] == static_cast<int>(length.size())) return 0;  // no codes at all
  int left = 1;
  for (int len = 1; len <= 15; ++len) {
    left = 2 * left - h.count[len];
    if (left < 0) return left;
  }
  int offs[16] = {};
  for (int len = 1; len < 15; ++len) offs[len + 1] = offs[len] + h.count[len];
  h.symbol.assign(length.size(), 0);
  for (size_t s = 0; s < length.size(); ++s)
    if (length[s] != 0) h.symbol[offs[length[s]]++] = static_cast<int>(s);
  return left;
}
inline int decode_symbol(BitStream& in, const Canonical& h) {
  int code = 0, first = 0, index = 0;
  for (int len = 1; len <= 15; ++len) {
    code |= static_cast<int>(in.bits(1));
    const int count = h.count[len];
    if (code - count < first) return h.symbol[index + (code - first)];
    index += count;
    first = (first + count) << 1;
    code <<= 1;
  }
  throw std::runtime_error("invalid Huffman code in the stream");
}

struct InflateStats {
  int stored = 0, fixed = 0, dynamic = 0;
};

// Inflates the raw deflate data starting at `pos`; `pos` is left at the first byte after it.
inline std::string inflate(const std::string& z, size_t& pos, InflateStats& stats) {
  static const int len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                   31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static const int len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  static const int dist_base[30] = {1,    2,    3,    4,    5,    7,     9,     13,    17,  25,   33,
                                    49,   65,   97,   129,  193,  257,   385,   513,   769, 1025, 1537,
                                    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  static const int dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
  static const int order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
  BitStream in(z, pos);
  std::string out;
  for (bool last = false; !last;) {
    last = in.bits(1) == 1;
    const unsigned type = in.bits(2);
    if (type == 0) {
      in.to_byte();
      unsigned n = in.byte();
      n |= unsigned(in.byte()) << 8;
      unsigned nn = in.byte();
      nn |= unsigned(in.byte()) << 8;
      if ((n ^ 0xFFFFu) != nn) throw std::runtime_error("NLEN is not ~LEN");
      for (unsigned i = 0; i < n; ++i) out.push_back(static_cast<char>(in.byte()));
      ++stats.stored;
      continue;
    }
    if (type == 3) throw std::runtime_error("reserved block type 3");
    Canonical lit, dist;
    if (type == 1) {
      std::vector<int> l(288);
      for (int s = 0; s < 288; ++s) l[s] = s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8;
      build_code(lit, l);
      build_code(dist, std::vector<int>(30, 5));  // incomplete on purpose, as the RFC defines it
      ++stats.fixed;
    } else {
      const int nlen = static_cast<int>(in.bits(5)) + 257, ndist = static_cast<int>(in.bits(5)) + 1;
      const int ncode = static_cast<int>(in.bits(4)) + 4;
      if (nlen > 286 || ndist > 30) throw std::runtime_error("too many length or distance codes");
      std::vector<int> cl(19, 0);
      for (int i = 0; i < ncode; ++i) cl[order[i]] = static_cast<int>(in.bits(3));
      Canonical clc;
      if (build_code(clc, cl) != 0) throw std::runtime_error("code-length code is not complete");
      std::vector<int> lengths;
      while (static_cast<int>(lengths.size()) < nlen + ndist) {
        const int sym = decode_symbol(in, clc);
        if (sym < 16) {
          lengths.push_back(sym);
          continue;
        }
        int value = 0, repeat;
        if (sym == 16) {
          if (lengths.empty()) throw std::runtime_error("repeat with no previous length");
          value = lengths.back();
          repeat = 3 + static_cast<int>(in.bits(2));
        } else if (sym == 17) {
          repeat = 3 + static_cast<int>(in.bits(3));
        } else {
          repeat = 11 + static_cast<int>(in.bits(7));
        }
        if (static_cast<int>(lengths.size()) + repeat > nlen + ndist) throw std::runtime_error("too many lengths");
        lengths.insert(lengths.end(), repeat, value);
      }
      if (lengths[256] == 0) throw std::runtime_error("no end-of-block code");
      const std::vector<int> ll(lengths.begin(), lengths.begin() + nlen), dl(lengths.begin() + nlen, lengths.end());
      // As zlib: an incomplete code is allowed only when it is a single code of length 1.
      const int lit_left = build_code(lit, ll);
      if (lit_left < 0 || (lit_left > 0 && nlen - lit.count[0] != 1)) throw std::runtime_error("bad literal/length code");
      const int dist_left = build_code(dist, dl);
      if (dist_left < 0 || (dist_left > 0 && ndist - dist.count[0] != 1)) throw std::runtime_error("bad distance code");
      ++stats.dynamic;
    }
    for (;;) {
      const int sym = decode_symbol(in, lit);
      if (sym < 256) {
        out.push_back(static_cast<char>(sym));
      } else if (sym == 256) {
        break;
      } else {
        if (sym > 285) throw std::runtime_error("reserved length symbol");
        const int len = len_base[sym - 257] + static_cast<int>(in.bits(len_extra[sym - 257]));
        const int ds = decode_symbol(in, dist);
        if (ds > 29) throw std::runtime_error("reserved distance symbol");
        const size_t d = static_cast<size_t>(dist_base[ds]) + in.bits(dist_extra[ds]);
        if (d > out.size()) throw std::runtime_error("distance reaches before the start");
        for (int i = 0; i < len; ++i) out.push_back(out[out.size() - d]);
      }
    }
  }
  pos = in.byte_pos();
  return out;
}

// The zlib stream's payload, checking its header and Adler-32 (by the definition).
inline std::string zlib_decompress(const std::string& z, InflateStats& stats) {
  if (z.size() < 6) throw std::runtime_error("zlib stream too short");
  const unsigned cmf = std::uint8_t(z[0]), flg = std::uint8_t(z[1]);
  if ((cmf & 0x0F) != 8 || (cmf >> 4) > 7 || ((cmf << 8) | flg) % 31 != 0 || (flg & 0x20))
    throw std::runtime_error("bad zlib header");
  size_t p = 2;
  const std::string raw = inflate(z, p, stats);
  std::uint64_t a = 1, b = 0;
  for (unsigned char ch : raw) {
    a = (a + ch) % 65521;
    b = (b + a) % 65521;
  }
  if (p + 4 != z.size() || be32(z, p) != ((b << 16) | a)) throw std::runtime_error("bad Adler-32");
  return raw;
}

struct PngInfo {
  Image image;
  int idat_chunks = 0;
  int deflate_blocks = 0;  // all types
  int stored_blocks = 0, fixed_blocks = 0, dynamic_blocks = 0;
  int filters[5] = {};  // rows per filter type (None, Sub, Up, Average, Paeth)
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
  if (!ihdr || !iend) throw std::runtime_error("missing IHDR, IDAT or IEND");
  InflateStats stats;
  const std::string raw = zlib_decompress(idat, stats);
  info.stored_blocks = stats.stored;
  info.fixed_blocks = stats.fixed;
  info.dynamic_blocks = stats.dynamic;
  info.deflate_blocks = stats.stored + stats.fixed + stats.dynamic;
  const size_t row = static_cast<size_t>(info.image.width) * 3;
  if (raw.size() != (row + 1) * info.image.height) throw std::runtime_error("wrong amount of pixel data");
  // Undo the row filters (PNG spec 9.2), bytes of the pixel to the left a, above b, above-left c.
  info.image.rgb.assign(row * info.image.height, 0);
  for (int y = 0; y < info.image.height; ++y) {
    const int filter = std::uint8_t(raw[y * (row + 1)]);
    if (filter > 4) throw std::runtime_error("unknown row filter " + std::to_string(filter));
    ++info.filters[filter];
    unsigned char* out = info.image.rgb.data() + y * row;
    const unsigned char* up = y > 0 ? out - row : nullptr;
    for (size_t i = 0; i < row; ++i) {
      const int x = std::uint8_t(raw[y * (row + 1) + 1 + i]);
      const int a = i >= 3 ? out[i - 3] : 0, b = up ? up[i] : 0, c = (up && i >= 3) ? up[i - 3] : 0;
      int pred = 0;
      if (filter == 1) pred = a;
      if (filter == 2) pred = b;
      if (filter == 3) pred = (a + b) >> 1;
      if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      out[i] = static_cast<unsigned char>((x + pred) & 0xFF);
    }
  }
  return info;
}

}  // namespace baresa::test
