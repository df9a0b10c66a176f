#include "core/io/png_gray8.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "core/io/zlib_inflate.hpp"

namespace threedro::core {
namespace {

constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// Larger images go to the general decoder (and its own limits).
constexpr std::uint64_t kMaxFilteredBytes = std::uint64_t{1} << 30;

// Slice-by-8 tables: t[k][i] is the CRC of byte i followed by k zero bytes.
struct CrcTables {
  std::uint32_t t[8][256];
  CrcTables() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (int k = 1; k < 8; ++k) {
      for (int i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xff];
    }
  }
};

const CrcTables& Crc() {
  static const CrcTables tables;
  return tables;
}

std::uint32_t Load32Le(const std::uint8_t* p) {
  return p[0] | (static_cast<std::uint32_t>(p[1]) << 8) | (static_cast<std::uint32_t>(p[2]) << 16) |
         (static_cast<std::uint32_t>(p[3]) << 24);
}

std::uint32_t Load32Be(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}

std::string ChunkName(const std::uint8_t* type) {
  std::string s;
  for (int k = 0; k < 4; ++k) {
    const char c = static_cast<char>(type[k]);
    s += (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ? c : '?';
  }
  return s;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define THREEDRO_UNFILTER_AVX2 1
// UnfilterSub 32 bytes at a time: prefix sums within each 16-byte lane, then the low lane's
// total into the high lane and the previous total into both. Returns how many bytes it did.
__attribute__((target("avx2"))) std::size_t UnfilterSubAvx2(const std::uint8_t* in,
                                                            std::uint8_t* out, std::size_t n) {
  const __m256i byte15 = _mm256_set1_epi8(15);
  __m256i carry = _mm256_setzero_si256();
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in + i));
    x = _mm256_add_epi8(x, _mm256_slli_si256(x, 1));
    x = _mm256_add_epi8(x, _mm256_slli_si256(x, 2));
    x = _mm256_add_epi8(x, _mm256_slli_si256(x, 4));
    x = _mm256_add_epi8(x, _mm256_slli_si256(x, 8));
    const __m256i lane_totals = _mm256_shuffle_epi8(x, byte15);
    x = _mm256_add_epi8(x, _mm256_permute2x128_si256(lane_totals, lane_totals, 0x08));
    x = _mm256_add_epi8(x, carry);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), x);
    carry = _mm256_permute4x64_epi64(_mm256_shuffle_epi8(x, byte15), 0xff);
  }
  return i;
}
#endif

void UnfilterSub(const std::uint8_t* in, std::uint8_t* out, std::size_t n) {
  std::size_t i = 0;
  std::uint8_t left = 0;
#if defined(THREEDRO_UNFILTER_AVX2)
  if (n >= 32 && InflateSimdFlag().load(std::memory_order_relaxed)) {
    i = UnfilterSubAvx2(in, out, n);
    left = out[i - 1];
  }
#endif
#if defined(__SSE2__)
  // Prefix sum of 16 bytes in four shifted adds, plus the last byte of the previous 16.
  __m128i carry = _mm_set1_epi8(static_cast<char>(left));
  for (; i + 16 <= n; i += 16) {
    __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 1));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 2));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 4));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 8));
    x = _mm_add_epi8(x, carry);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), x);
    // Byte 15 into every lane.
    const __m128i hi = _mm_unpackhi_epi8(x, x);
    carry = _mm_shuffle_epi32(_mm_unpackhi_epi16(hi, hi), 0xff);
  }
  if (i > 0) left = out[i - 1];
#endif
  for (; i < n; ++i) out[i] = left = static_cast<std::uint8_t>(in[i] + left);
}

void UnfilterUp(const std::uint8_t* in, const std::uint8_t* prev, std::uint8_t* out,
                std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(in[i] + prev[i]);
}

void UnfilterAverage(const std::uint8_t* in, const std::uint8_t* prev, std::uint8_t* out,
                     std::size_t n) {
  unsigned left = 0;
  for (std::size_t i = 0; i < n; ++i) {
    left = static_cast<std::uint8_t>(in[i] + ((left + prev[i]) >> 1));
    out[i] = static_cast<std::uint8_t>(left);
  }
}

