#include "core/io/zlib_inflate.hpp"

#include <algorithm>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace threedro::core {
namespace {

// ----- decoding tables ------------------------------------------------------------------------
// One 32-bit entry per table slot:
//   bits 0-7    length in bits of the code (or, for a double literal, of both codes)
//   bits 8-23   literal byte(s) (the first in bits 8-15), base length/distance, sub-table offset
//   bits 24-31  kind: 1 or 2 for one or two literals (so that a literal is e < 3 << 24 and the
//               output advances by e >> 24), else one of the flags below, with the extra-bit
//               count (length/distance) or the sub-table index bits in bits 24-27
constexpr std::uint32_t kLiteralLimit = 3u << 24;
constexpr std::uint32_t kBase = 0x10u << 24;  // a length (lit/len table) or a distance
constexpr std::uint32_t kEnd = 0x20u << 24;   // end of block
constexpr std::uint32_t kLink = 0x40u << 24;  // codes longer than the root bits: go to a sub-table
constexpr std::uint32_t kInvalid = 0x80u << 24;  // no valid code reaches this slot

inline bool IsLiteral(std::uint32_t e) { return e < kLiteralLimit; }
inline std::uint32_t CodeBits(std::uint32_t e) { return e & 0xff; }
inline std::uint32_t Value(std::uint32_t e) { return (e >> 8) & 0xffff; }
inline std::uint32_t Nibble(std::uint32_t e) { return (e >> 24) & 15; }
inline std::uint32_t Literal(std::uint32_t symbol) { return (1u << 24) | (symbol << 8); }
inline std::uint32_t BaseEntry(std::uint32_t base, std::uint32_t extra) {
  return kBase | (extra << 24) | (base << 8);
}

constexpr int kMaxCodeBits = 15;
constexpr int kLitRootBits = 11;  // 8 KiB root table: L1-resident, most codes resolve in one load
constexpr int kDistRootBits = 8;  // distances are rare in our data: a small table is cheap to build
constexpr int kCodeLenRootBits = 7;  // code-length codes are at most 7 bits: no sub-tables
constexpr std::uint32_t kLitMask = (1u << kLitRootBits) - 1;
constexpr std::uint32_t kDistMask = (1u << kDistRootBits) - 1;
// Root table plus, at worst, one sub-table of the widest kind per symbol.
constexpr std::size_t kLitTableSize = (1u << kLitRootBits) + 288 * (1u << (15 - kLitRootBits));
constexpr std::size_t kDistTableSize = (1u << kDistRootBits) + 32 * (1u << (15 - kDistRootBits));
constexpr std::size_t kCodeLenTableSize = 1u << kCodeLenRootBits;

// RFC 1951 section 3.2.5.
constexpr std::uint16_t kLengthBase[29] = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                           15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                           67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::uint8_t kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                           2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr std::uint16_t kDistBase[30] = {
    1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
    193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::uint8_t kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                         6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
// Order in which the code-length code lengths are sent (RFC 1951 section 3.2.7).
constexpr std::uint8_t kCodeLenOrder[19] = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                            11, 4,  12, 3, 13, 2, 14, 1, 15};

enum class Alphabet { kLitLen, kDist, kCodeLen };

// The table entry of a symbol, without its code length.
std::uint32_t SymbolEntry(Alphabet alphabet, int sym) {
  switch (alphabet) {
    case Alphabet::kLitLen:
      if (sym < 256) return Literal(static_cast<std::uint32_t>(sym));
      if (sym == 256) return kEnd;
      if (sym <= 285) return BaseEntry(kLengthBase[sym - 257], kLengthExtra[sym - 257]);
      return kInvalid;  // 286 and 287 take part in the fixed code but are invalid
    case Alphabet::kDist:
      if (sym < 30) return BaseEntry(kDistBase[sym], kDistExtra[sym]);
      return kInvalid;  // 30 and 31 likewise
    case Alphabet::kCodeLen:
      return Literal(static_cast<std::uint32_t>(sym));
  }
  return kInvalid;
}

constexpr std::uint8_t ReverseByte(std::uint8_t b) {
  std::uint8_t r = 0;
  for (int k = 0; k < 8; ++k) r = static_cast<std::uint8_t>(r | (((b >> k) & 1) << (7 - k)));
  return r;
}

struct ReverseTable {
  std::uint8_t r[256];
  constexpr ReverseTable() : r() {
    for (int i = 0; i < 256; ++i) r[i] = ReverseByte(static_cast<std::uint8_t>(i));
  }
};
constexpr ReverseTable kReverse;

// The `bits` low bits of code in reverse order.
std::uint32_t Reverse(std::uint32_t code, int bits) {
  const std::uint32_t r16 =
      (static_cast<std::uint32_t>(kReverse.r[code & 0xff]) << 8) | kReverse.r[(code >> 8) & 0xff];
  return r16 >> (16 - bits);
}

// dst[0, n) = src[0, n) for n a power of two (tables are small: a plain vector loop, no library
// call).
void CopyEntries(const std::uint32_t* src, std::uint32_t* dst, std::size_t n) {
#if defined(__SSE2__)
  if (n >= 4) {
    for (std::size_t i = 0; i < n; i += 4) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i),
                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i)));
    }
    return;
  }
