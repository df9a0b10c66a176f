// The DRO reference's acceleration guard: a scan whose speed differs from the previous accepted
// scan's by more than max_acceleration * scan duration is implausible (its solve is redone with
// outlier weights). Every scan's final speed becomes the next reference, the degraded re-solve's
// included, as in the reference; a guard that kept the last non-degraded speed instead would
// flag every later scan until the true speed returned near a stale value.
#pragma once

#include <cmath>

namespace threedro::solvers {

class SpeedGuard {
 public:
  explicit SpeedGuard(double max_acceleration_mps2)
      : max_acceleration_mps2_(max_acceleration_mps2) {}

  // True when speed_mps is not reachable from the reference within duration_s. Never true before
  // the first Accept.
  bool Implausible(double speed_mps, double duration_s) const {
    return have_reference_ &&
           std::abs(speed_mps - reference_mps_) > max_acceleration_mps2_ * duration_s;
  }
  // The scan's final speed (after any re-solve) becomes the reference.
  void Accept(double speed_mps) {
    reference_mps_ = speed_mps;
    have_reference_ = true;
  }

 private:
  double max_acceleration_mps2_;
  double reference_mps_ = 0.0;
  bool have_reference_ = false;
};

}  // namespace threedro::solvers
