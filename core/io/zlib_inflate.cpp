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
// The literal/length table has one 32-bit entry per slot, in two forms:
//   literal (one, two or three literals whose codes together fit in the root bits):
//     bits 0-5    length in bits of the codes
//     bits 6-29   the literal bytes, the first in bits 6-13
//     bits 30-31  how many (1-3), so that a literal entry is e >= 1 << 30
//   anything else (e < 1 << 30, bits 0-5 zero: the fast loop's literal steps treat such an entry
//   as "write nothing, consume nothing", see FastRounds):
//     bits 6-9    length in bits of the code
//     bits 10-13  extra-bit count (a length) or the sub-table index bits (a link)
//     bits 14-16  kind: a length, end of block, a link to a sub-table; none: invalid
//     bits 17-29  base length or sub-table offset
// The distance and code-length tables keep a simpler form:
//   bits 0-7    length in bits of the code
//   bits 8-23   code-length symbol, base distance or sub-table offset
//   bits 24-31  kind (one of the flags below, or 1 for a code-length symbol), with the extra-bit
//               count or the sub-table index bits in bits 24-27
constexpr std::uint32_t kLitOne = 1u << 30;
constexpr std::uint32_t kLenKind = 1u << 14;
constexpr std::uint32_t kEndKind = 1u << 15;
constexpr std::uint32_t kLinkKind = 1u << 16;
inline bool IsLit(std::uint32_t e) { return e >= kLitOne; }
inline std::uint32_t LitBits(std::uint32_t e) { return e & 63; }
inline std::uint32_t OtherBits(std::uint32_t e) { return (e >> 6) & 15; }
inline std::uint32_t OtherExtra(std::uint32_t e) { return (e >> 10) & 15; }
inline std::uint32_t OtherValue(std::uint32_t e) { return e >> 17; }

constexpr std::uint32_t kSymbol = 1u << 24;   // a code-length symbol
constexpr std::uint32_t kBase = 0x10u << 24;  // a distance
constexpr std::uint32_t kLink = 0x40u << 24;  // codes longer than the root bits: go to a sub-table
constexpr std::uint32_t kInvalid = 0x80u << 24;  // no valid code reaches this slot

inline bool IsSymbol(std::uint32_t e) { return (e >> 24) == 1; }
inline std::uint32_t CodeBits(std::uint32_t e) { return e & 0xff; }
inline std::uint32_t Value(std::uint32_t e) { return (e >> 8) & 0xffff; }
inline std::uint32_t Nibble(std::uint32_t e) { return (e >> 24) & 15; }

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
static_assert(kLitTableSize < (1u << 13), "sub-table offsets must fit in 13 bits");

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

// The table entry of symbol sym with a code of len bits.
std::uint32_t SymbolEntry(Alphabet alphabet, int sym, std::uint32_t len) {
  const auto s = static_cast<std::uint32_t>(sym);
  switch (alphabet) {
    case Alphabet::kLitLen:
      if (s < 256) return kLitOne | (s << 6) | len;
      if (s == 256) return kEndKind | (len << 6);
      if (s <= 285) {
        return kLenKind | (std::uint32_t{kLengthBase[s - 257]} << 17) |
               (std::uint32_t{kLengthExtra[s - 257]} << 10) | (len << 6);
      }
      return len << 6;  // 286 and 287 take part in the fixed code but are invalid
    case Alphabet::kDist:
      if (s < 30) return kBase | (std::uint32_t{kDistExtra[s]} << 24) | (kDistBase[s] << 8) | len;
      return kInvalid | len;  // 30 and 31 likewise
    case Alphabet::kCodeLen:
      return kSymbol | (s << 8) | len;
  }
  return kInvalid;
}

// The entry of a slot no code reaches.
std::uint32_t InvalidEntry(Alphabet alphabet) {
  return alphabet == Alphabet::kLitLen ? 0 : kInvalid;
}