#endif
  std::memcpy(dst, src, n * sizeof(std::uint32_t));
}

// Merges two literals into one root slot wherever both codes fit in the root bits. For a
// literal whose code c1 is len1 bits long, the slots c1 + (j << len1) are those whose next bits
// j start with the second code; single[j] is that code's entry if it is at most
// kLitRootBits - len1 bits long. `single` is the root table before pairing (pairs go to table).
void PairLiterals(const std::uint8_t* lens, const std::uint16_t* sorted, const std::uint32_t* rev,
                  int num_codes, const std::uint32_t* single, std::uint32_t* table) {
  // What a slot's second literal adds to the pair entry: its byte (bits 16-23) and its length;
  // 0xff, which no pair accepts, where the slot does not start with a literal code.
  std::uint32_t second[1u << kLitRootBits];
  for (std::uint32_t j = 0; j < (1u << kLitRootBits); ++j) {
    const std::uint32_t e = single[j];
    second[j] = IsLiteral(e) ? ((e & 0xff00u) << 8) | CodeBits(e) : 0xffu;
  }
  for (int k = 0; k < num_codes; ++k) {
    const std::uint32_t s1 = sorted[k];
    const std::uint32_t len1 = lens[s1];
    if (len1 >= kLitRootBits) break;
    if (s1 >= 256) continue;
    const std::uint32_t rest = kLitRootBits - len1;
    const std::uint32_t first = (2u << 24) | (s1 << 8) | len1;
    for (std::uint32_t j = 0; j < (1u << rest); ++j) {
      const std::uint32_t p = second[j];
      if ((p & 0xff) <= rest) table[rev[k] | (j << len1)] = first + p;
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define THREEDRO_PAIR_AVX2 1
// PairLiterals slot by slot, eight at a time: table[i] = the pair of single[i] and the literal
// that starts at bit len1 of i (single[i >> len1]) where both fit in the root bits, else
// single[i]. The second literal's contribution is precomputed per slot as in PairLiterals.
__attribute__((target("avx2"))) void PairSlotsAvx2(const std::uint32_t* single,
                                                   std::uint32_t* table) {
  constexpr int kSlots = 1 << kLitRootBits;
  alignas(32) std::uint32_t second[kSlots];
  const __m256i one = _mm256_set1_epi32(1), low = _mm256_set1_epi32(0xff);
  const __m256i byte1 = _mm256_set1_epi32(0xff00);
  for (int j = 0; j < kSlots; j += 8) {
    const __m256i e = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(single + j));
    const __m256i literal = _mm256_cmpeq_epi32(_mm256_srli_epi32(e, 24), one);
    const __m256i p =
        _mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(e, byte1), 8), _mm256_and_si256(e, low));
    _mm256_store_si256(reinterpret_cast<__m256i*>(second + j), _mm256_blendv_epi8(low, p, literal));
  }
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i limit = _mm256_set1_epi32(kLitRootBits + 1), top = _mm256_set1_epi32(1 << 24);
  for (int i = 0; i < kSlots; i += 8) {
    const __m256i e = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(single + i));
    const __m256i len1 = _mm256_and_si256(e, low);
    const __m256i index = _mm256_srlv_epi32(_mm256_add_epi32(_mm256_set1_epi32(i), lane), len1);
    const __m256i p = _mm256_i32gather_epi32(reinterpret_cast<const int*>(second), index, 4);
    const __m256i fits =
        _mm256_cmpgt_epi32(limit, _mm256_add_epi32(len1, _mm256_and_si256(p, low)));
    const __m256i ok = _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_srli_epi32(e, 24), one), fits);
    const __m256i pair = _mm256_add_epi32(_mm256_add_epi32(e, top), p);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(table + i), _mm256_blendv_epi8(e, pair, ok));
  }
}
#endif

