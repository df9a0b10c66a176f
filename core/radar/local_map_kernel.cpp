#include "core/radar/local_map_kernel.hpp"

#include <emmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/radar/kernel_clones.hpp"

namespace threedro::core {
namespace {

using namespace kernel;  // NOLINT: the vector types

constexpr int kLanes = 4;
static_assert(kMapBlockCells == kLanes, "a lane group is one block column");

// Correctly rounded square roots (the vector extensions have none; SSE2 has).
__attribute__((always_inline)) inline void Sqrt4(const V4d& v, V4d* out) {
  const V2d lo = {v[0], v[1]}, hi = {v[2], v[3]};
  const V2d s_lo = (V2d)_mm_sqrt_pd((__m128d)lo), s_hi = (V2d)_mm_sqrt_pd((__m128d)hi);
  *out = V4d{s_lo[0], s_lo[1], s_hi[0], s_hi[1]};
}

// Bit l set when lane l of the mask is set.
__attribute__((always_inline)) inline unsigned LaneBits(const V4l& m) {
  const V4i m32 = __builtin_convertvector(m, V4i);
  return static_cast<unsigned>(_mm_movemask_ps((__m128)m32));
}

// Linear interpolation of `row` at the fractional bins fb where ok (else 0), exactly as
// row[b0] + w * (row[b0 + 1] - row[b0]) with b0 = (int)fb, w = (float)(fb - b0).
__attribute__((always_inline)) inline void Interpolate(const float* row, const V4d& fb,
                                                       const V4l& ok, V4f* out) {
  const V4d zero = {};
  const V4d f = ok ? fb : zero;  // index 0 where not ok: a valid read, discarded below
  const V4i b0 = __builtin_convertvector(f, V4i);
  const V4f w = __builtin_convertvector(f - __builtin_convertvector(b0, V4d), V4f);
  const V4f v0 = {row[b0[0]], row[b0[1]], row[b0[2]], row[b0[3]]};
  const V4f v1 = {row[b0[0] + 1], row[b0[1] + 1], row[b0[2] + 1], row[b0[3] + 1]};
  const V4f d = v1 - v0;
  const V4f wd = w * d;
  const V4f v = v0 + wd;
  const V4i ok_i = __builtin_convertvector(ok, V4i);
  const V4f zf = {};
  *out = ok_i ? v : zf;
}

}  // namespace

THREEDRO_RADAR_KERNEL(float, SampleGapRun, (const GapRunArgs& g, float raw_max), (g, raw_max)) {
  if (g.bins < 2) return raw_max;  // no bin pair to interpolate: every sample is 0
  const MapRay& ra = g.a;
  const MapRay& rb = g.b;
  const double res = g.res_m;
  const double inv_res = 1.0 / res;
  const V4d iota = {0.0, 1.0, 2.0, 3.0};
  const V4d zero = {};
  const V4d one = zero + 1.0;
  const double last_bin = g.bins - 1;
  const V4f zf = {};
  V4f mx4 = zf;
  // Slopes of the rays (y per x), for the columns between them on each grid row: computed once
  // instead of a division per row and ray. Rounding moves those bounds by far less than the one
  // cell of slack they keep (the exact side tests decide), so the cells are the same.
  const bool a_pos = ra.ux > 1e-9, a_neg = ra.ux < -1e-9;
  const bool b_pos = rb.ux > 1e-9, b_neg = rb.ux < -1e-9;
  const double slope_a = a_pos || a_neg ? ra.uy / ra.ux : 0.0;
  const double slope_b = b_pos || b_neg ? rb.uy / rb.ux : 0.0;
  for (int r = g.row_first; r <= g.row_last; ++r) {
    float* out = g.grid + static_cast<size_t>(r) * g.cols;
    const double x = g.origin_x_m + r * res;
    const double ex = x - ra.px, fx = x - rb.px, dx = x - g.centre_x_m;
    // Columns between the two rays on this grid row (one cell of slack; the exact side tests
    // below decide).
    double ylo = -1e300, yhi = 1e300;
    if (a_pos) ylo = std::max(ylo, ra.py + slope_a * ex);
    if (a_neg) yhi = std::min(yhi, ra.py + slope_a * ex);
    if (b_pos) yhi = std::min(yhi, rb.py + slope_b * fx);
    if (b_neg) ylo = std::max(ylo, rb.py + slope_b * fx);
    int c_first = g.col_first, c_last = g.col_last;
    if (ylo > -1e299) {
      c_first = std::max(c_first, static_cast<int>(std::floor((ylo - g.origin_y_m) * inv_res)) - 1);
    }
    if (yhi < 1e299) {
      c_last = std::min(c_last, static_cast<int>(std::ceil((yhi - g.origin_y_m) * inv_res)) + 1);
    }
    if (c_first > c_last) continue;
    // Per-row terms of the per-cell expressions (each the same product the cell loop formed).
    const double uyex = ra.uy * ex, uxex = ra.ux * ex, exex = ex * ex;
    // Columns at a range from a's origin in [lo, hi): |y - a.py| between sqrt(lo2 - ex^2) and
    // sqrt(hi2 - ex^2), one cell of slack (the exact range test decides). exex >= hi2 leaves no
    // cell, as exex + ey * ey >= exex.
    {
      const double outer2 = g.hi2 - exex;
      if (!(outer2 > 0.0)) continue;
      const double outer = std::sqrt(outer2);
      const double inner2 = g.lo2 - exex;
      const double inner = inner2 > 0.0 ? std::sqrt(inner2) : 0.0;
      auto col_lo = [&](double y) {
        return static_cast<int>(std::floor((y - g.origin_y_m) * inv_res)) - 1;
      };
      auto col_hi = [&](double y) {
        return static_cast<int>(std::ceil((y - g.origin_y_m) * inv_res)) + 1;
      };
      // The two intervals of the row inside the ring, each clipped to [c_first, c_last].
      const int l0 = std::max(c_first, col_lo(ra.py - outer));
      const int l1 = std::min(c_last, col_hi(ra.py - inner));
      const int u0 = std::max(c_first, col_lo(ra.py + inner));
      const int u1 = std::min(c_last, col_hi(ra.py + outer));
      const bool has_l = l0 <= l1, has_u = u0 <= u1;
      if (!has_l && !has_u) continue;
      c_first = has_l ? l0 : u0;
      c_last = has_u ? u1 : l1;
    }
    const double buyfx = rb.uy * fx, fxfx = fx * fx, dxdx = dx * dx;
    const MapRay& ea = g.end_a;
    const MapRay& eb = g.end_b;
    const double e_uy_a = ea.uy * (x - ea.px), e_uy_b = eb.uy * (x - eb.px),
                 e_ux_b = eb.ux * (x - eb.px);
    const V4d c_last_d = zero + static_cast<double>(c_last);
    const int key_row = (r / kMapBlockCells) * g.blocks_per_row;
    for (int c = c_first; c <= c_last; c += kLanes) {
      const V4d cd = iota + static_cast<double>(c);
      const V4d y = g.origin_y_m + cd * res;
      const V4d ey = y - ra.py;
      const V4d cross_a = ra.ux * ey - uyex;
      const V4d fy = y - rb.py;
      const V4d cross_b = rb.ux * fy - buyfx;
      const V4d range2_a = exex + ey * ey;
      const V4d dot_a = uxex + ra.uy * ey;
      const V4d dy = y - g.centre_y_m;
      const V4d d2 = dxdx + dy * dy;
      // The scalar loop's tests, negated as written so that they decide alike.
      V4l m = (cd <= c_last_d) & ~(cross_a < 0.0) & ~(cross_b >= 0.0) & ~(range2_a < g.lo2) &
              ~(range2_a >= g.hi2) & ~(dot_a <= 0.0) & ~(d2 < g.r_min2) & ~(d2 > g.r_max2);
      if (g.end_test) {
        const V4l in_end = (ea.ux * (y - ea.py) - e_uy_a >= 0.0) &
                           (eb.ux * (y - eb.py) - e_uy_b < 0.0) &
                           (e_ux_b + eb.uy * (y - eb.py) > 0.0);
        m &= ~in_end;
      }
      if (LaneBits(m) == 0) continue;
      // Fraction of the way from row a to row b (angle at a's origin; tiny, so atan's series),
      // and the bin on each row at that row's own range.
      const V4d tq = cross_a / dot_a;
      const V4d ang = tq * (1.0 + tq * tq * (-1.0 / 3.0 + tq * tq * 0.2));
      V4d q = ang * g.inv_gap;
      q = zero < q ? q : zero;  // std::max(0.0, q)
      q = q < one ? q : one;    // std::min(1.0, q)
      const V4f fr = __builtin_convertvector(q, V4f);
      V4d root_a, root_b;
      Sqrt4(range2_a, &root_a);
      const V4d range2_b = fxfx + fy * fy;
      Sqrt4(range2_b, &root_b);
      const V4d fb_a = (root_a - g.sa) * g.inv_bin_m;
      const V4d fb_b = (root_b + rb.shift - g.range_offset_m) * g.inv_bin_m;
      const V4l ok_a = m & (fb_a >= 0.0) & (fb_a < last_bin);
      const V4l ok_b = m & (fb_b >= 0.0) & (fb_b < last_bin);
      if (LaneBits(ok_a | ok_b) == 0) continue;
      V4f va, vb;
      Interpolate(g.row_a, fb_a, ok_a, &va);
      Interpolate(g.row_b, fb_b, ok_b, &vb);
      const V4f dv = vb - va;
      const V4f frdv = fr * dv;
      const V4f sample = va + frdv;
      const V4i write = __builtin_convertvector(m, V4i) & (sample > zf);
      const unsigned bits = static_cast<unsigned>(_mm_movemask_ps((__m128)write));
      if (bits == 0) continue;
      const V4f add = g.inc * sample;
      if (bits == 0xFu) {
        // All four cells are written (and inside [c, c_last]).
        V4f cur;
        std::memcpy(&cur, out + c, sizeof cur);
        const V4f next = cur + add;
        std::memcpy(out + c, &next, sizeof next);
        mx4 = mx4 < next ? next : mx4;
      } else {
        // Only the written cells: a neighbour may belong to a gap of another thread.
        for (int l = 0; l < kLanes; ++l) {
          if (bits >> l & 1u) {
            out[c + l] += add[l];
            raw_max = std::max(raw_max, out[c + l]);
          }
        }
      }
      // The written cells' blocks: one, or two when the group straddles a block boundary.
      const unsigned first = static_cast<unsigned>(c) + __builtin_ctz(bits);
      const unsigned last = static_cast<unsigned>(c) + 31u - __builtin_clz(bits);
      const int key0 = key_row + static_cast<int>(first / kMapBlockCells);
      const int key1 = key_row + static_cast<int>(last / kMapBlockCells);
      if (!g.marks[key0]) {
        g.marks[key0] = 1;
        g.dirty->push_back(key0);
      }
      if (key1 != key0 && !g.marks[key1]) {
        g.marks[key1] = 1;
        g.dirty->push_back(key1);
      }
    }
  }
  for (int l = 0; l < kLanes; ++l) raw_max = std::max(raw_max, mx4[l]);
  return raw_max;
}

THREEDRO_RADAR_KERNEL(void, AppendPositiveRuns, (const float* x, int n, std::vector<BinRun>* runs),
                      (x, n, runs)) {
  // 64 bins at a time as a bit mask (bit set: not <= 0, as the scalar test), runs found with
  // bit scans: no branch per bin.
  const __m128 zero = _mm_setzero_ps();
  int open = -1;  // first bin of a run still open at the end of the previous chunk
  for (int j = 0; j < n; j += 64) {
    const int len = std::min(64, n - j);
    std::uint64_t pos = 0;
    int l = 0;
    for (; l + 4 <= len; l += 4) {
      const __m128 v = _mm_loadu_ps(x + j + l);
      const unsigned le = static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(v, zero)));
      pos |= static_cast<std::uint64_t>(~le & 0xFu) << l;
    }
    for (; l < len; ++l) pos |= static_cast<std::uint64_t>(!(x[j + l] <= 0.0f)) << l;
    int b = 0;  // bits below b are done
    while (b < len) {
      if (open < 0) {
        const std::uint64_t rest = b < 64 ? pos >> b : 0;
        if (rest == 0) break;
        b += __builtin_ctzll(rest);
        open = j + b;
      }
      // The run goes on to the first clear bit at or after b.
      const std::uint64_t clear = b < 64 ? ~pos >> b : 0;
      if (clear == 0 || b + __builtin_ctzll(clear) >= len) break;  // continues past the chunk
      b += __builtin_ctzll(clear);
      runs->push_back({open, j + b - 1});
      open = -1;
    }
  }
  if (open >= 0) runs->push_back({open, n - 1});
}