// The root entry sending codes with this prefix to a sub-table of 2^width entries at offset.
std::uint32_t LinkEntry(Alphabet alphabet, std::uint32_t width, std::uint32_t offset,
                        std::uint32_t root_bits) {
  if (alphabet == Alphabet::kLitLen) return kLinkKind | (offset << 17) | (width << 10);
  return kLink | (width << 24) | (offset << 8) | root_bits;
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

constexpr std::uint32_t kLitSlots = 1u << kLitRootBits;
constexpr int kMaxLiteralsPerSlot = 3;

// What literal s adds to an entry as its k-th literal (k = 1, 2): its code bits, one to the
// count, its byte.
inline std::uint32_t NextLiteral(std::uint32_t s, int k) {
  return LitBits(s) + kLitOne + ((s & 0x3fc0u) << (8 * k));
}

// The literal/length root table from `single` (one symbol per slot): slot i decodes, greedily,
// up to three literals whose codes all lie in the root bits of i. The literal that follows one
// of len bits is the one slot i >> len starts with, if its code fits in the bits left.
void MultiLiteralSlots(const std::uint32_t* single, std::uint32_t* table) {
  for (std::uint32_t i = 0; i < kLitSlots; ++i) {
    std::uint32_t e = single[i];
    if (IsLit(e)) {
      std::uint32_t used = LitBits(e), index = i >> used;
      for (int k = 1; k < kMaxLiteralsPerSlot; ++k) {
        const std::uint32_t s = single[index];
        if (!IsLit(s) || used + LitBits(s) > kLitRootBits) break;
        e += NextLiteral(s, k);
        used += LitBits(s);
        index >>= LitBits(s);
      }
    }
    table[i] = e;
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define THREEDRO_INFLATE_X86 1
// MultiLiteralSlots eight slots at a time, the following literals by gathers; the third
// literal is looked for only if `triples` (three codes can fit in the root bits).
__attribute__((target("avx2"))) void MultiLiteralSlotsAvx2(const std::uint32_t* single,
                                                           std::uint32_t* table, bool triples) {
  // A slot that is not literal has code bits 0, so it "pairs" with itself, which is not literal
  // either: no separate test of the first entry. Entries of `single` hold at most one literal,
  // so they are below 2^31 and a signed compare with 2^30 tells literals.
  const __m256i bits = _mm256_set1_epi32(63), byte = _mm256_set1_epi32(0x3fc0);
  const __m256i one = _mm256_set1_epi32(static_cast<int>(kLitOne));
  const __m256i not_literal = _mm256_set1_epi32(static_cast<int>(kLitOne - 1));
  const __m256i limit = _mm256_set1_epi32(kLitRootBits + 1), eight = _mm256_set1_epi32(8);
  const auto base = reinterpret_cast<const int*>(single);
  __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (std::uint32_t i = 0; i < kLitSlots; i += 8, index = _mm256_add_epi32(index, eight)) {
    const __m256i e1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(single + i));
    const __m256i len1 = _mm256_and_si256(e1, bits);
    const __m256i index2 = _mm256_srlv_epi32(index, len1);
    const __m256i e2 = _mm256_i32gather_epi32(base, index2, 4);
    const __m256i len2 = _mm256_and_si256(e2, bits);
    const __m256i len12 = _mm256_add_epi32(len1, len2);
    const __m256i ok2 =
        _mm256_and_si256(_mm256_cmpgt_epi32(e2, not_literal), _mm256_cmpgt_epi32(limit, len12));
    const __m256i pair =
        _mm256_add_epi32(e1, _mm256_add_epi32(_mm256_add_epi32(len2, one),
                                              _mm256_slli_epi32(_mm256_and_si256(e2, byte), 8)));
    if (!triples) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(table + i), _mm256_blendv_epi8(e1, pair, ok2));
      continue;
    }
    const __m256i index3 = _mm256_srlv_epi32(index2, len2);
    const __m256i e3 = _mm256_i32gather_epi32(base, index3, 4);
    const __m256i len3 = _mm256_and_si256(e3, bits);
    const __m256i ok3 = _mm256_and_si256(_mm256_and_si256(ok2, _mm256_cmpgt_epi32(e3, not_literal)),
                                         _mm256_cmpgt_epi32(limit, _mm256_add_epi32(len12, len3)));
    const __m256i triple =
        _mm256_add_epi32(pair, _mm256_add_epi32(_mm256_add_epi32(len3, one),
                                                _mm256_slli_epi32(_mm256_and_si256(e3, byte), 16)));
    const __m256i r = _mm256_blendv_epi8(_mm256_blendv_epi8(e1, pair, ok2), triple, ok3);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(table + i), r);
  }
}
#endif