// Builds the decoding table of the canonical Huffman code with code lengths lens[0, n): a root
// table indexed by the next root_bits stream bits (DEFLATE sends codes most significant bit
// first, so the index is the bit-reversed code), and sub-tables for longer codes. Rejects
// over-subscribed codes, and incomplete ones except where zlib accepts them too (no code at all,
// or a single one-bit code, for literal/length and distance codes).
void BuildTable(const std::uint8_t* lens, int n, Alphabet alphabet, int root_bits,
                std::uint32_t* table, std::size_t capacity, const char* what,
                bool pair_literals = false) {
  int count[kMaxCodeBits + 1] = {0};
  for (int s = 0; s < n; ++s) ++count[lens[s]];
  count[0] = 0;
  int left = 1, max_len = 0;
  for (int len = 1; len <= kMaxCodeBits; ++len) {
    left = 2 * left - count[len];
    if (left < 0) throw InflateError(std::string("over-subscribed ") + what + " code");
    if (count[len] != 0) max_len = len;
  }
  if (root_bits < 1 || root_bits > kLitRootBits) throw InflateError("root table size");
  const std::size_t root_size = std::size_t{1} << root_bits;
  if (left > 0 && (alphabet == Alphabet::kCodeLen || max_len > 1)) {
    throw InflateError(std::string("incomplete ") + what + " code");
  }
  // Symbols in canonical order (by length, then symbol), and their codes.
  int offset[kMaxCodeBits + 2] = {0};
  for (int len = 1; len <= kMaxCodeBits; ++len) offset[len + 1] = offset[len] + count[len];
  std::uint16_t sorted[288];
  for (int s = 0; s < n; ++s) {
    if (lens[s] != 0) sorted[offset[lens[s]]++] = static_cast<std::uint16_t>(s);
  }
  const int num_codes = offset[kMaxCodeBits];  // offsets have advanced to the next length's start
  std::uint32_t next_code[kMaxCodeBits + 1] = {0};
  std::uint32_t code = 0;
  for (int len = 1; len <= kMaxCodeBits; ++len) {
    code = (code + static_cast<std::uint32_t>(count[len - 1])) << 1;
    next_code[len] = code;
  }
  std::uint8_t sub_bits[1u << kLitRootBits];
  if (max_len > root_bits) std::memset(sub_bits, 0, root_size);
  std::uint32_t rev[288];
  for (int k = 0; k < num_codes; ++k) {
    const int len = lens[sorted[k]];
    rev[k] = Reverse(next_code[len]++, len);
    if (len > root_bits) {
      std::uint8_t& w = sub_bits[rev[k] & (root_size - 1)];
      w = std::max<std::uint8_t>(w, static_cast<std::uint8_t>(len - root_bits));
    }
  }
  // The root table by doubling: after step len, root[0, 2^len) decodes every code of at most len
  // bits (a code of length l < len repeats every 2^l slots). Slots no such code reaches hold
  // kInvalid until a longer code's sub-table link replaces them.
  std::uint32_t single[1u << kLitRootBits];
  std::uint32_t* const root = pair_literals ? single : table;
  root[0] = kInvalid;
  int k = 0;
  for (int len = 1; len <= root_bits; ++len) {
    const std::size_t half = std::size_t{1} << (len - 1);
    CopyEntries(root, root + half, half);
    for (; k < num_codes && lens[sorted[k]] == len; ++k) {
      root[rev[k]] = SymbolEntry(alphabet, sorted[k]) | static_cast<std::uint32_t>(len);
    }
  }
  if (pair_literals) {
#if defined(THREEDRO_PAIR_AVX2)
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if (avx2) {
      PairSlotsAvx2(single, table);
    } else
#endif
    {
      CopyEntries(single, table, root_size);
      PairLiterals(lens, sorted, rev, num_codes, single, table);
    }
  }
  if (max_len <= root_bits) return;
  // Codes sharing a root prefix are consecutive in canonical order (their left-aligned values
  // increase), so each prefix gets its sub-table when its first long code comes up.
  std::size_t next_free = root_size;
  std::uint32_t prefix = ~0u, sub_offset = 0, width = 0;
  for (int k = 0; k < num_codes; ++k) {
    const int s = sorted[k];
    const int len = lens[s];
    if (len <= root_bits) continue;
    const std::uint32_t p = rev[k] & static_cast<std::uint32_t>(root_size - 1);
    if (p != prefix) {
      prefix = p;
      width = sub_bits[p];
      sub_offset = static_cast<std::uint32_t>(next_free);
      next_free += std::size_t{1} << width;
      if (next_free > capacity) throw InflateError(std::string("invalid ") + what + " code");
      table[p] = kLink | (width << 24) | (sub_offset << 8) | static_cast<std::uint32_t>(root_bits);
    }
    const std::uint32_t e = SymbolEntry(alphabet, s) | static_cast<std::uint32_t>(len);
    for (std::size_t i = rev[k] >> root_bits; i < (std::size_t{1} << width);
         i += std::size_t{1} << (len - root_bits)) {
      table[sub_offset + i] = e;
    }
  }
}