void UnfilterPaeth(const std::uint8_t* in, const std::uint8_t* prev, std::uint8_t* out,
                   std::size_t n) {
  int a = 0, c = 0;  // left and upper-left
  for (std::size_t i = 0; i < n; ++i) {
    const int b = prev[i];
    const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
    const int predictor = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
    a = static_cast<std::uint8_t>(in[i] + predictor);
    out[i] = static_cast<std::uint8_t>(a);
    c = b;
  }
}

}  // namespace

namespace {

// The CRC register after data, starting from `crc` (no inversions).
std::uint32_t RawCrc(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  const auto& t = Crc().t;
  for (; size >= 8; data += 8, size -= 8) {
    const std::uint32_t lo = Load32Le(data) ^ crc, hi = Load32Le(data + 4);
    crc = t[7][lo & 0xff] ^ t[6][(lo >> 8) & 0xff] ^ t[5][(lo >> 16) & 0xff] ^ t[4][lo >> 24] ^
          t[3][hi & 0xff] ^ t[2][(hi >> 8) & 0xff] ^ t[1][(hi >> 16) & 0xff] ^ t[0][hi >> 24];
  }
  for (; size > 0; ++data, --size) crc = t[0][(crc ^ *data) & 0xff] ^ (crc >> 8);
  return crc;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define THREEDRO_CRC_CLMUL 1
// Carry-less-multiply folding. Load 16 bytes little-endian into a 128-bit register X; with the
// CRC's bit order, bit j of X is the coefficient of x^(127 - j) of the block's polynomial, and
// each 64-bit half is a polynomial of degree < 64 in the same reflected order. PCLMULQDQ of two
// such halves A, B gives A * B * x in the 128-bit order. So moving a block D bits further on
// (multiplying by x^D) is: low half times (x^(D + 63) mod P), high half times (x^(D - 1) mod P),
// both congruent modulo P and short enough to fit 128 bits. Four blocks are folded in parallel
// over 64-byte strides, combined, and the last 16 bytes finished with the tables.

// x^n mod P in the reflected 64-bit layout above (the 32 remainder bits in the high half).
std::uint64_t XPowModP(int n) {
  std::uint32_t r = 1;  // normal order: bit d is the coefficient of x^d
  for (int i = 0; i < n; ++i) r = (r << 1) ^ ((r & 0x80000000u) ? 0x04C11DB7u : 0u);
  std::uint32_t reflected = 0;
  for (int d = 0; d < 32; ++d) reflected |= ((r >> d) & 1u) << (31 - d);
  return static_cast<std::uint64_t>(reflected) << 32;
}

struct FoldConstants {
  std::uint64_t k128_lo, k128_hi, k512_lo, k512_hi;
  bool clmul;
  FoldConstants()
      : k128_lo(XPowModP(128 + 63)),
        k128_hi(XPowModP(128 - 1)),
        k512_lo(XPowModP(512 + 63)),
        k512_hi(XPowModP(512 - 1)),
        clmul(__builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse2")) {}
};

const FoldConstants& Fold() {
  static const FoldConstants constants;
  return constants;
}

__attribute__((target("pclmul,sse2"))) inline __m128i FoldBlock(__m128i x, __m128i k) {
  return _mm_xor_si128(_mm_clmulepi64_si128(x, k, 0x00), _mm_clmulepi64_si128(x, k, 0x11));
}

// Folds data[0, size) (size >= 64, a multiple of 16) into 16 bytes with the same CRC register
// effect as the data starting from register `crc`; returns the register after them.
__attribute__((target("pclmul,sse2"))) std::uint32_t FoldCrc(const std::uint8_t* data,
                                                             std::size_t size, std::uint32_t crc) {
  const FoldConstants& f = Fold();
  const __m128i k128 =
      _mm_set_epi64x(static_cast<long long>(f.k128_hi), static_cast<long long>(f.k128_lo));
  const __m128i k512 =
      _mm_set_epi64x(static_cast<long long>(f.k512_hi), static_cast<long long>(f.k512_lo));
  const auto load = [](const std::uint8_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  };
  // Starting from register crc is the same as starting from 0 with crc XORed into the first
  // four bytes.
  __m128i x0 = _mm_xor_si128(load(data), _mm_cvtsi32_si128(static_cast<int>(crc)));
  __m128i x1 = load(data + 16), x2 = load(data + 32), x3 = load(data + 48);
  data += 64;
  size -= 64;
  for (; size >= 64; data += 64, size -= 64) {
    x0 = _mm_xor_si128(FoldBlock(x0, k512), load(data));
    x1 = _mm_xor_si128(FoldBlock(x1, k512), load(data + 16));
    x2 = _mm_xor_si128(FoldBlock(x2, k512), load(data + 32));
    x3 = _mm_xor_si128(FoldBlock(x3, k512), load(data + 48));
  }
  __m128i x = _mm_xor_si128(FoldBlock(x0, k128), x1);
  x = _mm_xor_si128(FoldBlock(x, k128), x2);
  x = _mm_xor_si128(FoldBlock(x, k128), x3);
  for (; size >= 16; data += 16, size -= 16) x = _mm_xor_si128(FoldBlock(x, k128), load(data));
  alignas(16) std::uint8_t last[16];
  _mm_store_si128(reinterpret_cast<__m128i*>(last), x);
  return RawCrc(last, 16, 0);
}
#endif

}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  crc = ~crc;
#if defined(THREEDRO_CRC_CLMUL)
  if (size >= 128 && Fold().clmul) {
    const std::size_t n = size & ~std::size_t{15};
    crc = FoldCrc(data, n, crc);
    data += n;
    size -= n;
  }
#endif
  return ~RawCrc(data, size, crc);
}

bool UnfilterRowBpp1(int filter, const std::uint8_t* in, const std::uint8_t* prev,
                     std::uint8_t* out, std::size_t n) {
  switch (filter) {
    case 0:
      std::memcpy(out, in, n);
      return true;
    case 1:
      UnfilterSub(in, out, n);
      return true;
    case 2:
      UnfilterUp(in, prev, out, n);
      return true;
    case 3:
      UnfilterAverage(in, prev, out, n);
      return true;
    case 4:
      UnfilterPaeth(in, prev, out, n);
      return true;
    default:
      return false;
  }
}

PngGray8Result DecodePngGray8(const std::uint8_t* data, std::size_t size, PngGray8Image* image) {
  if (size < sizeof kSignature || std::memcmp(data, kSignature, sizeof kSignature) != 0) {
    return PngGray8Result::kNotHandled;
  }
  std::size_t pos = sizeof kSignature;
  // Reads the chunk at pos: returns its type and payload, checks it fits in the file.
  struct Chunk {
    const std::uint8_t* type;
    const std::uint8_t* payload;
    std::uint32_t length;
    std::size_t offset;
  };
  const auto next_chunk = [&]() -> Chunk {
    if (size - pos < 8) {
      throw PngDecodeError("truncated (chunk header at byte " + std::to_string(pos) +
                           " runs past the end of the file)");
    }
    Chunk c{data + pos + 4, data + pos + 8, Load32Be(data + pos), pos};
    if (c.length > 0x7fffffffu) {
      throw PngDecodeError("chunk length " + std::to_string(c.length) + " at byte " +
                           std::to_string(pos) + " exceeds 2^31 - 1");
    }
    if (size - pos - 8 < std::size_t{c.length} + 4) {
      throw PngDecodeError("truncated (" + ChunkName(c.type) + " chunk at byte " +
                           std::to_string(pos) + " runs past the end of the file)");
    }
    pos += 12 + std::size_t{c.length};
    return c;
  };
  const auto check_crc = [](const Chunk& c) {
    const std::uint32_t stored = Load32Be(c.payload + c.length);
    if (Crc32(c.type, std::size_t{c.length} + 4) != stored) {
      throw PngDecodeError("CRC error in " + ChunkName(c.type) + " chunk at byte " +
                           std::to_string(c.offset));
    }
  };
  const Chunk ihdr = next_chunk();
  if (std::memcmp(ihdr.type, "IHDR", 4) != 0 || ihdr.length != 13) {
    throw PngDecodeError("the first chunk is not a 13-byte IHDR");
  }
  check_crc(ihdr);
  const std::uint32_t width = Load32Be(ihdr.payload), height = Load32Be(ihdr.payload + 4);
  const std::uint8_t* h = ihdr.payload + 8;  // depth, colour type, compression, filter, interlace
  if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu) {
    throw PngDecodeError("invalid image size " + std::to_string(width) + " x " +
                         std::to_string(height) + " (IHDR)");
  }
  if (h[0] != 8 || h[1] != 0 || h[2] != 0 || h[3] != 0 || h[4] != 0) {
    return PngGray8Result::kNotHandled;
  }
  const std::uint64_t filtered_size = (std::uint64_t{width} + 1) * height;
  if (filtered_size > kMaxFilteredBytes) return PngGray8Result::kNotHandled;

