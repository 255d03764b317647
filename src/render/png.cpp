#include <algorithm>
#include <array>
#include <cstdlib>
#include <numeric>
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

namespace {

// ---------------------------------------------------------------------------------------------
// Deflate (RFC 1951). Tables of the length and distance codes (section 3.2.5).
constexpr int kLengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kDistBase[30] = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
                               193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr int kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6,
                                6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
// Order in which the code-length code's lengths are sent (section 3.2.7).
constexpr int kCodeLengthOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

constexpr int kLitLenSymbols = 286;  // 0-255 literals, 256 end of block, 257-285 lengths
constexpr int kDistSymbols = 30;
constexpr int kMinMatch = 3, kMaxMatch = 258;
constexpr int kWindow = 32768;  // largest distance deflate can express

int length_symbol(int len) {  // 3..258 -> index into kLengthBase
  return static_cast<int>(std::upper_bound(kLengthBase, kLengthBase + 29, len) - kLengthBase) - 1;
}
int dist_symbol(int dist) {  // 1..32768 -> index into kDistBase
  return static_cast<int>(std::upper_bound(kDistBase, kDistBase + 30, dist) - kDistBase) - 1;
}

// One LZ77 token: a literal byte (dist == 0) or a back-reference of `value` bytes `dist` back.
struct Token {
  std::uint16_t value;
  std::uint16_t dist;
};

// Longest-match search over hash chains of 3-byte prefixes inside the 32 KiB window, with
// zlib-style lazy evaluation: a match is deferred by one byte when the next position starts a
// longer one. The chain walk is bounded, so the cost per byte is bounded too.
class Matcher {
 public:
  static constexpr int kHashBits = 15;
  static constexpr int kMaxChain = 128;   // candidates examined per position
  static constexpr int kNiceLength = 128; // stop searching at a match this long
  static constexpr int kLazyLimit = 32;   // a match this long is taken without looking one further

  Matcher(const unsigned char* data, size_t size)
      : data_(data), size_(size), head_(size_t(1) << kHashBits, -1), prev_(kWindow, -1) {}

  // Tokens for data[begin, end), continuing the window of earlier calls (positions < begin).
  void tokens(size_t begin, size_t end, std::vector<Token>& out) {
    size_t i = begin;
    bool pending = false;  // a match found at i - 1 waits for the one at i
    int pend_len = 0, pend_dist = 0;
    while (i < end) {
      int len = 0, dist = 0;
      find(i, end, len, dist);
      insert(i);
      if (pending) {
        if (len > pend_len) {  // the deferred match loses: a literal, and defer this one
          out.push_back({data_[i - 1], 0});
          pend_len = len;
          pend_dist = dist;
          ++i;
          continue;
        }
        out.push_back({static_cast<std::uint16_t>(pend_len), static_cast<std::uint16_t>(pend_dist)});
        const size_t stop = i - 1 + pend_len;  // i - 1 and i are already in the chains
        for (size_t p = i + 1; p < stop; ++p) insert(p);
        i = stop;
        pending = false;
        continue;
      }
      if (len >= kMinMatch && len < kLazyLimit) {
        pending = true;
        pend_len = len;
        pend_dist = dist;
        ++i;
      } else if (len >= kMinMatch) {
        out.push_back({static_cast<std::uint16_t>(len), static_cast<std::uint16_t>(dist)});
        for (size_t p = i + 1; p < i + len; ++p) insert(p);
        i += len;
      } else {
        out.push_back({data_[i], 0});
        ++i;
      }
    }
    // A match found at end - 1 cannot be pending (it would need 3 bytes before end).
  }