struct FixedTables {
  std::uint32_t lit[kLitTableSize];
  std::uint32_t dist[kDistTableSize];
  FixedTables() {
    std::uint8_t lens[288];
    for (int s = 0; s < 288; ++s) lens[s] = s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8;
    BuildTable(lens, 288, Alphabet::kLitLen, kLitRootBits, lit, kLitTableSize, "fixed literal",
               true);
    for (int s = 0; s < 32; ++s) lens[s] = 5;
    BuildTable(lens, 32, Alphabet::kDist, kDistRootBits, dist, kDistTableSize, "fixed distance");
  }
};

const FixedTables& Fixed() {
  static const FixedTables tables;
  return tables;
}

// ----- bit input ------------------------------------------------------------------------------

inline std::uint64_t Load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;
}

// Writes the low byte of v to p[0] and the next to p[1].
inline void Store16(std::uint8_t* p, std::uint32_t v) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = ((v & 0xff) << 8) | ((v >> 8) & 0xff);
#endif
  const auto v16 = static_cast<std::uint16_t>(v);
  std::memcpy(p, &v16, sizeof v16);
}

inline std::uint32_t LowBits(std::uint64_t v, std::uint32_t n) {
  return static_cast<std::uint32_t>(v) & ((1u << n) - 1);
}

// Room the fast loop needs in the output per round: five table slots of up to two literals,
// one match of up to 258 bytes and the 16-byte overshoot of the chunked copy.
constexpr std::ptrdiff_t kFastOutMargin = 10 + 258 + 16;
// Input the fast loop needs per round: two unaligned 8-byte refills of up to 7 bytes each.
constexpr std::ptrdiff_t kFastInMargin = 16;

const char kTruncated[] = "truncated (the compressed data ends early)";

// The state the fast loop runs on (copied to locals so that it stays in registers).
struct FastState {
  const std::uint8_t* in;
  const std::uint8_t* in_end;
  std::uint64_t bitbuf;
  std::uint32_t bitcount;
  std::uint8_t* out;
  std::uint8_t* out_begin;
  std::uint8_t* out_end;
};

enum class FastStop { kMargin, kEndOfBlock, kBadLitLen, kBadDistance, kTooFarBack };

// Decodes while at least kFastInMargin input and kFastOutMargin output bytes remain; returns why
// it stopped (it does not throw: exceptions do not unwind through the target clones). No bound
// checks beyond that are needed: each round reads at most 16 input bytes and writes at most
// kFastOutMargin output bytes. Built twice on x86-64 Linux (with BMI2 shifts, and baseline), picked
// at load time.
#if defined(__x86_64__) && defined(__linux__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=haswell", "default")))
#endif
FastStop
FastRounds(FastState* state, const std::uint32_t* lit, const std::uint32_t* dist) {
  const std::uint8_t* in = state->in;
  // The caller guarantees both margins at the start, so these stay inside the buffers.
  const std::uint8_t* const in_limit = state->in_end - kFastInMargin;
  std::uint64_t b = state->bitbuf;
  // Only the low 6 bits of n count the bits in b: literal slots are subtracted whole (their low
  // byte is the code length), which leaves garbage above bit 7 but the low byte exact.
  std::uint32_t n = state->bitcount;
  std::uint8_t* out = state->out;
  std::uint8_t* const out_begin = state->out_begin;
  std::uint8_t* const out_limit = state->out_end - kFastOutMargin;
  FastStop stop = FastStop::kMargin;
  do {
    b |= Load64(in) << (n & 63);
    in += (~n & 63) >> 3;
    n |= 56;
    // Up to five root literal slots (at most 11 bits each) fit in the 56 bits.
    std::uint32_t e = lit[b & kLitMask];
#define THREEDRO_INFLATE_LITERAL \
  Store16(out, e >> 8);          \
  out += e >> 24;                \
  b >>= CodeBits(e);             \
  n -= e;                        \
  e = lit[b & kLitMask];
    if (IsLiteral(e)) {
      THREEDRO_INFLATE_LITERAL
      if (IsLiteral(e)) {
        THREEDRO_INFLATE_LITERAL
        if (IsLiteral(e)) {
          THREEDRO_INFLATE_LITERAL
          if (IsLiteral(e)) {
            THREEDRO_INFLATE_LITERAL
            if (IsLiteral(e)) {
              Store16(out, e >> 8);
              out += e >> 24;
              b >>= CodeBits(e);
              n -= e;
              continue;
            }
          }
        }
      }
    }
#undef THREEDRO_INFLATE_LITERAL
    // A length and distance take up to 15 + 5 + 15 + 13 = 48 bits.
    if ((n & 63) < 48) {
      b |= Load64(in) << (n & 63);
      in += (~n & 63) >> 3;
      n |= 56;
    }
    if (e & kLink) e = lit[Value(e) + LowBits(b >> kLitRootBits, Nibble(e))];
    if (IsLiteral(e)) {  // a long literal code, from a sub-table: always one literal
      *out++ = static_cast<std::uint8_t>(e >> 8);
      b >>= CodeBits(e);
      n -= CodeBits(e);
      continue;
    }
    if (e & kBase) {
      const std::uint32_t code_bits = CodeBits(e), extra = Nibble(e);
      const std::uint32_t len = Value(e) + LowBits(b >> code_bits, extra);
      b >>= code_bits + extra;
      n -= code_bits + extra;
      std::uint32_t d = dist[b & kDistMask];
      if (d & kLink) d = dist[Value(d) + LowBits(b >> kDistRootBits, Nibble(d))];
      if (!(d & kBase)) {
        stop = FastStop::kBadDistance;
        break;
      }
      const std::uint32_t dcode_bits = CodeBits(d), dextra = Nibble(d);
      const std::uint32_t distance = Value(d) + LowBits(b >> dcode_bits, dextra);
      b >>= dcode_bits + dextra;
      n -= dcode_bits + dextra;
      if (distance > out - out_begin) {
        stop = FastStop::kTooFarBack;
        break;
      }
      const std::uint8_t* src = out - distance;
      std::uint8_t* const stop = out + len;
      if (distance >= 16) {
        // Each 16-byte chunk reads bytes already written (distance >= 16); the last may write
        // up to 15 bytes past the match, inside the margin, later overwritten.
        do {
          std::uint8_t chunk[16];
          std::memcpy(chunk, src, 16);
          std::memcpy(out, chunk, 16);
          out += 16;
          src += 16;
        } while (out < stop);
      } else if (distance >= 8) {
        do {
          std::uint8_t chunk[8];
          std::memcpy(chunk, src, 8);
          std::memcpy(out, chunk, 8);
          out += 8;
          src += 8;
        } while (out < stop);
      } else if (distance == 1) {
        const std::uint64_t v = 0x0101010101010101ull * *src;
        do {
          std::memcpy(out, &v, 8);
          out += 8;
        } while (out < stop);
      } else {
        for (std::uint32_t k = 0; k < len; ++k) out[k] = src[k];
      }
      out = stop;
      continue;
    }
    if (e & kEnd) {
      b >>= CodeBits(e);
      n -= CodeBits(e);
      stop = FastStop::kEndOfBlock;
      break;
    }
    stop = FastStop::kBadLitLen;
    break;
  } while (in <= in_limit && out <= out_limit);
  state->in = in;
  state->bitbuf = b;
  state->bitcount = n & 63;
  state->out = out;
  return stop;
}

