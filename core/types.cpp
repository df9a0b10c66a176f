#include "core/types.hpp"

#include "core/lie.hpp"

namespace threedro::core {

Matrix4d GroundTruthPose::T_enu_sensor() const {
  return MakeSE3(YprToC_enu_sensor(heading_rad, pitch_rad, roll_rad), p_enu_m);
}

Eigen::Vector3d GroundTruthPose::v_sensor_mps() const {
  return YprToC_enu_sensor(heading_rad, pitch_rad, roll_rad).transpose() * v_enu_mps;
}

}  // namespace threedro::core
