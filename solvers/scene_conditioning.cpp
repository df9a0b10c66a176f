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
  // Every pixel is splatted; an evenly spread subset samples the grid: the figure is a ratio of
  // sums over thousands of pixels, and sampling with all of them cost several ms per scan.
  const size_t total = static_cast<size_t>(px.num_pixels());
  const size_t stride =
      std::max<size_t>(1, total / static_cast<size_t>(std::max(1, config.max_samples)));
  std::vector<Eigen::Vector2d> splat(total), probe;  // grid coordinates (cell centres at integers)
  std::vector<double> probe_w;
  probe.reserve(total / stride + 1);
  probe_w.reserve(total / stride + 1);
  const std::vector<double>& splat_w = px.psi;
  for (int i = 0; i < px.num_rows(); ++i) {
    for (int j = px.row_begin[i]; j < px.row_begin[i + 1]; ++j) {
      const size_t k = static_cast<size_t>(j);
      splat[k] = (px.range_m[k] * px.u[i] + Eigen::Vector2d(reach, reach)) / cell;
      if (k % stride == 0) {
        probe.push_back(splat[k]);
        probe_w.push_back(px.psi[k]);
      }
    }
  }
  // Bilinear splat, so that sampling the grid back is the same bilinear kernel.
  for (size_t j = 0; j < splat.size(); ++j) {
    const int c = static_cast<int>(std::floor(splat[j].x()));
    const int r = static_cast<int>(std::floor(splat[j].y()));
    const float fx = static_cast<float>(splat[j].x() - c),
                fy = static_cast<float>(splat[j].y() - r);
    const float w = static_cast<float>(splat_w[j]);
    float* g = grid.data() + static_cast<size_t>(r) * n + c;
    g[0] += w * (1 - fx) * (1 - fy);
    g[1] += w * fx * (1 - fy);
    g[n] += w * (1 - fx) * fy;
    g[n + 1] += w * fx * fy;
  }
  auto correlation = [&](const Eigen::Vector2d& d_m) {
    const Eigen::Vector2d d = d_m / cell;
    double sum = 0.0;
    for (size_t j = 0; j < probe.size(); ++j) {
      const Eigen::Vector2d q = probe[j] + d;
      const int c = static_cast<int>(std::floor(q.x())), r = static_cast<int>(std::floor(q.y()));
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