class Inflater {
 public:
  Inflater(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size)
      : in_begin_(in),
        in_(in),
        in_end_(in + in_size),
        out_begin_(out),
        out_(out),
        out_end_(out + out_size) {}

  std::size_t Run();

 private:
  // The bit buffer holds bitcount_ valid bits; above them it may hold copies of the bits that
  // follow in the stream (never anything else), so OR-ing bytes in again is harmless. Past the
  // end of the input, zero bytes are counted in virtual_ and rejected once they would be used.
  void Refill() {
    if (in_end_ - in_ >= 8) {
      bitbuf_ |= Load64(in_) << bitcount_;
      in_ += (63 - bitcount_) >> 3;
      bitcount_ |= 56;
      return;
    }
    while (bitcount_ <= 56) {
      if (in_ < in_end_) {
        bitbuf_ |= static_cast<std::uint64_t>(*in_++) << bitcount_;
      } else if (++virtual_ >= 8) {
        throw InflateError(kTruncated);
      }
      bitcount_ += 8;
    }
  }
  std::uint32_t Bits(std::uint32_t n) {  // n <= 32
    if (bitcount_ < n) Refill();
    const std::uint32_t v = LowBits(bitbuf_, n);
    bitbuf_ >>= n;
    bitcount_ -= n;
    return v;
  }
  // Drops the bits up to the next byte boundary and hands the whole bytes still buffered back to
  // the input, so stored blocks and the trailer are read straight from it.
  void AlignToByte() {
    bitbuf_ >>= bitcount_ & 7;
    bitcount_ &= ~7u;
    const std::uint32_t bytes = bitcount_ >> 3;
    if (virtual_ > bytes) throw InflateError(kTruncated);
    in_ -= bytes - virtual_;
    bitbuf_ = 0;
    bitcount_ = 0;
    virtual_ = 0;
  }
  void StoredBlock();
  void ReadDynamicTables();
  void HuffmanBlock(const std::uint32_t* lit, const std::uint32_t* dist);
  bool CarefulSymbol(const std::uint32_t* lit, const std::uint32_t* dist);
  [[noreturn]] void TooMuchData() const {
    throw InflateError("more data than the expected " + std::to_string(out_end_ - out_begin_) +
                       " bytes");
  }