#if defined(THREEDRO_INFLATE_X86)
// CopyEntries for n >= 8, eight entries at a time.
__attribute__((target("avx2"))) void CopyEntriesAvx2(const std::uint32_t* src, std::uint32_t* dst,
                                                     std::size_t n) {
  for (std::size_t i = 0; i < n; i += 8) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i),
                        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + i)));
  }
}
#endif

bool SimdEnabled() { return InflateSimdFlag().load(std::memory_order_relaxed); }

// Builds the decoding table of the canonical Huffman code with code lengths lens[0, n): a root
// table indexed by the next root_bits stream bits (DEFLATE sends codes most significant bit
// first, so the index is the bit-reversed code), and sub-tables for longer codes. Rejects
// over-subscribed codes, and incomplete ones except where zlib accepts them too (no code at all,
// or a single one-bit code, for literal/length and distance codes). A literal/length root table
// gets its multi-literal slots (MultiLiteralSlots).
void BuildTable(const std::uint8_t* lens, int n, Alphabet alphabet, int root_bits,
                std::uint32_t* table, std::size_t capacity, const char* what) {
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
  std::uint32_t rev[288];
  for (int k = 0; k < num_codes; ++k) {
    const int len = lens[sorted[k]];
    rev[k] = Reverse(next_code[len]++, len);
  }
  // The root table by doubling: after step len, root[0, 2^len) decodes every code of at most len
  // bits (a code of length l < len repeats every 2^l slots). Slots no such code reaches stay
  // invalid until a longer code's sub-table link replaces them.
  const bool multi = alphabet == Alphabet::kLitLen;
  std::uint32_t single[kLitSlots];
  std::uint32_t* const root = multi ? single : table;
  root[0] = InvalidEntry(alphabet);
  int k = 0;
  for (int len = 1; len <= root_bits; ++len) {
    const std::size_t half = std::size_t{1} << (len - 1);
#if defined(THREEDRO_INFLATE_X86)
    if (half >= 8 && SimdEnabled()) {
      CopyEntriesAvx2(root, root + half, half);
    } else
#endif
    {
      CopyEntries(root, root + half, half);
    }
    for (; k < num_codes && lens[sorted[k]] == len; ++k) {
      root[rev[k]] = SymbolEntry(alphabet, sorted[k], static_cast<std::uint32_t>(len));
    }
  }
  if (max_len > root_bits) {
    // Codes sharing a root prefix are consecutive in canonical order (their left-aligned values
    // increase) and sorted by length, so the last of them sets the prefix's sub-table width.
    std::size_t next_free = root_size;
    const std::uint32_t mask = static_cast<std::uint32_t>(root_size - 1);
    for (; k < num_codes;) {
      const std::uint32_t p = rev[k] & mask;
      int last = k;
      while (last + 1 < num_codes && (rev[last + 1] & mask) == p) ++last;
      const std::uint32_t width = static_cast<std::uint32_t>(lens[sorted[last]] - root_bits);
      const auto sub_offset = static_cast<std::uint32_t>(next_free);
      next_free += std::size_t{1} << width;
      if (next_free > capacity) throw InflateError(std::string("invalid ") + what + " code");
      root[p] = LinkEntry(alphabet, width, sub_offset, static_cast<std::uint32_t>(root_bits));
      for (; k <= last; ++k) {
        const int len = lens[sorted[k]];
        const std::uint32_t e = SymbolEntry(alphabet, sorted[k], static_cast<std::uint32_t>(len));
        for (std::size_t i = rev[k] >> root_bits; i < (std::size_t{1} << width);
             i += std::size_t{1} << (len - root_bits)) {
          table[sub_offset + i] = e;
        }
      }
    }
  }
  if (multi) {
#if defined(THREEDRO_INFLATE_X86)
    if (SimdEnabled()) {
      int min_len = 1;
      while (min_len < kMaxCodeBits && count[min_len] == 0) ++min_len;
      MultiLiteralSlotsAvx2(single, table, 3 * min_len <= kLitRootBits);
      return;
    }
#endif
    MultiLiteralSlots(single, table);
  }
}

