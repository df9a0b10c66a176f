// How well a scan's own structure fixes its motion along the direction of travel, against
// across it: a degeneracy figure for the direct term that does not depend on the estimate.
//
// The scan's direct pixels (range_m * (cos a, sin a), intensity psi) are splatted into a Cartesian
// grid, and the scan is correlated with itself shifted by +-step along and across the given
// direction: C(d) = sum_j psi_j G(p_j + d). The figure is the curvature of C along over its
// curvature across. A scene whose structure runs along the travel (the walls of a straight tunnel,
// parallel railings) correlates with itself when shifted along it: the figure is near 0 and
// registration cannot see the speed. Point scatterers give about 1.
//
// The direct term's own curvature at the solution is no substitute: where the estimate has locked
// onto a wrong speed, the map was built from that speed and agrees with it (dro-g in a tunnel at
// 11.7 m/s read ~0 m/s with a curvature ratio of 0.25; at the right speed it is 0.04).
#pragma once

#include <Eigen/Core>

#include "factors/direct_factor.hpp"

namespace threedro::solvers {

struct SceneConditioningConfig {
  double cell_m = 0.5;     // grid cell
  double step_m = 0.5;     // shift of the second differences
  int max_samples = 8000;  // about this many pixels sample the grid (all are splatted)
};

// The figure for the scan's pixels and a unit direction `along` in the sensor frame; 0 when the
// scan does not curve across either (empty or uniform), and when it has no pixels.
double SceneConditioning(const factors::DirectPixels& pixels, const Eigen::Vector2d& along,
                         const SceneConditioningConfig& config = {});

}  // namespace threedro::solvers