  const std::uint8_t* const in_begin_;
  const std::uint8_t* in_;
  const std::uint8_t* const in_end_;
  std::uint8_t* const out_begin_;
  std::uint8_t* out_;
  std::uint8_t* const out_end_;
  std::uint64_t bitbuf_ = 0;
  std::uint32_t bitcount_ = 0;
  std::uint32_t virtual_ = 0;
  std::uint32_t lit_[kLitTableSize];
  std::uint32_t dist_[kDistTableSize];
};

std::size_t Inflater::Run() {
  if (in_end_ - in_ < 2) throw InflateError("truncated (no zlib header)");
  const std::uint32_t cmf = in_[0], flg = in_[1];
  if ((cmf & 0x0f) != 8) {
    throw InflateError("unsupported compression method " + std::to_string(cmf & 0x0f) +
                       " (zlib header)");
  }
  if ((cmf >> 4) > 7) throw InflateError("invalid window size (zlib header)");
  if ((cmf * 256 + flg) % 31 != 0) throw InflateError("bad zlib header check bits");
  if (flg & 0x20) throw InflateError("preset dictionary not supported (zlib header)");
  in_ += 2;
  bool last = false;
  while (!last) {
    last = Bits(1) != 0;
    switch (Bits(2)) {
      case 0:
        StoredBlock();
        break;
      case 1:
        HuffmanBlock(Fixed().lit, Fixed().dist);
        break;
      case 2:
        ReadDynamicTables();
        HuffmanBlock(lit_, dist_);
        break;
      default:
        throw InflateError("invalid block type 3");
    }
  }
  AlignToByte();
  if (in_end_ - in_ < 4) throw InflateError("truncated (no Adler-32 trailer)");
  const std::uint32_t expected = (static_cast<std::uint32_t>(in_[0]) << 24) |
                                 (static_cast<std::uint32_t>(in_[1]) << 16) |
                                 (static_cast<std::uint32_t>(in_[2]) << 8) | in_[3];
  in_ += 4;
  if (out_ != out_end_) {
    throw InflateError("too little data: " + std::to_string(out_ - out_begin_) + " of " +
                       std::to_string(out_end_ - out_begin_) + " bytes");
  }
  if (Adler32(out_begin_, static_cast<std::size_t>(out_end_ - out_begin_)) != expected) {
    throw InflateError("Adler-32 mismatch (corrupt data)");
  }
  return static_cast<std::size_t>(in_ - in_begin_);
}

void Inflater::StoredBlock() {
  AlignToByte();
  if (in_end_ - in_ < 4) throw InflateError(kTruncated);
  const std::uint32_t len = in_[0] | (static_cast<std::uint32_t>(in_[1]) << 8);
  const std::uint32_t nlen = in_[2] | (static_cast<std::uint32_t>(in_[3]) << 8);
  in_ += 4;
  if (len != (~nlen & 0xffffu)) throw InflateError("stored block length check failed");
  if (in_end_ - in_ < static_cast<std::ptrdiff_t>(len)) throw InflateError(kTruncated);
  if (out_end_ - out_ < static_cast<std::ptrdiff_t>(len)) TooMuchData();
  if (len != 0) std::memcpy(out_, in_, len);
  in_ += len;
  out_ += len;
}

void Inflater::ReadDynamicTables() {
  const std::uint32_t hlit = Bits(5) + 257, hdist = Bits(5) + 1, hclen = Bits(4) + 4;
  if (hlit > 286 || hdist > 30) throw InflateError("too many length or distance codes");
  std::uint8_t cl_lens[19] = {0};
  for (std::uint32_t k = 0; k < hclen; ++k) {
    cl_lens[kCodeLenOrder[k]] = static_cast<std::uint8_t>(Bits(3));
  }
  std::uint32_t cl_table[kCodeLenTableSize];
  BuildTable(cl_lens, 19, Alphabet::kCodeLen, kCodeLenRootBits, cl_table, kCodeLenTableSize,
             "code-length");
  std::uint8_t lens[286 + 30];
  const std::uint32_t total = hlit + hdist;
  std::uint32_t i = 0;
  while (i < total) {
    if (bitcount_ < kCodeLenRootBits + 7) Refill();
    const std::uint32_t e = cl_table[bitbuf_ & (kCodeLenTableSize - 1)];
    if (!IsLiteral(e)) throw InflateError("invalid code-length code");
    bitbuf_ >>= CodeBits(e);
    bitcount_ -= CodeBits(e);
    const std::uint32_t sym = Value(e);
    if (sym < 16) {
      lens[i++] = static_cast<std::uint8_t>(sym);
      continue;
    }
    std::uint32_t repeat = 0;
    std::uint8_t value = 0;
    if (sym == 16) {
      if (i == 0) throw InflateError("code-length repeat with no previous length");
      value = lens[i - 1];
      repeat = 3 + Bits(2);
    } else if (sym == 17) {
      repeat = 3 + Bits(3);
    } else {
      repeat = 11 + Bits(7);
    }
    if (repeat > total - i) throw InflateError("code-length repeat past the last code");
    std::memset(lens + i, value, repeat);
    i += repeat;
  }
  if (lens[256] == 0) throw InflateError("no end-of-block code");
  BuildTable(lens, static_cast<int>(hlit), Alphabet::kLitLen, kLitRootBits, lit_, kLitTableSize,
             "literal/length", true);
  BuildTable(lens + hlit, static_cast<int>(hdist), Alphabet::kDist, kDistRootBits, dist_,
             kDistTableSize, "distance");
}

