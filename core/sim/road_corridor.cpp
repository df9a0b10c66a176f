#include "core/sim/road_corridor.hpp"

#include <algorithm>
#include <cmath>

namespace threedro::core::sim {

RoadCorridor::RoadCorridor(const std::vector<Eigen::Vector3d>& ground_points, double half_width_m)
    : half_width_m_(half_width_m) {
  for (const auto& p : ground_points) {
    if (!points_.empty() && (p - points_.back()).head<2>().norm() < 1.0) continue;
    arc_m_.push_back(points_.empty() ? 0.0 : arc_m_.back() + (p - points_.back()).head<2>().norm());
    points_.push_back(p);
  }
  if (points_.empty() && !ground_points.empty()) {
    points_.push_back(ground_points.front());
    arc_m_.push_back(0.0);
  }
  for (size_t i = 0; i < points_.size(); ++i) {
    const auto ix = static_cast<std::int64_t>(std::floor(points_[i].x() / cell_m_));
    const auto iy = static_cast<std::int64_t>(std::floor(points_[i].y() / cell_m_));
    cells_[Key(ix, iy)].push_back(static_cast<int>(i));
  }
  if (!points_.empty()) fallback_z_m_ = points_.front().z();
  // Ground grid nodes within half_width of the centreline.
  const int reach = static_cast<int>(std::ceil(half_width_m_ / grid_m_)) + 1;
  for (size_t i = 0; i < points_.size(); i += 4) {
    const auto gx = static_cast<std::int64_t>(std::floor(points_[i].x() / grid_m_));
    const auto gy = static_cast<std::int64_t>(std::floor(points_[i].y() / grid_m_));
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy) {
        const std::int64_t key = Key(gx + dx, gy + dy);
        if (ground_.count(key)) continue;
        const Eigen::Vector2d xy((gx + dx) * grid_m_, (gy + dy) * grid_m_);
        const Nearest n = NearestPoint(xy, half_width_m_ + 2 * grid_m_);
        ground_[key] = static_cast<float>(n.distance_m < 1e29 ? n.ground_z_m : fallback_z_m_);
      }
  }
}

RoadCorridor::Nearest RoadCorridor::NearestPoint(const Eigen::Vector2d& xy, double search_m) const {
  Nearest best;
  int best_i = -1;
  // Grow the search ring by ring so the common (near) case touches few cells.
  const auto cx = static_cast<std::int64_t>(std::floor(xy.x() / cell_m_));
  const auto cy = static_cast<std::int64_t>(std::floor(xy.y() / cell_m_));
  const int max_ring = static_cast<int>(std::ceil(search_m / cell_m_));
  double best_d2 = search_m * search_m;
  for (int ring = 0; ring <= max_ring; ++ring) {
    for (int dx = -ring; dx <= ring; ++dx)
      for (int dy = -ring; dy <= ring; ++dy) {
        if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
        auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          const double d2 = (points_[i].head<2>() - xy).squaredNorm();
          if (d2 < best_d2) {
            best_d2 = d2;
            best_i = i;
          }
        }
      }
    // Points in rings beyond this one are at least ring * cell_m away.
    if (best_i >= 0 && std::sqrt(best_d2) <= ring * cell_m_) break;
  }
  if (best_i < 0) return best;
  const int n = static_cast<int>(points_.size());
  const int a = std::max(0, best_i - 1), b = std::min(n - 1, best_i + 1);
  Eigen::Vector2d dir = (points_[b] - points_[a]).head<2>();
  if (dir.norm() < 1e-9) dir = Eigen::Vector2d::UnitX();
  dir.normalize();
  const Eigen::Vector2d rel = xy - points_[best_i].head<2>();
  best.distance_m = std::sqrt(best_d2);
  best.signed_offset_m = dir.x() * rel.y() - dir.y() * rel.x();
  best.direction = dir;
  best.ground_z_m = points_[best_i].z();
  best.arc_length_m = arc_m_[best_i] + dir.dot(rel);
  return best;
}

bool RoadCorridor::PointAtArc(double s_m, Eigen::Vector3d* p, Eigen::Vector2d* direction) const {
  if (points_.size() < 2 || s_m < 0.0 || s_m > arc_m_.back()) return false;
  const size_t i = std::min<size_t>(
      points_.size() - 2,
      static_cast<size_t>(std::upper_bound(arc_m_.begin(), arc_m_.end(), s_m) - arc_m_.begin()) -
          1);
  const double len = arc_m_[i + 1] - arc_m_[i];
  const double f = len > 0 ? (s_m - arc_m_[i]) / len : 0.0;
  *p = (1 - f) * points_[i] + f * points_[i + 1];
  Eigen::Vector2d d = (points_[i + 1] - points_[i]).head<2>();
  *direction = d.norm() > 1e-9 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d::UnitX();
  return true;
}

double RoadCorridor::NodeZ(std::int64_t ix, std::int64_t iy) const {
  auto it = ground_.find(Key(ix, iy));
  return it == ground_.end() ? fallback_z_m_ : it->second;
}

double RoadCorridor::GroundZ(double x_m, double y_m) const {
  const double gx = x_m / grid_m_, gy = y_m / grid_m_;
  const auto ix = static_cast<std::int64_t>(std::floor(gx));
  const auto iy = static_cast<std::int64_t>(std::floor(gy));
  const double fx = gx - ix, fy = gy - iy;
  return (1 - fx) * (1 - fy) * NodeZ(ix, iy) + fx * (1 - fy) * NodeZ(ix + 1, iy) +
         (1 - fx) * fy * NodeZ(ix, iy + 1) + fx * fy * NodeZ(ix + 1, iy + 1);
}

}  // namespace threedro::core::sim
