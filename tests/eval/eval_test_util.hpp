// Synthetic trajectories for the evaluator tests.
#pragma once

#include <cmath>
#include <vector>

#include "core/lie.hpp"
#include "core/types.hpp"

namespace threedro::testing {

// Ground-truth rows of a radar (z down: roll ~ pi) driving at speed_mps with a yaw rate, 4 Hz,
// with a gentle pitch and a slow climb so that SE(2) and SE(3) differ.
inline std::vector<core::GroundTruthPose> MakeGroundTruth(int n, double speed_mps = 10.0,
                                                          double yaw_rate_radps = 0.02,
                                                          core::Time_us t0_us = 1600000000000000) {
  std::vector<core::GroundTruthPose> rows;
  double x = 100.0, y = -50.0, z = 150.0, heading = 0.3;
  const double dt_s = 0.25;
  for (int k = 0; k < n; ++k) {
    core::GroundTruthPose p;
    p.t_us = t0_us + static_cast<core::Time_us>(k) * 250000;
    p.roll_rad = M_PI - 0.01 + 0.005 * std::sin(0.05 * k);
    p.pitch_rad = 0.02 * std::sin(0.01 * k);
    p.heading_rad = heading;
    p.p_enu_m = Eigen::Vector3d(x, y, z);
    // Drive along the sensor's x axis, expressed in ENU.
    const Eigen::Matrix3d C = core::YprToC_enu_sensor(heading, p.pitch_rad, p.roll_rad);
    const Eigen::Vector3d fwd = C * Eigen::Vector3d::UnitX();
    p.v_enu_mps = speed_mps * fwd;
    rows.push_back(p);
    x += speed_mps * dt_s * fwd.x();
    y += speed_mps * dt_s * fwd.y();
    z += speed_mps * dt_s * fwd.z();
    heading += yaw_rate_radps * dt_s;
  }
  return rows;
}

// The prediction that equals the ground truth: T_k_0 = inv(T_enu_k) * T_enu_0.
inline std::vector<core::StampedPose> PerfectPrediction(
    const std::vector<core::GroundTruthPose>& gt) {
  std::vector<core::StampedPose> out;
  const core::Matrix4d T_enu_0 = gt.front().T_enu_sensor();
  for (const auto& g : gt) {
    core::StampedPose p;
    p.t_us = g.t_us;
    p.T_k_0 = core::InverseSE3(g.T_enu_sensor()) * T_enu_0;
    out.push_back(p);
  }
  return out;
}

}  // namespace threedro::testing