// One symbol with every bound checked: used near the ends of the input and output.
bool Inflater::CarefulSymbol(const std::uint32_t* lit, const std::uint32_t* dist) {
  if (bitcount_ < 48) Refill();
  std::uint32_t e = lit[bitbuf_ & kLitMask];
  if (e & kLink) e = lit[Value(e) + LowBits(bitbuf_ >> kLitRootBits, Nibble(e))];
  if (IsLiteral(e)) {
    const std::uint32_t count = e >> 24;
    if (out_end_ - out_ < static_cast<std::ptrdiff_t>(count)) TooMuchData();
    out_[0] = static_cast<std::uint8_t>(e >> 8);
    if (count == 2) out_[1] = static_cast<std::uint8_t>(e >> 16);
    out_ += count;
    bitbuf_ >>= CodeBits(e);
    bitcount_ -= CodeBits(e);
    return false;
  }
  if (e & kBase) {
    const std::uint32_t code_bits = CodeBits(e), extra = Nibble(e);
    const std::uint32_t len = Value(e) + LowBits(bitbuf_ >> code_bits, extra);
    bitbuf_ >>= code_bits + extra;
    bitcount_ -= code_bits + extra;
    std::uint32_t d = dist[bitbuf_ & kDistMask];
    if (d & kLink) d = dist[Value(d) + LowBits(bitbuf_ >> kDistRootBits, Nibble(d))];
    if (!(d & kBase)) throw InflateError("invalid distance code");
    const std::uint32_t dcode_bits = CodeBits(d), dextra = Nibble(d);
    const std::uint32_t distance = Value(d) + LowBits(bitbuf_ >> dcode_bits, dextra);
    bitbuf_ >>= dcode_bits + dextra;
    bitcount_ -= dcode_bits + dextra;
    if (distance > out_ - out_begin_) throw InflateError("distance too far back");
    if (out_end_ - out_ < static_cast<std::ptrdiff_t>(len)) TooMuchData();
    const std::uint8_t* src = out_ - distance;
    for (std::uint32_t k = 0; k < len; ++k) out_[k] = src[k];
    out_ += len;
    return false;
  }
  if (e & kEnd) {
    bitbuf_ >>= CodeBits(e);
    bitcount_ -= CodeBits(e);
    return true;
  }
  throw InflateError("invalid literal/length code");
}

void Inflater::HuffmanBlock(const std::uint32_t* lit, const std::uint32_t* dist) {
  for (;;) {
    if (in_end_ - in_ < kFastInMargin || out_end_ - out_ < kFastOutMargin) {
      if (CarefulSymbol(lit, dist)) return;
      continue;
    }
    FastState s{in_, in_end_, bitbuf_, bitcount_, out_, out_begin_, out_end_};
    const FastStop stop = FastRounds(&s, lit, dist);
    in_ = s.in;
    bitbuf_ = s.bitbuf;
    bitcount_ = s.bitcount;
    out_ = s.out;
    switch (stop) {
      case FastStop::kMargin:
        break;
      case FastStop::kEndOfBlock:
        return;
      case FastStop::kBadLitLen:
        throw InflateError("invalid literal/length code");
      case FastStop::kBadDistance:
        throw InflateError("invalid distance code");
      case FastStop::kTooFarBack:
        throw InflateError("distance too far back");
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define THREEDRO_ADLER_AVX2 1
// The SSE2 scheme below with 32-byte vectors: weights 32..1 by a byte-times-byte multiply-add.
// Processes whole 32-byte vectors of data[0, size) and returns how many bytes it consumed.
__attribute__((target("avx2"))) std::size_t Adler32Avx2(const std::uint8_t* data, std::size_t size,
                                                        std::uint64_t* a, std::uint64_t* b) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i weights =
      _mm256_set_epi8(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
                      23, 24, 25, 26, 27, 28, 29, 30, 31, 32);
  const __m256i ones = _mm256_set1_epi16(1);
  std::size_t done = 0;
  while (size - done >= 32) {
    const std::size_t m = std::min<std::size_t>((size - done) / 32, 1024);
    const std::uint8_t* p = data + done;
    __m256i vs1 = zero, vprefix = zero, vs2 = zero;
    for (std::size_t k = 0; k < m; ++k) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32 * k));
      vprefix = _mm256_add_epi32(vprefix, vs1);
      vs1 = _mm256_add_epi32(vs1, _mm256_sad_epu8(v, zero));
      vs2 = _mm256_add_epi32(vs2, _mm256_madd_epi16(_mm256_maddubs_epi16(v, weights), ones));
    }
    alignas(32) std::uint32_t s1[8], pre[8], s2[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(s1), vs1);
    _mm256_store_si256(reinterpret_cast<__m256i*>(pre), vprefix);
    _mm256_store_si256(reinterpret_cast<__m256i*>(s2), vs2);
    std::uint64_t sum1 = 0, prefix = 0, sum2 = 0;
    for (int l = 0; l < 8; ++l) {
      sum1 += s1[l];
      prefix += pre[l];
      sum2 += s2[l];
    }
    *b = (*b + 32 * m * *a + 32 * prefix + sum2) % 65521;
    *a = (*a + sum1) % 65521;
    done += 32 * m;
  }
  return done;
}
#endif

}  // namespace

