// The zlib/DEFLATE decoder (core/io/zlib_inflate.hpp) on streams assembled here bit by bit
// (stored, fixed-Huffman and dynamic-Huffman blocks, every length and distance code, sub-table
// codes), on zlib's own streams taken from libpng's PNGs, and on bad and mutated streams.
#include "core/io/zlib_inflate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

namespace threedro::core {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ----- a small DEFLATE writer for the tests ----------------------------------------------------

class BitWriter {
 public:
  // value's n low bits, least significant first (DEFLATE's order for everything but codes).
  void Put(std::uint32_t value, int n) {
    for (int k = 0; k < n; ++k) {
      if (bit_ == 0) bytes_.push_back(0);
      if ((value >> k) & 1) bytes_.back() = static_cast<std::uint8_t>(bytes_.back() | (1 << bit_));
      bit_ = (bit_ + 1) & 7;
    }
  }
  // A Huffman code: most significant bit first.
  void PutCode(std::uint32_t code, int len) {
    for (int k = len - 1; k >= 0; --k) Put((code >> k) & 1, 1);
  }
  void Align() { bit_ = 0; }
  Bytes& bytes() { return bytes_; }

 private:
  Bytes bytes_;
  int bit_ = 0;
};

// Canonical codes from code lengths (RFC 1951 section 3.2.2).
std::vector<std::uint32_t> CanonicalCodes(const std::vector<int>& lens) {
  int count[16] = {0};
  for (int l : lens) ++count[l];
  count[0] = 0;
  std::uint32_t next[16] = {0}, code = 0;
  for (int b = 1; b < 16; ++b) {
    code = (code + static_cast<std::uint32_t>(count[b - 1])) << 1;
    next[b] = code;
  }
  std::vector<std::uint32_t> codes(lens.size(), 0);
  for (size_t s = 0; s < lens.size(); ++s) {
    if (lens[s] != 0) codes[s] = next[lens[s]]++;
  }
  return codes;
}

constexpr int kLenBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                              31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLenExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                               2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kDistBase[30] = {1,    2,    3,    4,    5,    7,    9,    13,    17,    25,
                               33,   49,   65,   97,   129,  193,  257,  385,   513,   769,
                               1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr int kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

int LengthSymbol(int len) {
  for (int k = 28; k >= 0; --k) {
    if (len >= kLenBase[k]) return k;
  }
  return -1;
}
int DistSymbol(int dist) {
  for (int k = 29; k >= 0; --k) {
    if (dist >= kDistBase[k]) return k;
  }
  return -1;
}

// One Huffman code for each alphabet of a block.
struct BlockCode {
  std::vector<int> lit_lens, dist_lens;
  std::vector<std::uint32_t> lit_codes, dist_codes;
};

BlockCode FixedCode() {
  BlockCode c;
  for (int s = 0; s < 288; ++s) c.lit_lens.push_back(s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8);
  c.dist_lens.assign(32, 5);
  c.lit_codes = CanonicalCodes(c.lit_lens);
  c.dist_codes = CanonicalCodes(c.dist_lens);
  return c;
}

// An operation of the LZ77 stream: a literal (dist == 0) or a match.
struct Op {
  int literal_or_len;
  int dist;
};

void PutOps(const std::vector<Op>& ops, const BlockCode& c, BitWriter* w) {
  for (const Op& op : ops) {
    if (op.dist == 0) {
      w->PutCode(c.lit_codes[op.literal_or_len], c.lit_lens[op.literal_or_len]);
      continue;
    }
    const int ls = LengthSymbol(op.literal_or_len);
    w->PutCode(c.lit_codes[257 + ls], c.lit_lens[257 + ls]);
    w->Put(static_cast<std::uint32_t>(op.literal_or_len - kLenBase[ls]), kLenExtra[ls]);
    const int ds = DistSymbol(op.dist);
    w->PutCode(c.dist_codes[ds], c.dist_lens[ds]);
    w->Put(static_cast<std::uint32_t>(op.dist - kDistBase[ds]), kDistExtra[ds]);
  }
  w->PutCode(c.lit_codes[256], c.lit_lens[256]);
}

// The dynamic block header for code c; code lengths sent with repeat codes where they apply.
void PutDynamicHeader(const BlockCode& c, BitWriter* w) {
  const int hlit = static_cast<int>(c.lit_lens.size()),
            hdist = static_cast<int>(c.dist_lens.size());
  std::vector<int> all(c.lit_lens);
  all.insert(all.end(), c.dist_lens.begin(), c.dist_lens.end());
  // Code-length symbols with their extra bits.
  std::vector<std::pair<int, int>> syms;
  for (size_t i = 0; i < all.size();) {
    size_t run = 1;
    while (i + run < all.size() && all[i + run] == all[i]) ++run;
    if (all[i] == 0 && run >= 11) {
      const int r = static_cast<int>(std::min<size_t>(run, 138));
      syms.push_back({18, r - 11});
      i += static_cast<size_t>(r);
    } else if (all[i] == 0 && run >= 3) {
      const int r = static_cast<int>(std::min<size_t>(run, 10));
      syms.push_back({17, r - 3});
      i += static_cast<size_t>(r);
    } else if (i > 0 && all[i] == all[i - 1] && run >= 3) {
      const int r = static_cast<int>(std::min<size_t>(run, 6));
      syms.push_back({16, r - 3});
      i += static_cast<size_t>(r);
    } else {
      syms.push_back({all[i], 0});
      ++i;
    }
  }
  // A complete code-length code: 13 four-bit and 6 five-bit codes.
  std::vector<int> cl_lens(19);
  for (int s = 0; s < 19; ++s) cl_lens[s] = s < 13 ? 4 : 5;
  const auto cl_codes = CanonicalCodes(cl_lens);
  const int order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
  w->Put(static_cast<std::uint32_t>(hlit - 257), 5);
  w->Put(static_cast<std::uint32_t>(hdist - 1), 5);
  w->Put(19 - 4, 4);
  for (int k = 0; k < 19; ++k) w->Put(static_cast<std::uint32_t>(cl_lens[order[k]]), 3);
  for (const auto& [s, extra] : syms) {
    w->PutCode(cl_codes[s], cl_lens[s]);
    if (s == 16) w->Put(static_cast<std::uint32_t>(extra), 2);
    if (s == 17) w->Put(static_cast<std::uint32_t>(extra), 3);
    if (s == 18) w->Put(static_cast<std::uint32_t>(extra), 7);
  }
}

void PutHeader(BitWriter* w) {
  w->Put(0x78, 8);
  w->Put(0x01, 8);  // 0x7801 is a multiple of 31
}

void PutTrailer(const Bytes& data, BitWriter* w) {
  // Reference Adler-32, the plain definition.
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t x : data) {
    a = (a + x) % 65521;
    b = (b + a) % 65521;
  }
  const std::uint32_t adler = (b << 16) | a;
  w->Align();
  for (int k = 3; k >= 0; --k) w->Put((adler >> (8 * k)) & 0xff, 8);
}

// A whole zlib stream of one final dynamic block (code c) holding ops, which decode to data.
Bytes OneDynamicBlockStream(const BlockCode& c, const std::vector<Op>& ops, const Bytes& data) {
  BitWriter w;
  PutHeader(&w);
  w.Put(1, 1);  // BFINAL
  w.Put(2, 2);  // BTYPE: dynamic Huffman codes
  PutDynamicHeader(c, &w);
  PutOps(ops, c, &w);
  PutTrailer(data, &w);
  return w.bytes();
}

// Random literals and matches (every length and distance code over the run) and the bytes
// they stand for.
std::vector<Op> RandomOps(std::mt19937* rng, size_t target, Bytes* data,
                          const std::vector<int>* allowed_literals = nullptr,
                          int max_dist_symbol = 29) {
  std::vector<Op> ops;
  while (data->size() < target) {
    const std::uint32_t kind = (*rng)() % 4;
    if (kind == 0 || data->empty()) {
      const int lit = allowed_literals ? (*allowed_literals)[(*rng)() % allowed_literals->size()]
                                       : static_cast<int>((*rng)() % 256);
      ops.push_back({lit, 0});
      data->push_back(static_cast<std::uint8_t>(lit));
      continue;
    }
    const int len = 3 + static_cast<int>((*rng)() % 256);
    int dist;
    const std::uint32_t dk = (*rng)() % 5;
    if (dk == 0) {
      dist = 1 + static_cast<int>((*rng)() % 8);  // short overlapping copies
    } else if (dk == 1) {
      dist = 8 + static_cast<int>((*rng)() % 9);
    } else {
      const int max_dist =
          std::min<int>(static_cast<int>(data->size()),
                        kDistBase[max_dist_symbol] + (1 << kDistExtra[max_dist_symbol]) - 1);
      dist = 1 + static_cast<int>((*rng)() % static_cast<std::uint32_t>(max_dist));
    }
    dist = std::min<int>(dist, static_cast<int>(data->size()));
    if (DistSymbol(dist) > max_dist_symbol) dist = kDistBase[max_dist_symbol];
    ops.push_back({len, dist});
    for (int k = 0; k < len; ++k)
      data->push_back((*data)[data->size() - static_cast<size_t>(dist)]);
  }
  return ops;
}

Bytes Inflate(const Bytes& stream, size_t out_size) {
  Bytes out(out_size);
  ZlibInflate(stream.data(), stream.size(), out.data(), out.size());
  return out;
}

// The message of the InflateError that decoding stream into out_size bytes throws.
std::string ErrorOf(const Bytes& stream, size_t out_size) {
  Bytes out(out_size);
  try {
    ZlibInflate(stream.data(), stream.size(), out.data(), out.size());
  } catch (const InflateError& e) {
    return e.what();
  }
  return "(no error)";
}

// ----- valid streams ---------------------------------------------------------------------------

TEST(ZlibInflate, StoredBlocks) {
  std::mt19937 rng(1);
  Bytes data(70000);
  for (auto& x : data) x = static_cast<std::uint8_t>(rng());
  BitWriter w;
  PutHeader(&w);
  // Blocks of 0, 1, 65535 and the rest bytes; the first is preceded by odd bits (BFINAL, BTYPE).
  const size_t sizes[4] = {0, 1, 65535, data.size() - 65536};
  size_t pos = 0;
  for (int k = 0; k < 4; ++k) {
    w.Put(k == 3, 1);
    w.Put(0, 2);
    w.Align();
    w.Put(static_cast<std::uint32_t>(sizes[k]), 16);
    w.Put(static_cast<std::uint32_t>(~sizes[k] & 0xffff), 16);
    for (size_t i = 0; i < sizes[k]; ++i) w.Put(data[pos + i], 8);
    pos += sizes[k];
  }
  PutTrailer(data, &w);
  Bytes stream = w.bytes();
  EXPECT_EQ(Inflate(stream, data.size()), data);
  // Trailing bytes after the stream are left alone and the consumed size says where it ended.
  const size_t n = stream.size();
  stream.push_back(0xAB);
  Bytes out(data.size());
  EXPECT_EQ(ZlibInflate(stream.data(), stream.size(), out.data(), out.size()), n);
  EXPECT_EQ(out, data);
}

TEST(ZlibInflate, FixedHuffmanEveryLengthAndDistance) {
  const BlockCode fixed = FixedCode();
  for (std::uint32_t seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    Bytes data;
    BitWriter w;
    PutHeader(&w);
    // A few blocks; sizes from tiny (careful path only) to large (fast path).
    const size_t target = seed < 10 ? 1 + seed * 7 : 2000 + 3000 * (seed % 7);
    const int blocks = 1 + static_cast<int>(seed % 3);
    for (int b = 0; b < blocks; ++b) {
      const std::vector<Op> ops = RandomOps(&rng, data.size() + target, &data);
      w.Put(b == blocks - 1, 1);
      w.Put(1, 2);
      PutOps(ops, fixed, &w);
    }
    PutTrailer(data, &w);
    EXPECT_EQ(Inflate(w.bytes(), data.size()), data) << "seed " << seed;
  }
}

TEST(ZlibInflate, LongestMatchesAndFarthestDistance) {
  const BlockCode fixed = FixedCode();
  Bytes data;
  std::vector<Op> ops;
  std::mt19937 rng(3);
  for (int i = 0; i < 32768; ++i) {
    ops.push_back({static_cast<int>(rng() % 256), 0});
    data.push_back(static_cast<std::uint8_t>(ops.back().literal_or_len));
  }
  for (int k = 0; k < 50; ++k) {
    const int dist = k % 2 ? 32768 : 1 + k % 7;
    ops.push_back({258, dist});
    for (int j = 0; j < 258; ++j) data.push_back(data[data.size() - static_cast<size_t>(dist)]);
  }
  BitWriter w;
  PutHeader(&w);
  w.Put(1, 1);
  w.Put(1, 2);
  PutOps(ops, fixed, &w);
  PutTrailer(data, &w);
  EXPECT_EQ(Inflate(w.bytes(), data.size()), data);
}

// Dynamic blocks whose codes go up to 15 bits, so that both tables need sub-tables, and whose
// short codes pair up as double literals.
BlockCode ChainCode(std::mt19937* rng, std::vector<int>* literals) {
  BlockCode c;
  c.lit_lens.assign(286, 0);
  // 13 literals with lengths 1..13, end of block 14, two length codes 15: Kraft sum exactly 1.
  std::vector<int> pool(256);
  for (int i = 0; i < 256; ++i) pool[i] = i;
  std::shuffle(pool.begin(), pool.end(), *rng);
  literals->assign(pool.begin(), pool.begin() + 13);
  for (int k = 0; k < 13; ++k) c.lit_lens[(*literals)[k]] = k + 1;
  c.lit_lens[256] = 14;
  c.lit_lens[257] = 15;  // length 3
  c.lit_lens[285] = 15;  // length 258
  // Distance codes 0..15 with lengths 1..15, 15: also complete.
  c.dist_lens.assign(30, 0);
  for (int k = 0; k < 15; ++k) c.dist_lens[k] = k + 1;
  c.dist_lens[15] = 15;
  c.lit_codes = CanonicalCodes(c.lit_lens);
  c.dist_codes = CanonicalCodes(c.dist_lens);
  return c;
}

TEST(ZlibInflate, DynamicHuffmanLongCodes) {
  for (std::uint32_t seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(100 + seed);
    std::vector<int> literals;
    const BlockCode c = ChainCode(&rng, &literals);
    Bytes data;
    std::vector<Op> ops;
    // Only the symbols the code has: lengths 3 and 258, distance codes 0..15.
    while (data.size() < 5000 + 2000 * seed) {
      if (rng() % 3 != 0 || data.empty()) {
        // Skewed like the code: mostly the short literals.
        const int k = std::min<int>(12, static_cast<int>(std::log2(1 + rng() % 8192)) % 13);
        ops.push_back({literals[static_cast<size_t>(12 - k)], 0});
        data.push_back(static_cast<std::uint8_t>(ops.back().literal_or_len));
      } else {
        const int len = rng() % 2 ? 3 : 258;
        const int ds = static_cast<int>(rng() % 16);
        int dist = kDistBase[ds] + static_cast<int>(rng() % (1u << kDistExtra[ds]));
        if (dist > static_cast<int>(data.size())) continue;
        ops.push_back({len, dist});
        for (int j = 0; j < len; ++j) data.push_back(data[data.size() - static_cast<size_t>(dist)]);
      }
    }
    const Bytes stream = OneDynamicBlockStream(c, ops, data);
    EXPECT_EQ(Inflate(stream, data.size()), data) << "seed " << seed;
  }
}

// Runs body with the decoder's SIMD builds (where the CPU has them) and with the baseline builds:
// both must decode every stream the same.
template <typename Body>
void ForBothBuilds(Body body) {
  const bool simd = InflateSimdFlag().load();
  for (const bool use_simd : {simd, false}) {
    InflateSimdFlag() = use_simd;
    SCOPED_TRACE(use_simd ? "SIMD builds" : "baseline builds");
    body();
  }
  InflateSimdFlag() = simd;
}

// Decodes from and into heap buffers of exactly the stream's and the output's size, so that a
// read or write one byte outside them is a heap overflow the sanitizers report. Returns the
// bytes, or the error message in *error.
Bytes InflateExact(const Bytes& stream, size_t out_size, std::string* error) {
  std::unique_ptr<std::uint8_t[]> in(new std::uint8_t[std::max<size_t>(stream.size(), 1)]);
  if (!stream.empty()) std::memcpy(in.get(), stream.data(), stream.size());
  std::unique_ptr<std::uint8_t[]> out(new std::uint8_t[std::max<size_t>(out_size, 1)]);
  error->clear();
  try {
    ZlibInflate(in.get(), stream.size(), out.get(), out_size);
  } catch (const InflateError& e) {
    *error = e.what();
    return {};
  }
  return Bytes(out.get(), out.get() + out_size);
}

// A complete literal/length code: distinct random literals with the given short code lengths,
// then, in the Kraft space they leave (which must be 2^-k), end of block at k + 1, length 3 at
// k + 2, one more literal at each of k + 3 .. 15, and length 258 at 15. Distances:
// codes 0..15 at lengths 1..15, 15.
BlockCode ShortLiteralCode(const std::vector<int>& short_lens, std::mt19937* rng,
                           std::vector<int>* literals) {
  BlockCode c;
  c.lit_lens.assign(286, 0);
  std::vector<int> pool(256);
  for (int i = 0; i < 256; ++i) pool[i] = i;
  std::shuffle(pool.begin(), pool.end(), *rng);
  literals->clear();
  std::uint32_t used = 0;  // Kraft sum in units of 2^-15
  for (size_t k = 0; k < short_lens.size(); ++k) {
    c.lit_lens[pool[k]] = short_lens[k];
    literals->push_back(pool[k]);
    used += 1u << (15 - short_lens[k]);
  }
  int k = 0;
  while ((1u << 15) - used < (1u << (15 - k))) ++k;
  EXPECT_EQ((1u << 15) - used, 1u << (15 - k)) << "short lengths must leave a power of two";
  c.lit_lens[256] = k + 1;
  c.lit_lens[257] = k + 2;
  size_t next = short_lens.size();
  for (int len = k + 3; len <= 15; ++len) {
    c.lit_lens[pool[next]] = len;
    literals->push_back(pool[next++]);
  }
  c.lit_lens[285] = 15;
  c.dist_lens.assign(30, 0);
  for (int d = 0; d < 15; ++d) c.dist_lens[d] = d + 1;
  c.dist_lens[15] = 15;
  std::uint32_t kraft = 0;
  for (int l : c.lit_lens) kraft += l == 0 ? 0 : 1u << (15 - l);
  EXPECT_EQ(kraft, 1u << 15) << "literal/length code not complete";
  c.lit_codes = CanonicalCodes(c.lit_lens);
  c.dist_codes = CanonicalCodes(c.dist_lens);
  return c;
}

// A stream of one dynamic block with code c: mostly the short literals (literals[0, n_short)),
// sometimes a long one (sub-table codes), now and then a match of length 3 or 258 at distance
// 1..16 or far back when `matches`.
Bytes ShortLiteralStream(const BlockCode& c, const std::vector<int>& literals, size_t n_short,
                         size_t size, bool matches, std::mt19937* rng, Bytes* data) {
  std::vector<Op> ops;
  data->clear();
  while (data->size() < size) {
    const std::uint32_t r = (*rng)() % 100;
    if (matches && r < 3 && !data->empty()) {
      const int len = (*rng)() % 2 ? 3 : 258;
      const int ds = static_cast<int>((*rng)() % 16);
      const int dist = kDistBase[ds] + static_cast<int>((*rng)() % (1u << kDistExtra[ds]));
      if (dist > static_cast<int>(data->size())) continue;
      ops.push_back({len, dist});
      for (int j = 0; j < len; ++j)
        data->push_back((*data)[data->size() - static_cast<size_t>(dist)]);
      continue;
    }
    const size_t pick =
        r < 90 ? (*rng)() % n_short : n_short + (*rng)() % (literals.size() - n_short);
    ops.push_back({literals[pick], 0});
    data->push_back(static_cast<std::uint8_t>(literals[pick]));
  }
  return OneDynamicBlockStream(c, ops, *data);
}

// The short-code shapes the multi-literal root slots are built for: three literals per slot
// (1 + 2 + 3 bits, 2 + 2 + 2, 3 + 3 + 3), pairs but no triples (4 and 5 bits: 4 + 4 + 4 > 11),
// and mixes where a slot's literals have different lengths.
const std::vector<std::vector<int>>& ShortLengthSets() {
  static const std::vector<std::vector<int>> sets = {
      {1, 2, 3, 4, 5, 6},      {2, 2, 2},
      {3, 3, 3, 3, 3, 3, 3},   std::vector<int>(15, 4),
      std::vector<int>(31, 5), {2, 3, 3, 4, 4, 4, 5, 5, 5, 5, 6, 6, 6, 6, 6, 6, 6, 6},
  };
  return sets;
}

TEST(ZlibInflate, MultiLiteralSlots) {
  // Up to three literals per root slot, in both builds of the slot builder and the fast loop,
  // with and without matches, plus long literal codes from sub-tables in between.
  std::mt19937 rng(77);
  for (const auto& short_lens : ShortLengthSets()) {
    for (const bool matches : {false, true}) {
      std::vector<int> literals;
      const BlockCode c = ShortLiteralCode(short_lens, &rng, &literals);
      Bytes data;
      const Bytes s =
          ShortLiteralStream(c, literals, short_lens.size(), 20000, matches, &rng, &data);
      ForBothBuilds([&] {
        std::string error;
        EXPECT_EQ(InflateExact(s, data.size(), &error), data)
            << "lengths from " << short_lens[0] << " matches " << matches << ": " << error;
      });
    }
  }
}

TEST(ZlibInflate, MatchesEndingAtTheOutputEnd) {
  // Overlapping and plain copies at every distance 1..16 (and 17, 40), of many lengths, where the
  // match is the very last thing (careful path, exact bounds) and where literals follow it (the
  // fast loop's chunked copies, which overshoot into the margin).
  std::mt19937 rng(5);
  for (const size_t tail : {size_t{0}, size_t{600}}) {
    for (int dist = 1; dist <= 18; ++dist) {
      const int d = dist <= 16 ? dist : dist == 17 ? 17 : 40;
      for (const int len : {3, 4, 7, 8, 9, 15, 16, 17, 31, 32, 33, 100, 257, 258}) {
        Bytes data;
        std::vector<Op> ops;
        for (int i = 0; i < 400; ++i) {
          ops.push_back({static_cast<int>(rng() % 256), 0});
          data.push_back(static_cast<std::uint8_t>(ops.back().literal_or_len));
        }
        ops.push_back({len, d});
        for (int j = 0; j < len; ++j) data.push_back(data[data.size() - static_cast<size_t>(d)]);
        for (size_t i = 0; i < tail; ++i) {
          ops.push_back({static_cast<int>(rng() % 256), 0});
          data.push_back(static_cast<std::uint8_t>(ops.back().literal_or_len));
        }
        BitWriter w;
        PutHeader(&w);
        w.Put(1, 1);
        w.Put(1, 2);
        PutOps(ops, FixedCode(), &w);
        PutTrailer(data, &w);
        ForBothBuilds([&] {
          std::string error;
          EXPECT_EQ(InflateExact(w.bytes(), data.size(), &error), data)
              << "distance " << d << " length " << len << " tail " << tail << ": " << error;
        });
      }
    }
  }
}

TEST(ZlibInflate, EveryStreamEndOffset) {
  // The stream ends at every offset relative to the 8-byte refills and to the fast loop's input
  // margin: streams of 1..400 literals (3-bit codes: 8 per 3 bytes) in exact-size buffers.
  std::mt19937 rng(9);
  std::vector<int> literals;
  const BlockCode c = ShortLiteralCode({3, 3, 3, 3, 3, 3, 3}, &rng, &literals);
  for (size_t n = 1; n <= 400; n += (n < 120 ? 1 : 7)) {
    std::vector<Op> ops;
    Bytes data;
    for (size_t i = 0; i < n; ++i) {
      ops.push_back({literals[rng() % 7], 0});
      data.push_back(static_cast<std::uint8_t>(ops.back().literal_or_len));
    }
    const Bytes stream = OneDynamicBlockStream(c, ops, data);
    ForBothBuilds([&] {
      std::string error;
      EXPECT_EQ(InflateExact(stream, data.size(), &error), data) << n << ": " << error;
    });
  }
}

TEST(ZlibInflate, DynamicHuffmanFlatCodeWithRepeats) {
  // 256 nine-bit literals, 28 six-bit and 2 five-bit length symbols; 2 four-bit and 28 five-bit
  // distances: runs of equal lengths use code-length repeat code 16.
  BlockCode c;
  c.lit_lens.assign(286, 9);
  for (int s = 256; s < 286; ++s) c.lit_lens[s] = s < 258 ? 5 : 6;
  c.dist_lens.assign(30, 5);
  c.dist_lens[0] = c.dist_lens[1] = 4;
  c.lit_codes = CanonicalCodes(c.lit_lens);
  c.dist_codes = CanonicalCodes(c.dist_lens);
  std::mt19937 rng(7);
  Bytes data;
  BitWriter w;
  PutHeader(&w);
  for (int b = 0; b < 3; ++b) {
    const auto ops = RandomOps(&rng, data.size() + 30000, &data);
    w.Put(b == 2, 1);
    w.Put(2, 2);
    PutDynamicHeader(c, &w);
    PutOps(ops, c, &w);
  }
  PutTrailer(data, &w);
  EXPECT_EQ(Inflate(w.bytes(), data.size()), data);
}

TEST(ZlibInflate, SingleDistanceCodeAndNoDistanceCodes) {
  // zlib accepts an incomplete distance code of one one-bit code, and none at all.
  for (int variant = 0; variant < 2; ++variant) {
    BlockCode c;
    c.lit_lens.assign(258, 0);
    for (int s = 0; s < 256; ++s) c.lit_lens[s] = 9;
    c.lit_lens[256] = 2;  // 256 * 2^-9 + 2^-2 + 2^-2 = 1
    c.lit_lens[257] = 2;
    c.dist_lens.assign(1, variant == 0 ? 1 : 0);
    c.lit_codes = CanonicalCodes(c.lit_lens);
    c.dist_codes = CanonicalCodes(c.dist_lens);
    std::vector<Op> ops = {{'a', 0}, {'b', 0}};
    Bytes data = {'a', 'b'};
    if (variant == 0) {
      ops.push_back({3, 1});
      data.insert(data.end(), {'b', 'b', 'b'});
    }
    const Bytes stream = OneDynamicBlockStream(c, ops, data);
    EXPECT_EQ(Inflate(stream, data.size()), data) << variant;
  }
}

// The zlib stream inside a PNG written by cv::imencode (libpng + zlib).
Bytes IdatStream(const std::vector<unsigned char>& png) {
  Bytes z;
  size_t pos = 8;
  while (pos + 12 <= png.size()) {
    const std::uint32_t len = (std::uint32_t{png[pos]} << 24) |
                              (std::uint32_t{png[pos + 1]} << 16) |
                              (std::uint32_t{png[pos + 2]} << 8) | png[pos + 3];
    if (std::memcmp(&png[pos + 4], "IDAT", 4) == 0) {
      z.insert(z.end(), png.begin() + static_cast<std::ptrdiff_t>(pos + 8),
               png.begin() + static_cast<std::ptrdiff_t>(pos + 8 + len));
    }
    pos += 12 + len;
  }
  return z;
}

TEST(ZlibInflate, ZlibStreamsFromLibpng) {
  std::mt19937 rng(11);
  cv::Mat img(120, 333, CV_8UC1);
  for (int i = 0; i < img.rows; ++i) {
    for (int j = 0; j < img.cols; ++j) {
      img.at<std::uint8_t>(i, j) = static_cast<std::uint8_t>(rng() % 7 == 0 ? rng() : i + j / 8);
    }
  }
  for (int level = 0; level <= 9; ++level) {
    for (int strategy = 0; strategy <= 4; ++strategy) {
      std::vector<unsigned char> png;
      ASSERT_TRUE(
          cv::imencode(".png", img, png,
                       {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
      const Bytes z = IdatStream(png);
      Bytes out(static_cast<size_t>(img.rows) * (img.cols + 1));
      // The Adler-32 check inside proves the bytes; the PNG tests compare the pixels.
      EXPECT_EQ(ZlibInflate(z.data(), z.size(), out.data(), out.size()), z.size())
          << "level " << level << " strategy " << strategy;
    }
  }
}

// ----- checksums -------------------------------------------------------------------------------

TEST(Adler32, MatchesTheDefinition) {
  // Lengths around the 64-byte AVX2 blocks, the 32 KiB block groups and the SSE2/scalar tails,
  // in both builds.
  ForBothBuilds([] {
    std::mt19937 rng(5);
    for (size_t n : {0u, 1u, 15u, 16u, 17u, 63u, 64u, 65u, 100u, 127u, 128u, 5552u, 16384u, 16385u,
                     32767u, 32768u, 32831u, 100000u}) {
      for (int fill = 0; fill < 2; ++fill) {
        Bytes d(n);
        for (auto& x : d) x = fill ? 255 : static_cast<std::uint8_t>(rng());
        std::uint32_t a = 1, b = 0;
        for (std::uint8_t x : d) {
          a = (a + x) % 65521;
          b = (b + a) % 65521;
        }
        EXPECT_EQ(Adler32(d.data(), d.size()), (b << 16) | a) << n << " " << fill;
      }
    }
  });
  // All-255 worst case over a large run (lane overflow would show here).
  Bytes big(3 << 20, 255);
  std::uint64_t a = 1, b = 0;
  for (std::uint8_t x : big) {
    a = (a + x) % 65521;
    b = (b + a) % 65521;
  }
  EXPECT_EQ(Adler32(big.data(), big.size()), static_cast<std::uint32_t>((b << 16) | a));
  // Continuing from a previous value.
  EXPECT_EQ(Adler32(big.data() + 1000, big.size() - 1000, Adler32(big.data(), 1000)),
            Adler32(big.data(), big.size()));
}

// ----- bad streams -----------------------------------------------------------------------------

Bytes SmallFixedStream(Bytes* data) {
  std::mt19937 rng(21);
  BitWriter w;
  PutHeader(&w);
  w.Put(1, 1);
  w.Put(1, 2);
  PutOps(RandomOps(&rng, 3000, data), FixedCode(), &w);
  PutTrailer(*data, &w);
  return w.bytes();
}

TEST(ZlibInflateBad, Header) {
  Bytes data;
  Bytes s = SmallFixedStream(&data);
  Bytes b = s;
  b[0] = 0x79;  // CM 9
  EXPECT_NE(ErrorOf(b, data.size()).find("compression method"), std::string::npos);
  b = s;
  b[1] ^= 1;
  EXPECT_NE(ErrorOf(b, data.size()).find("header check"), std::string::npos);
  b = s;
  b[0] = 0x88;  // window 2^16: CINFO 8
  b[1] = 0x1c;  // 0x881c % 31 == 0
  EXPECT_NE(ErrorOf(b, data.size()).find("window"), std::string::npos);
  b = s;
  b[1] = 0x20;  // FDICT; 0x7820 is a multiple of 31
  ASSERT_EQ((0x78 * 256 + b[1]) % 31, 0);
  EXPECT_NE(ErrorOf(b, data.size()).find("dictionary"), std::string::npos);
  EXPECT_NE(ErrorOf({}, 0).find("truncated"), std::string::npos);
  EXPECT_NE(ErrorOf({0x78}, 0).find("truncated"), std::string::npos);
}

TEST(ZlibInflateBad, TrailerAndSizes) {
  Bytes data;
  const Bytes s = SmallFixedStream(&data);
  EXPECT_EQ(Inflate(s, data.size()), data);
  Bytes b = s;
  b.back() ^= 0x40;
  EXPECT_NE(ErrorOf(b, data.size()).find("Adler-32"), std::string::npos);
  EXPECT_NE(ErrorOf(s, data.size() + 1).find("too little data"), std::string::npos);
  EXPECT_NE(ErrorOf(s, data.size() - 1).find("more data"), std::string::npos);
  EXPECT_NE(ErrorOf(s, 0).find("more data"), std::string::npos);
  // Truncated anywhere: always an error, and one that says so when the data simply stops.
  for (size_t n = 0; n < s.size(); ++n) {
    const std::string e =
        ErrorOf(Bytes(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n)), data.size());
    EXPECT_NE(e.find("truncated"), std::string::npos) << n << ": " << e;
  }
}

TEST(ZlibInflateBad, TruncatedMultiLiteralStreams) {
  // Cut at every byte: always an error, never a read past the end (exact-size buffers), in both
  // builds; for short codes (triples per slot) with matches and sub-table codes.
  std::mt19937 rng(13);
  for (const auto& short_lens : {std::vector<int>{2, 2, 2}, std::vector<int>(31, 5)}) {
    std::vector<int> literals;
    const BlockCode c = ShortLiteralCode(short_lens, &rng, &literals);
    Bytes data;
    const Bytes s = ShortLiteralStream(c, literals, short_lens.size(), 1500, true, &rng, &data);
    // Inside the block header a cut may first show as a bad code (the missing bits read as
    // zeros); after it, as truncation.
    BitWriter header;
    PutHeader(&header);
    header.Put(0, 3);
    PutDynamicHeader(c, &header);
    ForBothBuilds([&] {
      for (size_t n = 0; n < s.size(); ++n) {
        std::string error;
        InflateExact(Bytes(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n)), data.size(),
                     &error);
        EXPECT_FALSE(error.empty()) << n;
        if (n >= header.bytes().size()) {
          EXPECT_NE(error.find("truncated"), std::string::npos) << n << ": " << error;
        }
      }
    });
  }
}

TEST(ZlibInflateBad, Blocks) {
  // Block type 3.
  BitWriter w;
  PutHeader(&w);
  w.Put(1, 1);
  w.Put(3, 2);
  w.Put(0, 32);
  EXPECT_NE(ErrorOf(w.bytes(), 10).find("block type"), std::string::npos);
  // Stored length check.
  BitWriter st;
  PutHeader(&st);
  st.Put(1, 3);
  st.Align();
  st.Put(5, 16);
  st.Put(0x1234, 16);
  st.Put(0, 32);
  st.Put(0, 32);
  EXPECT_NE(ErrorOf(st.bytes(), 5).find("length check"), std::string::npos);
  // A match before any output, and one farther back than the output so far.
  for (int dist : {1, 4}) {
    BitWriter m;
    PutHeader(&m);
    m.Put(1, 1);
    m.Put(1, 2);
    std::vector<Op> ops;
    if (dist == 4) ops = {{'x', 0}, {'y', 0}, {'z', 0}};
    ops.push_back({5, dist});
    PutOps(ops, FixedCode(), &m);
    m.Put(0, 32);
    EXPECT_NE(ErrorOf(m.bytes(), 100).find("too far back"), std::string::npos) << dist;
  }
  // Literal/length symbols 286, 287 and distance symbols 30, 31 of the fixed code.
  const BlockCode f = FixedCode();
  for (int sym : {286, 287}) {
    BitWriter m;
    PutHeader(&m);
    m.Put(1, 1);
    m.Put(1, 2);
    m.PutCode(f.lit_codes[sym], f.lit_lens[sym]);
    m.Put(0, 32);
    EXPECT_NE(ErrorOf(m.bytes(), 100).find("invalid literal/length code"), std::string::npos);
  }
  for (int sym : {30, 31}) {
    BitWriter m;
    PutHeader(&m);
    m.Put(1, 1);
    m.Put(1, 2);
    m.PutCode(f.lit_codes['a'], f.lit_lens['a']);
    m.PutCode(f.lit_codes[257], f.lit_lens[257]);
    m.PutCode(f.dist_codes[sym], 5);
    m.Put(0, 32);
    EXPECT_NE(ErrorOf(m.bytes(), 100).find("invalid distance code"), std::string::npos);
  }
}

// A dynamic header with the given lit/len and distance code lengths, then end-of-block attempts.
std::string DynamicError(const std::vector<int>& lit_lens, const std::vector<int>& dist_lens) {
  BlockCode c;
  c.lit_lens = lit_lens;
  c.dist_lens = dist_lens;
  BitWriter w;
  PutHeader(&w);
  w.Put(1, 1);
  w.Put(2, 2);
  PutDynamicHeader(c, &w);
  w.Put(0, 32);
  w.Put(0, 32);
  return ErrorOf(w.bytes(), 10);
}

TEST(ZlibInflateBad, DynamicCodes) {
  std::vector<int> lit(257, 0), dist(1, 1);
  lit[256] = 1;
  lit[0] = 1;
  lit[1] = 1;  // three one-bit codes
  EXPECT_NE(DynamicError(lit, dist).find("over-subscribed literal/length"), std::string::npos);
  lit[1] = 2;  // 1/2 + 1/2 + 1/4
  EXPECT_NE(DynamicError(lit, dist).find("over-subscribed"), std::string::npos);
  lit[1] = 0;
  lit[0] = 2;  // 1/2 + 1/4: incomplete with a 2-bit code
  EXPECT_NE(DynamicError(lit, dist).find("incomplete literal/length"), std::string::npos);
  lit[0] = 1;                       // complete
  std::vector<int> d2 = {2, 2, 2};  // incomplete distance code
  EXPECT_NE(DynamicError(lit, d2).find("incomplete distance"), std::string::npos);
  d2 = {1, 1, 1};
  EXPECT_NE(DynamicError(lit, d2).find("over-subscribed distance"), std::string::npos);
  std::vector<int> no_end(257, 0);
  no_end[0] = no_end[1] = 1;
  EXPECT_NE(DynamicError(no_end, dist).find("end-of-block"), std::string::npos);
  // HLIT 287 (more than 286).
  BitWriter w;
  PutHeader(&w);
  w.Put(1, 1);
  w.Put(2, 2);
  w.Put(30, 5);
  w.Put(0, 5);
  w.Put(15, 4);
  w.Put(0, 32);
  w.Put(0, 32);
  EXPECT_NE(ErrorOf(w.bytes(), 10).find("too many"), std::string::npos);
  // A repeat code 16 first, and a repeat running past the last length.
  for (int variant = 0; variant < 2; ++variant) {
    BitWriter r;
    PutHeader(&r);
    r.Put(1, 1);
    r.Put(2, 2);
    r.Put(0, 5);  // 257 lit/len
    r.Put(0, 5);  // 1 distance
    r.Put(15, 4);
    std::vector<int> cl_lens(19);
    for (int s = 0; s < 19; ++s) cl_lens[s] = s < 13 ? 4 : 5;
    const auto cl_codes = CanonicalCodes(cl_lens);
    const int order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
    for (int k = 0; k < 19; ++k) r.Put(static_cast<std::uint32_t>(cl_lens[order[k]]), 3);
    if (variant == 0) {
      r.PutCode(cl_codes[16], cl_lens[16]);
      r.Put(0, 2);
    } else {
      r.PutCode(cl_codes[18], cl_lens[18]);
      r.Put(127, 7);  // 138 zeros
      r.PutCode(cl_codes[18], cl_lens[18]);
      r.Put(127, 7);  // 276 > 258
    }
    r.Put(0, 32);
    r.Put(0, 32);
    const std::string e = ErrorOf(r.bytes(), 10);
    EXPECT_NE(e.find("repeat"), std::string::npos) << e;
  }
}

// Mutated streams: an error or a full, checked decode; never a crash or an out-of-bounds access
// (run under AddressSanitizer to see the latter).
TEST(ZlibInflateBad, MutatedStreamsNeverCrash) {
  std::vector<std::pair<Bytes, size_t>> streams;
  Bytes data;
  streams.push_back({SmallFixedStream(&data), data.size()});
  {
    std::mt19937 rng(31);
    std::vector<int> literals;
    const BlockCode c = ChainCode(&rng, &literals);
    std::vector<Op> ops;
    Bytes d;
    for (int i = 0; i < 2000; ++i) {
      ops.push_back({literals[rng() % 13], 0});
      d.push_back(static_cast<std::uint8_t>(ops.back().literal_or_len));
    }
    const Bytes stream = OneDynamicBlockStream(c, ops, d);
    streams.push_back({stream, d.size()});
  }
  {
    cv::Mat img(40, 97, CV_8UC1);
    cv::randu(img, 0, 40);
    std::vector<unsigned char> png;
    ASSERT_TRUE(cv::imencode(".png", img, png));
    streams.push_back({IdatStream(png), 40 * 98});
  }
  std::mt19937 rng(1234);
  int errors = 0, decoded = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    const auto& [original, out_size] = streams[static_cast<size_t>(trial) % streams.size()];
    Bytes s = original;
    const int mutations = 1 + static_cast<int>(rng() % 3);
    for (int m = 0; m < mutations; ++m) {
      const size_t at = rng() % s.size();
      switch (rng() % 4) {
        case 0:
          s[at] = static_cast<std::uint8_t>(s[at] ^ (1u << (rng() % 8)));
          break;
        case 1:
          s[at] = static_cast<std::uint8_t>(rng());
          break;
        case 2:
          s.resize(at);
          break;
        default:
          s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(rng()));
      }
      if (s.empty()) break;
    }
    // Exact-size buffer, so that any write outside it is a heap overflow a sanitizer sees.
    std::unique_ptr<std::uint8_t[]> out(new std::uint8_t[out_size]);
    try {
      ZlibInflate(s.data(), s.size(), out.get(), out_size);
      ++decoded;
    } catch (const InflateError& e) {
      EXPECT_GT(std::strlen(e.what()), 5u);
      ++errors;
    }
  }
  EXPECT_GT(errors, 5000);  // nearly all mutations are caught (Adler-32 at the latest)
  EXPECT_EQ(errors + decoded, 6000);
}

}  // namespace
}  // namespace threedro::core
