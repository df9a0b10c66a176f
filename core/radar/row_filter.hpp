// Row kernels of the radar preprocessing (GP interpolation, range blur, row statistics), written
// for speed but with the exact floating-point operation order of the plain loops they replace:
// every output element is accumulated in the same sequence of IEEE float/double operations, so
// results are bit-identical to the scalar reference on every instruction set (no FMA, no
// reassociation; lanes only run different elements side by side). On x86-64 Linux each kernel
// is compiled twice (AVX2 and baseline SSE2); a call takes the AVX2 build where the CPU has it.
#pragma once

#include <cstdint>

namespace threedro::core {

// out[c] = sum over r in [0, num_src), then t in [0, taps), of weights[r][t] * src[r][c + t],
// accumulated from 0.0f in exactly that order, for c in [0, width). Returns the maximum of
// out[0, width) and 0 (as std::max(0.0f, ...) in increasing c would).
float CorrelateRows(const float* const* src, const float* const* weights, int num_src, int taps,
                    int width, float* out);

// CorrelateRows for one source row (num_src = 1), the same bits, but each block of outputs whose
// inputs are all zeros (of either sign) is stored as +0.0f without multiplying: every product is
// then a zero and the sum starts from +0.0f, so it is +0.0f. weights must be finite. For the range
// blur of a thresholded row, whose blocks are mostly zero (~87 % of 32 bins on Boreas-RT).
float CorrelateRowSparse(const float* src, const float* weights, int taps, int width, float* out);
// SubtractClampRow(x, width + taps - 1, threshold, s) then CorrelateRowSparse(s, ...), the same
// bits, in one pass: a block of 32 outputs whose inputs are all <= threshold (all clamp to a zero)
// is stored as +0.0f without clamping them, and +0.0f is stored into zero_copy there too (unless
// it is null); with store_zero_blocks false such a block is not stored at all (the caller knows
// the outputs are +0.0f there already). The others' inputs are clamped into scratch (room for
// width + taps - 1 floats) and correlated from there. Lists the outputs it computed, the only
// ones that can be nonzero, as ranges [ranges[2 k], ranges[2 k + 1]), k < *num_ranges,
// increasing, adjacent ones merged (room for 2 * (width / 32 + 1) ints). Returns the maximum of
// out and 0.
float ThresholdCorrelateRowRanges(const float* x, float threshold, const float* weights, int taps,
                                  int width, float* out, float* zero_copy, bool store_zero_blocks,
                                  float* scratch, int* ranges, int* num_ranges);

// Row mean and unbiased variance in double as ThresholdRow has always computed them: four
// interleaved partial sums (element c goes to sum c % 4, the tail to sum 0) of x - x[0] and of
// its square, combined as s0 + s1 + s2 + s3. n >= 1.
struct RowMoments {
  double mean = 0.0;
  double var = 0.0;
};
RowMoments ComputeRowMoments(const float* x, int n);

// CorrelateRows (width >= 1), also returning ComputeRowMoments(out, width) (the same bits),
// summed while the row is produced instead of in a second pass.
RowMoments CorrelateRowsMoments(const float* const* src, const float* const* weights, int num_src,
                                int taps, int width, float* out);

// Sum in double of PowerOfByte(x[j]) (core/types.hpp) over j in [0, n), n < 2^22: the exact sum
// (every partial sum is exact, see row_filter.cpp), so the same double as any serial sum.
double SumPowerBytes(const std::uint8_t* x, int n);

// y[c] = max(x[c] - threshold, 0.0f) for c in [0, n); y may equal x.
void SubtractClampRow(const float* x, int n, float threshold, float* y);
// y[c] = x[c] - value for c in [0, n); y may equal x.
void SubtractRow(const float* x, int n, float value, float* y);
// y[c] = PowerOfByte(x[c]) - value for c in [0, n): SubtractRow of the powers, the same bits.
// With value 0.0f it gives the powers themselves (p - 0.0f is p for p >= 0, +0.0f for +0.0f).
void SubtractPowerBytes(const std::uint8_t* x, int n, float value, float* y);

// Sets x[0, n) to +0.0f, writing only when some element is not already +0.0f: a recycled
// buffer's out-of-window bins are zero already, and reading them costs about half the memory
// traffic of rewriting them.
void ZeroRow(float* x, int n);

// x[c] *= scale for c in [0, n).
void ScaleRow(float* x, int n, float scale);
// The same, also storing the scaled row into copy[0, n) (the registered image's row).
void ScaleRowAndCopy(float* x, int n, float scale, float* copy);
// ScaleRow (copy null) or ScaleRowAndCopy over the ranges of ThresholdCorrelateRowRanges only.
void ScaleRanges(float* x, const int* ranges, int num_ranges, float scale, float* copy);

}  // namespace threedro::core