struct FixedTables {
  std::uint32_t lit[kLitTableSize];
  std::uint32_t dist[kDistTableSize];
  FixedTables() {
    std::uint8_t lens[288];
    for (int s = 0; s < 288; ++s) lens[s] = s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8;
    BuildTable(lens, 288, Alphabet::kLitLen, kLitRootBits, lit, kLitTableSize, "fixed literal");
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

// Writes the low 4 bytes of v to p[0, 4), least significant first.
inline void Store32(std::uint8_t* p, std::uint32_t v) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap32(v);
#endif
  std::memcpy(p, &v, sizeof v);
}

inline std::uint32_t LowBits(std::uint64_t v, std::uint32_t n) {
  return static_cast<std::uint32_t>(v) & ((1u << n) - 1);
}

// Output the fast loop may write per iteration: three rounds of five literal steps (up to 15
// bytes each, the last 4-byte store reaching 4 bytes further), or two rounds and a match of up to
// 258 bytes with the 16-byte overshoot of the chunked copy.
constexpr std::ptrdiff_t kFastOutMargin = 3 * 15 + 4 + 258 + 16;
// Input the fast loop may read per iteration: three unaligned 8-byte refills, each at most 7
// bytes after the one before.
constexpr std::ptrdiff_t kFastInMargin = 2 * 7 + 8;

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
// it stopped (it does not throw: exceptions do not unwind through the target builds).
//
// Each round refills the bit buffer to at least 56 bits and then, if the next slot is literal,
// takes five literal steps without a branch: each writes the slot's bytes (4 bytes, as many
// counted as the slot holds), advances by the count and drops the code bits; five slots of at
// most 11 bits fit in the 56. A slot that is not literal has count 0 and code bits 0, so its step
// and every later step of the round (which look up the same bits again) write nothing that
// counts and consume nothing; the next round finds it after its refill, with at least 56 bits,
// enough for a length and distance (15 + 5 + 15 + 13 bits) without another refill.
// Only the low 6 bits of n count the bits in b: whole entries are subtracted (their low 6 bits
// are the code bits), which leaves garbage above bit 5.
template <bool kX86Simd>
inline __attribute__((always_inline)) FastStop FastRoundsBody(FastState* state,
                                                              const std::uint32_t* lit,
                                                              const std::uint32_t* dist) {
  const std::uint8_t* in = state->in;
  // The caller guarantees both margins at the start, so these stay inside the buffers.
  const std::uint8_t* const in_limit = state->in_end - kFastInMargin;
  std::uint64_t b = state->bitbuf;
  std::uint32_t n = state->bitcount;
  std::uint8_t* out = state->out;
  std::uint8_t* const out_begin = state->out_begin;
  std::uint8_t* const out_limit = state->out_end - kFastOutMargin;
  FastStop stop = FastStop::kMargin;
  std::uint64_t e;  // 64 bits, so that every shift of it is a 64-bit one
  std::uint32_t o;  // the slot that is not literal
  // ~n & 56 in one ANDN with BMI: the mask in a register, opaque to the compiler.
  std::uint32_t m56 = 56;
  if constexpr (kX86Simd) __asm__("" : "+r"(m56));
#define THREEDRO_REFILL        \
  b |= Load64(in) << (n & 63); \
  in += (~n & m56) >> 3;       \
  n |= 56;
#define THREEDRO_LOOKUP e = lit[b & kLitMask];
#if defined(THREEDRO_INFLATE_X86)
  // The literal step and the next lookup in the eight instructions they need with BMI2 (the
  // compiler, left to itself, copies the shift counts around and masks by an immediate): bytes
  // out, count on, code bits off b and n, then BZHI for the root index. Same effect as
  // THREEDRO_STEP THREEDRO_LOOKUP.
  std::uint64_t s6 = 6, s30 = 30, root_bits = kLitRootBits, t;
  // The literal step's six instructions, shared by the two templates below.
#define THREEDRO_ASM_LITERAL_STEP \
  "shrx %[s6], %[e], %[t]\n\t"    \
  "movl %k[t], (%[out])\n\t"      \
  "shrx %[s30], %[e], %[t]\n\t"   \
  "addq %[t], %[out]\n\t"         \
  "shrx %[e], %[b], %[b]\n\t"     \
  "subl %k[e], %k[n]"
  if constexpr (kX86Simd) __asm__("" : "+r"(s6), "+r"(s30), "+r"(root_bits));
#define THREEDRO_STEP_LOOKUP                                                       \
  if constexpr (kX86Simd) {                                                        \
    __asm__(THREEDRO_ASM_LITERAL_STEP                                              \
            "\n\t"                                                                 \
            "bzhi %[rb], %[b], %[t]\n\t"                                           \
            "movl (%[lit],%[t],4), %k[e]"                                          \
            : [e] "+r"(e), [b] "+r"(b), [n] "+r"(n), [out] "+r"(out), [t] "=&r"(t) \
            : [s6] "r"(s6), [s30] "r"(s30), [rb] "r"(root_bits), [lit] "r"(lit)    \
            : "memory", "cc");                                                     \
  } else {                                                                         \
    THREEDRO_STEP THREEDRO_LOOKUP                                                  \
  }
    // The last step of a round, without the lookup.
#define THREEDRO_LAST_STEP                                            \
  if constexpr (kX86Simd) {                                           \
    __asm__(THREEDRO_ASM_LITERAL_STEP                                 \
            : [b] "+r"(b), [n] "+r"(n), [out] "+r"(out), [t] "=&r"(t) \
            : [e] "r"(e), [s6] "r"(s6), [s30] "r"(s30)                \
            : "memory", "cc");                                        \
  } else {                                                            \
    THREEDRO_STEP                                                     \
  }
#define THREEDRO_FIRST_LOOKUP                             \
  if constexpr (kX86Simd) {                               \
    __asm__(                                              \
        "bzhi %[rb], %[b], %[t]\n\t"                      \
        "movl (%[lit],%[t],4), %k[e]"                     \
        : [e] "=r"(e), [t] "=&r"(t)                       \
        : [b] "r"(b), [rb] "r"(root_bits), [lit] "r"(lit) \
        : "memory");                                      \
  } else {                                                \
    THREEDRO_LOOKUP                                       \
  }
#else
#define THREEDRO_STEP_LOOKUP THREEDRO_STEP THREEDRO_LOOKUP
#define THREEDRO_LAST_STEP THREEDRO_STEP
#define THREEDRO_FIRST_LOOKUP THREEDRO_LOOKUP
#endif
#define THREEDRO_STEP                               \
  Store32(out, static_cast<std::uint32_t>(e >> 6)); \
  out += e >> 30;                                   \
  b >>= LitBits(e);                                 \
  n -= e;
#define THREEDRO_ROUND                                                                \
  THREEDRO_REFILL                                                                     \
  THREEDRO_FIRST_LOOKUP                                                               \
  if (!IsLit(e)) {                                                                    \
    o = static_cast<std::uint32_t>(e);                                                \
    goto other;                                                                       \
  }                                                                                   \
  THREEDRO_STEP_LOOKUP THREEDRO_STEP_LOOKUP THREEDRO_STEP_LOOKUP THREEDRO_STEP_LOOKUP \
      THREEDRO_LAST_STEP
  while (in <= in_limit && out <= out_limit) {
    THREEDRO_ROUND
    THREEDRO_ROUND
    THREEDRO_ROUND
    continue;
  other:
    if (o & kLinkKind) {
      o = lit[OtherValue(o) + LowBits(b >> kLitRootBits, OtherExtra(o))];
      if (IsLit(o)) {  // a long literal code, from a sub-table: always one literal
        *out++ = static_cast<std::uint8_t>(o >> 6);
        b >>= LitBits(o);
        n -= LitBits(o);
        continue;
      }
    }
    if (o & kLenKind) {
      // (Shifted in steps, extra bits off the bottom: fewer values live at once.)
      const std::uint32_t code_bits = OtherBits(o);
      b >>= code_bits;
      n -= code_bits;
      const std::uint32_t extra = OtherExtra(o);
      const std::uint32_t len = OtherValue(o) + LowBits(b, extra);
      b >>= extra;
      n -= extra;
      std::uint32_t d = dist[b & kDistMask];
      if (d & kLink) d = dist[Value(d) + LowBits(b >> kDistRootBits, Nibble(d))];
      if (!(d & kBase)) {
        stop = FastStop::kBadDistance;
        break;
      }
      b >>= CodeBits(d);
      n -= CodeBits(d);
      const std::uint32_t dextra = Nibble(d);
      const std::uint32_t distance = Value(d) + LowBits(b, dextra);
      b >>= dextra;
      n -= dextra;
      if (distance > out - out_begin) {
        stop = FastStop::kTooFarBack;
        break;
      }
      const std::uint8_t* src = out - distance;
      std::uint8_t* const end = out + len;
      if (distance >= 16) {
        // Each 16-byte chunk reads bytes already written (distance >= 16); the last may write
        // up to 15 bytes past the match, inside the margin, later overwritten.
        do {
          std::uint8_t chunk[16];
          std::memcpy(chunk, src, 16);
          std::memcpy(out, chunk, 16);
          out += 16;
          src += 16;
        } while (out < end);
      } else if (distance >= 8) {
        do {
          std::uint8_t chunk[8];
          std::memcpy(chunk, src, 8);
          std::memcpy(out, chunk, 8);
          out += 8;
          src += 8;
        } while (out < end);
      } else if (distance == 1) {
        const std::uint64_t v = 0x0101010101010101ull * *src;
        do {
          std::memcpy(out, &v, 8);
          out += 8;
        } while (out < end);
      } else {
        for (std::uint32_t k = 0; k < len; ++k) out[k] = src[k];
      }
      out = end;
      continue;
    }
    if (o & kEndKind) {
      b >>= OtherBits(o);
      n -= OtherBits(o);
      stop = FastStop::kEndOfBlock;
      break;
    }
    stop = FastStop::kBadLitLen;
    break;
  }
#undef THREEDRO_ROUND
#undef THREEDRO_STEP_LOOKUP
#undef THREEDRO_LAST_STEP
#undef THREEDRO_ASM_LITERAL_STEP
#undef THREEDRO_FIRST_LOOKUP
#undef THREEDRO_LOOKUP
#undef THREEDRO_STEP
#undef THREEDRO_REFILL
  state->in = in;
  state->bitbuf = b;
  state->bitcount = n & 63;
  state->out = out;
  return stop;
}

FastStop FastRoundsBaseline(FastState* state, const std::uint32_t* lit, const std::uint32_t* dist) {
  return FastRoundsBody<false>(state, lit, dist);
}

#if defined(THREEDRO_INFLATE_X86)
__attribute__((target("bmi,bmi2,avx2"))) FastStop FastRoundsBmi2(FastState* state,
                                                                 const std::uint32_t* lit,
                                                                 const std::uint32_t* dist) {
  return FastRoundsBody<true>(state, lit, dist);
}
#endif

FastStop FastRounds(FastState* state, const std::uint32_t* lit, const std::uint32_t* dist) {
#if defined(THREEDRO_INFLATE_X86)
  if (SimdEnabled()) return FastRoundsBmi2(state, lit, dist);
#endif
  return FastRoundsBaseline(state, lit, dist);
}

// lens[0, repeat) = value, in 16-byte stores that may write up to 15 bytes past (lens has the
// room); a library memset per repeat code costs more than the repeat.
inline void FillLengths(std::uint8_t* lens, std::uint8_t value, std::uint32_t repeat) {
#if defined(__SSE2__)
  const __m128i v = _mm_set1_epi8(static_cast<char>(value));
  for (std::uint32_t j = 0; j < repeat; j += 16) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(lens + j), v);
  }
