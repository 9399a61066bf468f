// Top-plate servo: a velocity controller on the normal force, as LIGGGHTS' mesh/surface/stress/servo
// (ctrlPV force): plate speed = gain * relative force error, capped at max_velocity. Position is the
// integral of the speed, so the mean force error vanishes whenever the plate is at rest on average.
#pragma once

#include <algorithm>

namespace gouge::dem {

class Servo {
 public:
  Servo(double gain, double max_velocity) : gain_(gain), max_velocity_(max_velocity) {}

  /// Target force the grains exert on the top plate along +y, N (normal stress times area).
  void set_target(double force) { target_ = force; }
  double target() const { return target_; }

  /// Plate velocity along y for the measured force (positive: the plate moves up, away from the grains).
  double Velocity(double measured_force) const {
    if (target_ <= 0.0) return 0.0;
    const double error = (measured_force - target_) / target_;
    return std::clamp(gain_ * error, -max_velocity_, max_velocity_);
  }

 private:
  double gain_;          // m/s per unit relative error
  double max_velocity_;  // m/s
  double target_ = 0.0;  // N
};

}  // namespace gouge::dem