namespace {

// h(row) at the 8 cells from p, as k1 * (p[-1] + p[1]) + k0 * p[0].
__attribute__((always_inline)) inline void Horizontal8(const float* p, float k0, float k1, V8f* h) {
  V8f l, m, r;
  std::memcpy(&l, p - 1, sizeof l);
  std::memcpy(&m, p, sizeof m);
  std::memcpy(&r, p + 1, sizeof r);
  const V8f s = l + r;
  const V8f a = k1 * s;
  const V8f b = k0 * m;
  *h = a + b;
}

}  // namespace

THREEDRO_RADAR_KERNEL(float, BlurRowSpan,
                      (const float* up, const float* mid, const float* dn, float* out, int c0,
                       int c1, float k0, float k1, float mx),
                      (up, mid, dn, out, c0, c1, k0, k1, mx)) {
  const V8f zero = {};
  V8f mx8 = zero + mx;
  int c = c0;
  for (; c + 8 <= c1; c += 8) {
    V8f h0, h1, h2;
    Horizontal8(up + c, k0, k1, &h0);
    Horizontal8(mid + c, k0, k1, &h1);
    Horizontal8(dn + c, k0, k1, &h2);
    const V8f s = h0 + h2;
    const V8f a = k1 * s;
    const V8f b = k0 * h1;
    const V8f o = a + b;
    std::memcpy(out + c, &o, sizeof o);
    mx8 = mx8 < o ? o : mx8;
  }
  for (int l = 0; l < 8; ++l) mx = std::max(mx, mx8[l]);
  for (; c < c1; ++c) {
    const float h0 = k1 * (up[c - 1] + up[c + 1]) + k0 * up[c];
    const float h1 = k1 * (mid[c - 1] + mid[c + 1]) + k0 * mid[c];
    const float h2 = k1 * (dn[c - 1] + dn[c + 1]) + k0 * dn[c];
    out[c] = k1 * (h0 + h2) + k0 * h1;
    mx = std::max(mx, out[c]);
  }
  return mx;
}

}  // namespace threedro::core
