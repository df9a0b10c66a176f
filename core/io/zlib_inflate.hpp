// A zlib-stream (RFC 1950) + DEFLATE (RFC 1951) decoder for the case where the decoded size is
// known up front (PNG image data: rows * (1 + row bytes)). Written for speed on the radar scans;
// see docs/png_decoder.md.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace threedro::core {

// Malformed or truncated zlib/DEFLATE data; what() says what is wrong.
class InflateError : public std::runtime_error {
 public:
  explicit InflateError(const std::string& what) : std::runtime_error(what) {}
};

// Decodes the zlib stream in in[0, in_size) into out[0, out_size). The stream must decode to
// exactly out_size bytes and end with a matching Adler-32; bytes after the trailer are ignored.
// Returns the number of input bytes the stream occupied (header to trailer). Throws InflateError
// for a bad header, preset dictionary, invalid or over-subscribed codes, distances too far back,
// too much or too little data, truncated input or a bad Adler-32. Never reads or writes outside
// the two buffers. out may be null when out_size is 0.
std::size_t ZlibInflate(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out,
                        std::size_t out_size);

// Adler-32 (RFC 1950 section 8.2) of data[0, size), continuing from `adler` (1 for a new stream).
std::uint32_t Adler32(const std::uint8_t* data, std::size_t size, std::uint32_t adler = 1);

// Whether the decoder takes its x86-64 AVX2/BMI2 builds (the fast loop, the literal-slot table
// builder, Adler-32): true where the CPU has both. Tests switch it off to check that the baseline
// builds decode the same; nothing else should touch it.
std::atomic<bool>& InflateSimdFlag();

}  // namespace threedro::core