std::uint32_t Adler32(const std::uint8_t* data, std::size_t size, std::uint32_t adler) {
  constexpr std::uint32_t kMod = 65521;
  std::uint64_t a = adler & 0xffff, b = adler >> 16;
#if defined(THREEDRO_ADLER_AVX2)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && size >= 64) {
    const std::size_t done = Adler32Avx2(data, size, &a, &b);
    data += done;
    size -= done;
  }
#endif
#if defined(__SSE2__)
  // Blocks of 16-byte vectors: for a block of m vectors v_0..v_{m-1} of bytes x,
  //   a += sum(x),   b += 16 m a + 16 sum_k (m - 1 - k) sum(v_k) + sum_k sum_j (16 - j) v_k[j].
  // The middle sum is accumulated as the running total of the vector sums; 32-bit lanes cannot
  // overflow for m <= 1024.
  const __m128i zero = _mm_setzero_si128();
  const __m128i w_lo = _mm_set_epi16(9, 10, 11, 12, 13, 14, 15, 16);
  const __m128i w_hi = _mm_set_epi16(1, 2, 3, 4, 5, 6, 7, 8);
  while (size >= 16) {
    const std::size_t m = std::min<std::size_t>(size / 16, 1024);
    __m128i vs1 = zero, vprefix = zero, vs2 = zero;
    for (std::size_t k = 0; k < m; ++k) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 16 * k));
      vprefix = _mm_add_epi32(vprefix, vs1);
      vs1 = _mm_add_epi32(vs1, _mm_sad_epu8(v, zero));
      vs2 = _mm_add_epi32(vs2, _mm_madd_epi16(_mm_unpacklo_epi8(v, zero), w_lo));
      vs2 = _mm_add_epi32(vs2, _mm_madd_epi16(_mm_unpackhi_epi8(v, zero), w_hi));
    }
    alignas(16) std::uint32_t s1[4], pre[4], s2[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(s1), vs1);
    _mm_store_si128(reinterpret_cast<__m128i*>(pre), vprefix);
    _mm_store_si128(reinterpret_cast<__m128i*>(s2), vs2);
    const std::uint64_t sum1 = std::uint64_t{s1[0]} + s1[2];
    const std::uint64_t prefix = std::uint64_t{pre[0]} + pre[2];
    const std::uint64_t sum2 = std::uint64_t{s2[0]} + s2[1] + s2[2] + s2[3];
    b = (b + 16 * m * a + 16 * prefix + sum2) % kMod;
    a = (a + sum1) % kMod;
    data += 16 * m;
    size -= 16 * m;
  }
#endif
  while (size > 0) {
    // 5552 bytes keep b below 2^32 in zlib's analysis; with 64 bits any block size up to that is
    // more than safe.
    const std::size_t m = std::min<std::size_t>(size, 5552);
    for (std::size_t k = 0; k < m; ++k) {
      a += data[k];
      b += a;
    }
    a %= kMod;
    b %= kMod;
    data += m;
    size -= m;
  }
  return static_cast<std::uint32_t>((b << 16) | a);
}

std::size_t ZlibInflate(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out,
                        std::size_t out_size) {
  if (in == nullptr && in_size != 0) throw InflateError("no input buffer");
  if (out == nullptr && out_size != 0) throw InflateError("no output buffer");
  static const std::uint8_t kEmpty[1] = {0};
  if (in == nullptr) in = kEmpty;
  std::uint8_t dummy[1];
  if (out == nullptr) out = dummy;
  Inflater inflater(in, in_size, out, out_size);
  return inflater.Run();
}

}  // namespace threedro::core
