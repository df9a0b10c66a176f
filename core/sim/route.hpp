// Procedural vehicle routes for demos and tests: turns, hills, stops of several seconds (gyro
// bias), a reversing segment (direction-aware kappa). A route is a list of segments; speed,
// curvature and grade blend smoothly from one segment's value to the next.
#pragma once

#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::core::sim {

struct RouteSegment {
  double duration_s = 1.0;
  double speed_mps = 0.0;      // signed: negative reverses
  double curvature_1pm = 0.0;  // positive turns left (yaw rate = curvature * speed)
  double grade = 0.0;          // rise over run, positive climbs
};

// The names accepted by MakeRoute: "loop", "hills", "straight", "circle".
std::vector<std::string> RouteNames();
// Throws ConfigError on an unknown name.
std::vector<RouteSegment> MakeRoute(const std::string& name);
double RouteDuration_s(const std::vector<RouteSegment>& route);

// Vehicle poses T_enu_vehicle (x forward, y left, z up, origin on the road surface) sampled every
// `sample_dt_s` from t0_us, integrated from the smooth speed / curvature / grade profile, with body
// pitch from grade plus suspension squat, and body roll from lateral acceleration.
struct VehicleSamples {
  std::vector<Time_us> t_us;
  std::vector<Matrix4d> T_enu_vehicle;
};
VehicleSamples IntegrateRoute(const std::vector<RouteSegment>& route, Time_us t0_us,
                              double sample_dt_s = 0.05);

}  // namespace threedro::core::sim