#else
  for (std::uint32_t j = 0; j < repeat; ++j) lens[j] = value;
#endif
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
  // 16 bytes of slack: repeats are filled in whole 16-byte stores (later lengths overwrite the
  // excess).
  std::uint8_t lens[286 + 30 + 16];
  const std::uint32_t total = hlit + hdist;
  std::uint32_t i = 0;
  while (i < total) {
    if (bitcount_ < kCodeLenRootBits + 7) Refill();
    const std::uint32_t e = cl_table[bitbuf_ & (kCodeLenTableSize - 1)];
    if (!IsSymbol(e)) throw InflateError("invalid code-length code");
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
    FillLengths(lens + i, value, repeat);
    i += repeat;
  }
  if (lens[256] == 0) throw InflateError("no end-of-block code");
  BuildTable(lens, static_cast<int>(hlit), Alphabet::kLitLen, kLitRootBits, lit_, kLitTableSize,
             "literal/length");
  BuildTable(lens + hlit, static_cast<int>(hdist), Alphabet::kDist, kDistRootBits, dist_,
             kDistTableSize, "distance");
}

// One symbol with every bound checked: used near the ends of the input and output.
bool Inflater::CarefulSymbol(const std::uint32_t* lit, const std::uint32_t* dist) {
  if (bitcount_ < 48) Refill();
  std::uint32_t e = lit[bitbuf_ & kLitMask];
  // (Only a non-literal entry has kind bits; a literal's bytes lie there.)
  if (!IsLit(e) && (e & kLinkKind))
    e = lit[OtherValue(e) + LowBits(bitbuf_ >> kLitRootBits, OtherExtra(e))];
  if (IsLit(e)) {
    const std::uint32_t count = e >> 30;
    if (out_end_ - out_ < static_cast<std::ptrdiff_t>(count)) TooMuchData();
    for (std::uint32_t k = 0; k < count; ++k) out_[k] = static_cast<std::uint8_t>(e >> (6 + 8 * k));
    out_ += count;
    bitbuf_ >>= LitBits(e);
    bitcount_ -= LitBits(e);
    return false;
  }
  if (e & kLenKind) {
    const std::uint32_t code_bits = OtherBits(e), extra = OtherExtra(e);
    const std::uint32_t len = OtherValue(e) + LowBits(bitbuf_ >> code_bits, extra);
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
  if (e & kEndKind) {
    bitbuf_ >>= OtherBits(e);
    bitcount_ -= OtherBits(e);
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
// The SSE2 scheme below with 32-byte vectors: weights 32..1 by a byte-times-byte multiply-add.
// Processes whole 32-byte vectors of data[0, size) and returns how many bytes it consumed.
__attribute__((target("avx2"))) std::size_t Adler32Avx2(const std::uint8_t* data, std::size_t size,
                                                        std::uint64_t* a, std::uint64_t* b) {
  // Blocks of 64 bytes (two vectors, weights 64..33 and 32..1); 32-bit lanes cannot overflow
  // for m <= 512.
  const __m256i zero = _mm256_setzero_si256();
  const __m256i weights_hi =
      _mm256_set_epi8(33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51,
                      52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64);
  const __m256i weights_lo =
      _mm256_set_epi8(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
                      23, 24, 25, 26, 27, 28, 29, 30, 31, 32);
  const __m256i ones = _mm256_set1_epi16(1);
  std::size_t done = 0;
  while (size - done >= 64) {
    const std::size_t m = std::min<std::size_t>((size - done) / 64, 512);
    const std::uint8_t* p = data + done;
    __m256i vs1 = zero, vprefix = zero, vs2 = zero;
    for (std::size_t k = 0; k < m; ++k) {
      const __m256i v0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 64 * k));
      const __m256i v1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 64 * k + 32));
      vprefix = _mm256_add_epi32(vprefix, vs1);
      vs1 = _mm256_add_epi32(
          vs1, _mm256_add_epi32(_mm256_sad_epu8(v0, zero), _mm256_sad_epu8(v1, zero)));
      vs2 = _mm256_add_epi32(
          vs2, _mm256_add_epi32(_mm256_madd_epi16(_mm256_maddubs_epi16(v0, weights_hi), ones),
                                _mm256_madd_epi16(_mm256_maddubs_epi16(v1, weights_lo), ones)));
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
    *b = (*b + 64 * m * *a + 64 * prefix + sum2) % 65521;
    *a = (*a + sum1) % 65521;
    done += 64 * m;
  }
  return done;
}
#endif

}  // namespace

std::atomic<bool>& InflateSimdFlag() {
  static std::atomic<bool> flag([] {
#if defined(THREEDRO_INFLATE_X86)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2") &&
           __builtin_cpu_supports("bmi");
#else
    return false;
#endif
  }());
  return flag;
}

std::uint32_t Adler32(const std::uint8_t* data, std::size_t size, std::uint32_t adler) {
  constexpr std::uint32_t kMod = 65521;
  std::uint64_t a = adler & 0xffff, b = adler >> 16;
#if defined(THREEDRO_INFLATE_X86)
  if (SimdEnabled() && size >= 64) {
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