 private:
  std::uint32_t hash(size_t p) const {
    const std::uint32_t v = data_[p] | (std::uint32_t(data_[p + 1]) << 8) | (std::uint32_t(data_[p + 2]) << 16);
    return (v * 2654435761u) >> (32 - kHashBits);
  }
  void insert(size_t p) {
    if (p + kMinMatch > size_) return;
    const std::uint32_t h = hash(p);
    prev_[p & (kWindow - 1)] = head_[h];
    head_[h] = static_cast<std::int64_t>(p);
  }
  // Longest earlier match for position p, not reaching past `end`; len < 3 when none.
  void find(size_t p, size_t end, int& best_len, int& best_dist) const {
    best_len = 0;
    best_dist = 0;
    if (p + kMinMatch > end) return;
    const int max_len = static_cast<int>(std::min<size_t>(kMaxMatch, end - p));
    std::int64_t cand = head_[hash(p)];
    const unsigned char* cur = data_ + p;
    for (int chain = kMaxChain; cand >= 0 && chain > 0; --chain) {
      const size_t c = static_cast<size_t>(cand);
      if (p - c > static_cast<size_t>(kWindow)) break;
      const unsigned char* ref = data_ + c;
      if (ref[best_len] == cur[best_len] && ref[0] == cur[0] && ref[1] == cur[1]) {
        int len = 2;
        while (len < max_len && ref[len] == cur[len]) ++len;
        if (len > best_len) {
          best_len = len;
          best_dist = static_cast<int>(p - c);
          if (len >= std::min(kNiceLength, max_len)) break;
        }
      }
      const std::int64_t next = prev_[c & (kWindow - 1)];
      if (next >= cand) break;  // the slot was reused by a newer position: chain ends
      cand = next;
    }
    if (best_len < kMinMatch) best_len = best_dist = 0;
  }

