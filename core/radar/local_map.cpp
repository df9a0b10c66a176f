#include "core/radar/local_map.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

namespace threedro::core {
namespace {

void ShiftInPlace(cv::Mat* m, int dr, int dc) {
  const int n = m->rows;
  const int c0 = std::max(0, -dc), c1 = std::min(n, n - dc);
  auto row = [&](int r) {
    float* dst = m->ptr<float>(r);
    const int src_r = r + dr;
    if (src_r < 0 || src_r >= n || c1 <= c0) {
      std::fill(dst, dst + n, 0.0f);
      return;
    }
    std::memmove(dst + c0, m->ptr<float>(src_r) + c0 + dc, sizeof(float) * (c1 - c0));
    std::fill(dst, dst + c0, 0.0f);
    std::fill(dst + c1, dst + n, 0.0f);
  };
  if (dr >= 0) {
    for (int r = 0; r < n; ++r) row(r);
  } else {
    for (int r = n - 1; r >= 0; --r) row(r);
  }
}

}  // namespace

LocalMap::LocalMap(const LocalMapConfig& config) : config_(config) {
  if (!(config.resolution_m > 0) || !(config.max_range_m > config.resolution_m) ||
      !(config.alpha > 0 && config.alpha <= 1) || config.recentre_margin_m < 0) {
    throw std::invalid_argument("LocalMap: invalid config (resolution, max range, alpha, margin)");
  }
  half_cells_ = static_cast<int>(
      std::ceil((config.max_range_m + config.recentre_margin_m) / config.resolution_m));
  const int n = 2 * half_cells_ + 1;
  raw_ = cv::Mat::zeros(n, n, CV_32F);
  blurred_ = cv::Mat::zeros(n, n, CV_32F);
}

Eigen::Vector2d LocalMap::centre_m() const {
  return {origin_x_m_ + half_cells_ * config_.resolution_m,
          origin_y_m_ + half_cells_ * config_.resolution_m};
}

bool LocalMap::Recentre(const Eigen::Vector2d& p) {
  const double res = config_.resolution_m;
  // Snap the origin to a whole multiple of the resolution: cells keep fixed world positions.
  const double new_ox = (std::round(p.x() / res) - half_cells_) * res;
  const double new_oy = (std::round(p.y() / res) - half_cells_) * res;
  if (!anchored_) {
    origin_x_m_ = new_ox;
    origin_y_m_ = new_oy;
    anchored_ = true;
    return true;
  }
  const Eigen::Vector2d off = p - centre_m();
  if (std::max(std::abs(off.x()), std::abs(off.y())) <= config_.recentre_margin_m) return false;
  const int dr = static_cast<int>(std::lround((new_ox - origin_x_m_) / res));
  const int dc = static_cast<int>(std::lround((new_oy - origin_y_m_) / res));
  // In place (no 36 MB allocation and first touch per grid): new(r, c) = old(r + dr, c + dc), rows
  // visited in the order that reads each source row before it is overwritten.
  for (cv::Mat* m : {&raw_, &blurred_}) ShiftInPlace(m, dr, dc);
  origin_x_m_ = new_ox;
  origin_y_m_ = new_oy;
  return true;
}

void LocalMap::Update(const PlacedScan& scan, const Pose2& T_world_centre) {
  if (scan.image == nullptr || scan.image->rows() == 0 ||
      static_cast<int>(scan.T_world_sensor.size()) != scan.image->rows() ||
      !(scan.resolution_m > 0) ||
      (!scan.range_shift_m.empty() && scan.range_shift_m.size() != scan.T_world_sensor.size())) {
    throw std::invalid_argument("LocalMap::Update: inconsistent scan");
  }
  Recentre(T_world_centre.r_m);
  const int M = static_cast<int>(scan.image->rows());
  const int B = static_cast<int>(scan.image->cols());
  const double res = config_.resolution_m;
  const double r_max = config_.update_range_m > 0
                           ? std::min(config_.update_range_m, config_.max_range_m)
                           : config_.max_range_m;
  const double r_min2 = config_.min_range_m * config_.min_range_m, r_max2 = r_max * r_max;
  const double az_step = 2.0 * M_PI / M;
  const float a = num_updates_ == 0 ? 1.0f : static_cast<float>(config_.alpha);

  // Per row: world -> sensor transform.
  std::vector<Eigen::Matrix2d> C_s_w(M);
  std::vector<Eigen::Vector2d> r_s_w(M);
  for (int i = 0; i < M; ++i) {
    const Pose2 inv = scan.T_world_sensor[i].Inverse();
    C_s_w[i] = inv.C();
    r_s_w[i] = inv.r_m;
  }
  const Eigen::Matrix2d C_c_w = T_world_centre.C().transpose();
  const Eigen::Vector2d& pc = T_world_centre.r_m;
  const double inv_res_bins = 1.0 / scan.resolution_m;

  const int rc = static_cast<int>(std::lround((pc.x() - origin_x_m_) / res));
  const int cc = static_cast<int>(std::lround((pc.y() - origin_y_m_) / res));
  const int span = static_cast<int>(std::ceil(r_max / res)) + 1;
  const int n = raw_.rows;
  const int row_lo = std::max(0, rc - span), row_hi = std::min(n - 1, rc + span);
  const int col_lo = std::max(0, cc - span), col_hi = std::min(n - 1, cc + span);
  const float* img = scan.image->data();

  // Support of the scan: blocks of kBlock cells near a non-zero pixel (dilated to cover the
  // bilinear interpolation across the azimuth gap, ~1.3 m at 80 m, and the Doppler shift). Cells
  // outside it sample 0 and only decay, which skips the polar lookup for most of the map.
  constexpr int kBlock = 10;
  const int nb = (row_hi - row_lo) / kBlock + 1, mb = (col_hi - col_lo) / kBlock + 1;
  std::vector<unsigned char> support(static_cast<size_t>(nb) * mb, 0);
  const int dil = static_cast<int>(std::ceil(3.0 / (kBlock * res)));
  for (int i = 0; i < M; ++i) {
    const float* row = img + static_cast<size_t>(i) * B;
    const Pose2& T = scan.T_world_sensor[i];
    const double az = scan.azimuth0_rad + i * az_step;
    const Eigen::Vector2d u = T.C() * Eigen::Vector2d(std::cos(az), std::sin(az));
    int last_b = -1, last_c = -1;
    for (int j = 0; j < B; ++j) {
      if (row[j] <= 0.0f) continue;
      const double range = j * scan.resolution_m + scan.range_offset_m;
      if (range > r_max + 3.0) break;
      const Eigen::Vector2d p = T.r_m + u * range;
      const int br = static_cast<int>(std::floor(((p.x() - origin_x_m_) / res - row_lo) / kBlock));
      const int bc = static_cast<int>(std::floor(((p.y() - origin_y_m_) / res - col_lo) / kBlock));
      if (br == last_b && bc == last_c) continue;
      last_b = br;
      last_c = bc;
      for (int a = std::max(0, br - dil); a <= std::min(nb - 1, br + dil); ++a) {
        for (int b = std::max(0, bc - dil); b <= std::min(mb - 1, bc + dil); ++b) {
          support[static_cast<size_t>(a) * mb + b] = 1;
        }
      }
    }
  }

  // The rows of the grid are independent: blocks of rows go to the worker threads.
  const double ccw00 = C_c_w(0, 0), ccw01 = C_c_w(0, 1), ccw10 = C_c_w(1, 0), ccw11 = C_c_w(1, 1);
  const double az0 = scan.azimuth0_rad;
  const double inv_az_step = 1.0 / az_step;
  const bool has_shift = !scan.range_shift_m.empty();
  auto update_rows = [&](int r_begin, int r_end) {
    for (int r = r_begin; r < r_end; ++r) {
      float* out = raw_.ptr<float>(r);
      const double x = origin_x_m_ + r * res;
      const double dx = x - pc.x();
      const double dx2 = dx * dx;
      if (dx2 > r_max2) continue;
      // Columns of the chord of the outer circle (one cell of slack; the exact test is below).
      const double half_m = std::sqrt(r_max2 - dx2);
      const int c_a =
          std::max(col_lo, static_cast<int>(std::floor((pc.y() - half_m - origin_y_m_) / res)) - 1);
      const int c_b =
          std::min(col_hi, static_cast<int>(std::ceil((pc.y() + half_m - origin_y_m_) / res)) + 1);
      const unsigned char* sup = support.data() + static_cast<size_t>((r - row_lo) / kBlock) * mb;
      for (int c = c_a; c <= c_b; ++c) {
        const double y = origin_y_m_ + c * res;
        const double dy = y - pc.y();
        const double d2 = dx2 + dy * dy;
        if (d2 < r_min2 || d2 > r_max2) continue;
        if (!sup[(c - col_lo) / kBlock]) {
          out[c] *= (1.0f - a);
          continue;
        }
        // The row this cell's azimuth falls on (in the centre frame), then the exact polar
        // coordinates in that row's sensor frame.
        const double dcx = ccw00 * dx + ccw01 * dy, dcy = ccw10 * dx + ccw11 * dy;
        const double fi = (std::atan2(dcy, dcx) - az0) * inv_az_step;
        int i = static_cast<int>(std::floor(fi + 0.5)) % M;
        if (i < 0) i += M;
        const Eigen::Matrix2d& C = C_s_w[i];
        const double sx = C(0, 0) * x + C(0, 1) * y + r_s_w[i].x();
        const double sy = C(1, 0) * x + C(1, 1) * y + r_s_w[i].y();
        const double range = std::sqrt(sx * sx + sy * sy);
        double frow = (std::atan2(sy, sx) - az0) * inv_az_step;
        frow -= M * std::floor(frow / M);  // [0, M)
        const double shift = has_shift ? scan.range_shift_m[i] : 0.0;
        const double fbin = (range + shift - scan.range_offset_m) * inv_res_bins;
        float sample = 0.0f;
        if (fbin >= 0.0 && fbin < B - 1) {
          const int i0 = std::min(static_cast<int>(frow), M - 1);
          const int i1 = (i0 + 1) % M;  // wrap: the last row meets the first
          const int b0 = static_cast<int>(fbin);
          const float fr = static_cast<float>(frow - i0), fb = static_cast<float>(fbin - b0);
          const float* p0 = img + static_cast<size_t>(i0) * B + b0;
          const float* p1 = img + static_cast<size_t>(i1) * B + b0;
          const float v0 = p0[0] + fb * (p0[1] - p0[0]);
          const float v1 = p1[0] + fb * (p1[1] - p1[0]);
          sample = v0 + fr * (v1 - v0);
        }
        out[c] = (1.0f - a) * out[c] + a * sample;
      }
    }
  };
  const int threads = std::max(1, config_.threads);
  if (threads == 1) {
    update_rows(row_lo, row_hi + 1);
  } else {
    // Interleaved chunks balance the uneven support.
    constexpr int kChunk = 32;
    std::atomic<int> next(row_lo);
    auto worker = [&] {
      for (int r0 = next.fetch_add(kChunk); r0 <= row_hi; r0 = next.fetch_add(kChunk)) {
        update_rows(r0, std::min(row_hi + 1, r0 + kChunk));
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  }
  ++num_updates_;

  // Refresh the blurred copy where the map changed (3x3 Gaussian, sigma 0.8 as torchvision's
  // default for a 3-tap kernel), one cell wider so that the border reads its neighbours.
  const cv::Rect roi(cv::Point(std::max(0, col_lo - 1), std::max(0, row_lo - 1)),
                     cv::Point(std::min(n, col_hi + 2), std::min(n, row_hi + 2)));
  cv::GaussianBlur(raw_(roi), blurred_(roi), cv::Size(3, 3), 0.8, 0.8, cv::BORDER_REFLECT_101);
  double raw_max = 0.0, blur_max = 0.0;
  cv::minMaxLoc(raw_(roi), nullptr, &raw_max);
  cv::minMaxLoc(blurred_(roi), nullptr, &blur_max);
  scale_ = blur_max > 0.0 ? static_cast<float>(raw_max / blur_max) : 1.0f;
}

void LocalMap::Clear() {
  raw_.setTo(0.0f);
  blurred_.setTo(0.0f);
  num_updates_ = 0;
  anchored_ = false;
  scale_ = 1.0f;
}

MapView LocalMap::RegistrationView() const {
  MapView v;
  v.data = blurred_.ptr<float>(0);
  v.rows = blurred_.rows;
  v.cols = blurred_.cols;
  v.stride = static_cast<int>(blurred_.step1());
  v.origin_x_m = origin_x_m_;
  v.origin_y_m = origin_y_m_;
  v.resolution_m = config_.resolution_m;
  v.scale = scale_;
  return v;
}

namespace {
float Sample(const cv::Mat& m, double ox, double oy, double res, const Eigen::Vector2d& p) {
  return static_cast<float>(BilinearSample(m.ptr<float>(0), m.rows, m.cols,
                                           static_cast<int>(m.step1()), (p.x() - ox) / res,
                                           (p.y() - oy) / res));
}
}  // namespace

float LocalMap::RawAt(const Eigen::Vector2d& p) const {
  return Sample(raw_, origin_x_m_, origin_y_m_, config_.resolution_m, p);
}

float LocalMap::RegistrationAt(const Eigen::Vector2d& p) const {
  return scale_ * Sample(blurred_, origin_x_m_, origin_y_m_, config_.resolution_m, p);
}

}  // namespace threedro::core