  // The IDAT payloads go into one buffer that only ever grows (no clearing scan after scan).
  std::vector<Chunk> idats;
  bool seen_idat = false, idat_done = false, seen_iend = false;
  std::size_t compressed_size = 0;
  while (pos < size) {
    const Chunk c = next_chunk();
    if (std::memcmp(c.type, "IDAT", 4) == 0) {
      if (idat_done) return PngGray8Result::kNotHandled;  // split image data: libpng decides
      check_crc(c);
      seen_idat = true;
      idats.push_back(c);
      compressed_size += c.length;
      continue;
    }
    idat_done = seen_idat;
    if (std::memcmp(c.type, "IEND", 4) == 0) {
      check_crc(c);
      seen_iend = true;
      break;
    }
    // Ancillary chunks (lower-case first letter) and a palette (ignored for grayscale, as libpng
    // does) are skipped; another critical chunk is for the general decoder to judge.
    if (!(c.type[0] & 0x20) && std::memcmp(c.type, "PLTE", 4) != 0) {
      return PngGray8Result::kNotHandled;
    }
  }
  if (!seen_idat) throw PngDecodeError("no IDAT chunk (no image data)");
  if (!seen_iend) throw PngDecodeError("truncated (no IEND chunk)");

  // DEFLATE expands at most 1032-fold (a 258-byte match in 2 bits), plus headers: a stream too
  // short for the image is rejected before the image buffers are allocated.
  if (filtered_size > 1032 * std::uint64_t{compressed_size} + 1024) {
    throw PngDecodeError("image data: " + std::to_string(compressed_size) +
                         " compressed bytes cannot hold a " + std::to_string(width) + " x " +
                         std::to_string(height) + " image (truncated or corrupt)");
  }
  std::vector<std::uint8_t>& compressed = image->compressed;
  if (compressed.size() < compressed_size) compressed.resize(compressed_size);
  std::size_t at = 0;
  for (const Chunk& c : idats) {
    if (c.length != 0) std::memcpy(compressed.data() + at, c.payload, c.length);
    at += c.length;
  }
  std::vector<std::uint8_t>& filtered = image->filtered;
  filtered.resize(static_cast<std::size_t>(filtered_size));
  try {
    ZlibInflate(compressed.data(), compressed_size, filtered.data(), filtered.size());
  } catch (const InflateError& e) {
    throw PngDecodeError(std::string("image data: ") + e.what());
  }
  const std::size_t cols = width, rows = height;
  image->pixels.resize(rows * cols);
  if (image->zero_row.size() != cols) image->zero_row.assign(cols, 0);
  const std::uint8_t* prev = image->zero_row.data();
  for (std::size_t r = 0; r < rows; ++r) {
    const std::uint8_t* row = filtered.data() + r * (cols + 1);
    std::uint8_t* out = image->pixels.data() + r * cols;
    if (!UnfilterRowBpp1(row[0], row + 1, prev, out, cols)) {
      throw PngDecodeError("invalid filter type " + std::to_string(row[0]) + " in row " +
                           std::to_string(r));
    }
    prev = out;
  }
  image->rows = static_cast<int>(rows);
  image->cols = static_cast<int>(cols);
  return PngGray8Result::kDecoded;
}

}  // namespace threedro::core