  const unsigned char* data_;
  size_t size_;
  std::vector<std::int64_t> head_;  // newest position per hash, -1 when none
  std::vector<std::int64_t> prev_;  // previous position with the same hash, per window slot
};

// Huffman code lengths for the given symbol frequencies, no code longer than max_bits.
// Every code returned has at least two symbols and satisfies Kraft with equality (a complete
// prefix code, which every inflater accepts): unused symbols are added with the lowest indices
// when fewer than two are used. Ties are broken by symbol index, so the result is deterministic.
std::vector<int> code_lengths(std::vector<std::uint64_t> freq, int max_bits) {
  const int n = static_cast<int>(freq.size());
  std::vector<int> used;
  for (int s = 0; s < n; ++s)
    if (freq[s] > 0) used.push_back(s);
  for (int s = 0; s < n && used.size() < 2; ++s)
    if (freq[s] == 0) {
      freq[s] = 1;
      used.push_back(s);
    }
  std::sort(used.begin(), used.end(),
            [&](int a, int b) { return freq[a] != freq[b] ? freq[a] < freq[b] : a < b; });
  const int k = static_cast<int>(used.size());
  // Two-queue Huffman construction over the sorted leaves: nodes 0..k-1 are leaves (in sorted
  // order), k.. are internal nodes in creation order (their weights are non-decreasing).
  std::vector<std::uint64_t> weight(2 * k - 1);
  std::vector<int> parent(2 * k - 1, -1);
  for (int i = 0; i < k; ++i) weight[i] = freq[used[i]];
  int leaf = 0, inner = k;
  auto take = [&](int next_inner) {
    if (leaf < k && (inner >= next_inner || weight[leaf] <= weight[inner])) return leaf++;
    return inner++;
  };
  for (int node = k; node < 2 * k - 1; ++node) {
    const int a = take(node), b = take(node);
    weight[node] = weight[a] + weight[b];
    parent[a] = parent[b] = node;
  }
  std::vector<int> depth(2 * k - 1, 0);
  for (int node = 2 * k - 3; node >= 0; --node) depth[node] = depth[parent[node]] + 1;
  // Number of codes per length; lengths above max_bits are folded into max_bits and Kraft's
  // sum is restored by moving leaves down from shorter lengths (as miniz does).
  std::vector<int> count(std::max(max_bits, 1) + 1, 0);
  for (int i = 0; i < k; ++i) ++count[std::min(depth[i], max_bits)];
  std::uint64_t kraft = 0;  // sum of 2^(max_bits - len)
  for (int len = 1; len <= max_bits; ++len) kraft += std::uint64_t(count[len]) << (max_bits - len);
  while (kraft > (std::uint64_t(1) << max_bits)) {
    --count[max_bits];
    for (int len = max_bits - 1; len > 0; --len)
      if (count[len] > 0) {
        --count[len];
        count[len + 1] += 2;
        break;
      }
    --kraft;
  }
  // The rarest symbols get the longest codes.
  std::vector<int> lengths(n, 0);
  int i = 0;
  for (int len = max_bits; len >= 1; --len)
    for (int c = 0; c < count[len]; ++c) lengths[used[i++]] = len;
  return lengths;
}

// Canonical codes for the lengths (RFC 1951, 3.2.2), bit-reversed because deflate sends
// Huffman codes starting with their most significant bit while the bit writer is LSB first.
std::vector<std::uint32_t> canonical_codes(const std::vector<int>& lengths) {
  int max_len = 0;
  for (int l : lengths) max_len = std::max(max_len, l);
  std::vector<std::uint32_t> count(max_len + 2, 0), next(max_len + 2, 0);
  for (int l : lengths)
    if (l > 0) ++count[l];
  std::uint32_t code = 0;
  for (int bits = 1; bits <= max_len; ++bits) {
    code = (code + count[bits - 1]) << 1;
    next[bits] = code;
  }
  std::vector<std::uint32_t> codes(lengths.size(), 0);
  for (size_t s = 0; s < lengths.size(); ++s) {
    const int l = lengths[s];
    if (l == 0) continue;
    std::uint32_t c = next[l]++, r = 0;
    for (int b = 0; b < l; ++b) r |= ((c >> b) & 1u) << (l - 1 - b);
    codes[s] = r;
  }
  return codes;
}

class BitWriter {
 public:
  explicit BitWriter(std::string& out) : out_(out) {}
  void put(std::uint32_t bits, int count) {  // count <= 24
    acc_ |= std::uint64_t(bits) << fill_;
    fill_ += count;
    while (fill_ >= 8) {
      out_.push_back(static_cast<char>(acc_ & 0xFF));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  void align() {
    if (fill_ > 0) put(0, 8 - fill_);
  }
  int pending_bits() const { return fill_; }

 private:
  std::string& out_;
  std::uint64_t acc_ = 0;
  int fill_ = 0;
};

struct HuffmanCode {
  std::vector<int> lengths;
  std::vector<std::uint32_t> codes;
  HuffmanCode() = default;
  explicit HuffmanCode(std::vector<int> l) : lengths(std::move(l)), codes(canonical_codes(lengths)) {}
};

const HuffmanCode& fixed_litlen() {
  static const HuffmanCode code = [] {
    std::vector<int> l(288);
    for (int s = 0; s < 288; ++s) l[s] = s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8;
    return HuffmanCode(l);
  }();
  return code;
}
const HuffmanCode& fixed_dist() {
  static const HuffmanCode code(std::vector<int>(32, 5));
  return code;
}

// The code-length sequence of a dynamic header, run-length coded with symbols 16 (repeat the
// previous length 3-6 times), 17 (3-10 zeros) and 18 (11-138 zeros).
struct LengthSymbol {
  int symbol;
  int extra;  // value of the extra bits
};
std::vector<LengthSymbol> run_length_code(const std::vector<int>& lengths) {
  std::vector<LengthSymbol> out;
  const size_t n = lengths.size();
  for (size_t i = 0; i < n;) {
    const int l = lengths[i];
    size_t run = 1;
    while (i + run < n && lengths[i + run] == l) ++run;
    size_t left = run;
    if (l == 0) {
      while (left >= 11) {
        const size_t r = std::min<size_t>(left, 138);
        out.push_back({18, static_cast<int>(r - 11)});
        left -= r;
      }
      if (left >= 3) {
        out.push_back({17, static_cast<int>(left - 3)});
        left = 0;
      }
    } else {
      out.push_back({l, 0});
      --left;
      while (left >= 3) {
        const size_t r = std::min<size_t>(left, 6);
        out.push_back({16, static_cast<int>(r - 3)});
        left -= r;
      }
    }
    for (; left > 0; --left) out.push_back({l, 0});
    i += run;
  }
  return out;
}
constexpr int kLengthSymbolExtraBits[19] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 3, 7};

// A dynamic block's header, ready to be written, and its size in bits.
struct DynamicHeader {
  HuffmanCode litlen, dist, lengths_code;
  int hlit = 0, hdist = 0, hclen = 0;
  std::vector<LengthSymbol> sequence;
  std::uint64_t bits = 0;
};

DynamicHeader dynamic_header(const std::vector<std::uint64_t>& lit_freq, const std::vector<std::uint64_t>& dist_freq) {
  DynamicHeader h;
  h.litlen = HuffmanCode(code_lengths(lit_freq, 15));
  h.dist = HuffmanCode(code_lengths(dist_freq, 15));
  h.hlit = kLitLenSymbols;
  while (h.hlit > 257 && h.litlen.lengths[h.hlit - 1] == 0) --h.hlit;
  h.hdist = kDistSymbols;
  while (h.hdist > 1 && h.dist.lengths[h.hdist - 1] == 0) --h.hdist;
  std::vector<int> all(h.litlen.lengths.begin(), h.litlen.lengths.begin() + h.hlit);
  all.insert(all.end(), h.dist.lengths.begin(), h.dist.lengths.begin() + h.hdist);
  h.sequence = run_length_code(all);
  std::vector<std::uint64_t> cl_freq(19, 0);
  for (const auto& s : h.sequence) ++cl_freq[s.symbol];
  h.lengths_code = HuffmanCode(code_lengths(cl_freq, 7));
  h.hclen = 19;
  while (h.hclen > 4 && h.lengths_code.lengths[kCodeLengthOrder[h.hclen - 1]] == 0) --h.hclen;
  h.bits = 5 + 5 + 4 + 3 * std::uint64_t(h.hclen);
  for (const auto& s : h.sequence) h.bits += h.lengths_code.lengths[s.symbol] + kLengthSymbolExtraBits[s.symbol];
  return h;
}

// Bits of the block's symbols under the given codes (header excluded).
std::uint64_t symbol_bits(const std::vector<std::uint64_t>& lit_freq, const std::vector<std::uint64_t>& dist_freq,
                          const HuffmanCode& litlen, const HuffmanCode& dist) {
  std::uint64_t bits = 0;
  for (int s = 0; s < kLitLenSymbols; ++s) {
    bits += lit_freq[s] * litlen.lengths[s];
    if (s >= 257) bits += lit_freq[s] * kLengthExtra[s - 257];
  }
  for (int s = 0; s < kDistSymbols; ++s) bits += dist_freq[s] * (dist.lengths[s] + kDistExtra[s]);
  return bits;
}

void write_symbols(BitWriter& w, const std::vector<Token>& tokens, const HuffmanCode& litlen, const HuffmanCode& dist) {
  for (const Token& t : tokens) {
    if (t.dist == 0) {
      w.put(litlen.codes[t.value], litlen.lengths[t.value]);
      continue;
    }
    const int ls = length_symbol(t.value);
    w.put(litlen.codes[257 + ls], litlen.lengths[257 + ls]);
    if (kLengthExtra[ls] > 0) w.put(t.value - kLengthBase[ls], kLengthExtra[ls]);
    const int ds = dist_symbol(t.dist);
    w.put(dist.codes[ds], dist.lengths[ds]);
    if (kDistExtra[ds] > 0) w.put(t.dist - kDistBase[ds], kDistExtra[ds]);
  }
  w.put(litlen.codes[256], litlen.lengths[256]);  // end of block
}

// One deflate block for data[begin, end) given its tokens: dynamic Huffman, fixed Huffman or
// stored, whichever is smallest (fixed wins a tie with dynamic; stored must be strictly smaller).
void write_block(BitWriter& w, const unsigned char* data, size_t begin, size_t end, const std::vector<Token>& tokens,
                 bool final) {
  std::vector<std::uint64_t> lit_freq(kLitLenSymbols, 0), dist_freq(kDistSymbols, 0);
  for (const Token& t : tokens) {
    if (t.dist == 0) {
      ++lit_freq[t.value];
    } else {
      ++lit_freq[257 + length_symbol(t.value)];
      ++dist_freq[dist_symbol(t.dist)];
    }
  }
  lit_freq[256] = 1;
  const DynamicHeader dyn = dynamic_header(lit_freq, dist_freq);
  const std::uint64_t dynamic_bits = 3 + dyn.bits + symbol_bits(lit_freq, dist_freq, dyn.litlen, dyn.dist);
  const std::uint64_t fixed_bits = 3 + symbol_bits(lit_freq, dist_freq, fixed_litlen(), fixed_dist());
  // Stored: per block of <= 65535 bytes, 3 header bits, padding to a byte (at most 7, counted
  // exactly for the first), LEN and NLEN.
  const size_t bytes = end - begin;
  const size_t stored_blocks = std::max<size_t>(1, (bytes + 65534) / 65535);
  const std::uint64_t stored_bits = (8 - (w.pending_bits() + 3) % 8) % 8 + 3 + 32 + (stored_blocks - 1) * (3 + 7 + 32) +
                                    8 * std::uint64_t(bytes);
  if (stored_bits < dynamic_bits && stored_bits < fixed_bits) {
    size_t pos = begin;
    do {
      const size_t n = std::min<size_t>(65535, end - pos);
      const bool last = pos + n == end;
      w.put((final && last) ? 1 : 0, 1);
      w.put(0, 2);  // BTYPE 00: stored
      w.align();
      w.put(static_cast<std::uint32_t>(n), 16);
      w.put(static_cast<std::uint32_t>(~n & 0xFFFF), 16);
      for (size_t i = 0; i < n; ++i) w.put(data[pos + i], 8);
      pos += n;
    } while (pos < end);
  } else if (fixed_bits <= dynamic_bits) {
    w.put(final ? 1 : 0, 1);
    w.put(1, 2);  // BTYPE 01: fixed Huffman
    write_symbols(w, tokens, fixed_litlen(), fixed_dist());
  } else {
    w.put(final ? 1 : 0, 1);
    w.put(2, 2);  // BTYPE 10: dynamic Huffman
    w.put(dyn.hlit - 257, 5);
    w.put(dyn.hdist - 1, 5);
    w.put(dyn.hclen - 4, 4);
    for (int i = 0; i < dyn.hclen; ++i) w.put(dyn.lengths_code.lengths[kCodeLengthOrder[i]], 3);
    for (const auto& s : dyn.sequence) {
      w.put(dyn.lengths_code.codes[s.symbol], dyn.lengths_code.lengths[s.symbol]);
      if (kLengthSymbolExtraBits[s.symbol] > 0) w.put(s.extra, kLengthSymbolExtraBits[s.symbol]);
    }
    write_symbols(w, tokens, dyn.litlen, dyn.dist);
  }
}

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
  // zlib header: CMF 0x78 (deflate, 32 KiB window), FLG 0xDA (no dictionary, level "maximum";
  // 0x78DA is a multiple of 31).
  std::string z;
  z.reserve(size / 4 + 64);
  z.push_back(static_cast<char>(0x78));
  z.push_back(static_cast<char>(0xDA));
  BitWriter w(z);
  Matcher matcher(data, size);
  // A block covers at most kBlockBytes of input (matches do not cross its end), so each
  // block's Huffman codes follow the local statistics.
  constexpr size_t kBlockBytes = 1 << 17;
  std::vector<Token> tokens;
  size_t begin = 0;
  do {
    const size_t end = std::min(size, begin + kBlockBytes);
    tokens.clear();
    matcher.tokens(begin, end, tokens);
    write_block(w, data, begin, end, tokens, end == size);
    begin = end;
  } while (begin < size);
  w.align();
  put_u32_be(z, adler32(data, size));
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
