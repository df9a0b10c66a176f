#include "solvers/scene_conditioning.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace threedro::solvers {

double SceneConditioning(const factors::DirectPixels& px, const Eigen::Vector2d& along,
                         const SceneConditioningConfig& config) {
  if (px.num_pixels() == 0) return 0.0;
  double max_range = 0.0;
  for (double r : px.range_m) max_range = std::max(max_range, r);
  const double cell = config.cell_m;
  const double reach = max_range + config.step_m + 2.0 * cell;
  const int n = static_cast<int>(std::ceil(2.0 * reach / cell)) + 1;
  std::vector<float> grid(static_cast<size_t>(n) * n, 0.0f);
  // The pixels of every other row are splatted (bilinearly, the kernel the samples read back
  // with; neighbouring azimuths lie well inside a cell of each other), and an evenly spread subset
  // of them samples the grid: the figure is a ratio of sums over thousands of pixels, and using
  // every pixel cost milliseconds per scan. Grid coordinates are positive: truncation is floor.
  size_t used = 0;
  for (int i = 0; i < px.num_rows(); i += 2) {
    used += static_cast<size_t>(px.row_begin[i + 1] - px.row_begin[i]);
  }
  const size_t stride =
      std::max<size_t>(1, used / static_cast<size_t>(std::max(1, config.max_samples)));
  std::vector<Eigen::Vector2d> probe;  // grid coordinates (cell centres at integers)
  std::vector<double> probe_w;
  probe.reserve(used / stride + 1);
  probe_w.reserve(used / stride + 1);
  const float inv_cell = static_cast<float>(1.0 / cell), offset = static_cast<float>(reach / cell);
  size_t seen = 0;
  for (int i = 0; i < px.num_rows(); i += 2) {
    const float ux = static_cast<float>(px.u[i].x()) * inv_cell;
    const float uy = static_cast<float>(px.u[i].y()) * inv_cell;
    for (int j = px.row_begin[i]; j < px.row_begin[i + 1]; ++j, ++seen) {
      const size_t k = static_cast<size_t>(j);
      const float r = static_cast<float>(px.range_m[k]);
      const float gx = r * ux + offset, gy = r * uy + offset;
      const int c = static_cast<int>(gx), row = static_cast<int>(gy);
      const float fx = gx - static_cast<float>(c), fy = gy - static_cast<float>(row);
      const float w = static_cast<float>(px.psi[k]);
      float* g = grid.data() + static_cast<size_t>(row) * n + c;
      g[0] += w * (1 - fx) * (1 - fy);
      g[1] += w * fx * (1 - fy);
      g[n] += w * (1 - fx) * fy;
      g[n + 1] += w * fx * fy;
      if (seen % stride == 0) {
        probe.emplace_back(gx, gy);
        probe_w.push_back(px.psi[k]);
      }
    }
  }
  auto correlation = [&](const Eigen::Vector2d& d_m) {
    const Eigen::Vector2d d = d_m / cell;
    double sum = 0.0;
    for (size_t j = 0; j < probe.size(); ++j) {
      const Eigen::Vector2d q = probe[j] + d;
      const int c = static_cast<int>(q.x()), r = static_cast<int>(q.y());
      const double fx = q.x() - c, fy = q.y() - r;
      const float* g = grid.data() + static_cast<size_t>(r) * n + c;
      sum += probe_w[j] * ((1 - fx) * (1 - fy) * g[0] + fx * (1 - fy) * g[1] +
                           (1 - fx) * fy * g[n] + fx * fy * g[n + 1]);
    }
    return sum;
  };
  const Eigen::Vector2d u = along.normalized();
  const Eigen::Vector2d w(-u.y(), u.x());
  const double h = config.step_m;
  const double c0 = correlation(Eigen::Vector2d::Zero());
  const double across = 2.0 * c0 - correlation(h * w) - correlation(-h * w);
  if (!(across > 0.0)) return 0.0;
  return (2.0 * c0 - correlation(h * u) - correlation(-h * u)) / across;
}

}  // namespace threedro::solvers
