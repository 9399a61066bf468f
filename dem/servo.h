// Top-plate servo: a PI velocity controller on the normal force, in the form of LIGGGHTS'
// mesh/surface/stress/servo (ctrlPV force, kp/ki, vel_max). The plate speed is
//   v = gain * e + integral,   e = (F_measured - F_target) / F_target,
//   d(integral)/dt = gain * e / integral_time   (only near the target, |e| < 0.2, and while v is not
//                                                capped: no wind-up during the approach),
// capped at max_velocity. The proportional part alone leaves a mean error of v_dilation / gain while
// the layer dilates; the integral part learns the dilation rate and takes that error away.
#pragma once

#include <algorithm>
#include <cmath>

namespace gouge::dem {

class Servo {
 public:
  /// gain: m/s at 100 % error; integral_time: s (0 = proportional only); dt: time step, s.
  Servo(double gain, double max_velocity, double integral_time, double dt)
      : gain_(gain), max_velocity_(max_velocity), integral_time_(integral_time), dt_(dt) {}

  /// Target force the grains exert on the top plate along +y, N (normal stress times area).
  void set_target(double force) { target_ = force; }
  double target() const { return target_; }

  /// Approach mode (compress stages): while the grains push the plate with less than
  /// kApproachFraction of the target, the plate closes in at max_velocity (LIGGGHTS' shear-cell input
  /// runs its first compaction phase at 4x the later gain for the same reason).
  void set_approach(bool on) { approach_ = on; }

  /// Plate velocity along y for the measured force (positive: away from the grains); advances the
  /// integral state held in `integral` (m/s), which the caller keeps with the engine state.
  double Velocity(double measured_force, double& integral) const {
    if (target_ <= 0.0) return 0.0;
    if (approach_ && measured_force < kApproachFraction * target_) return -max_velocity_;
    const double error = (measured_force - target_) / target_;
    const double v = gain_ * error + integral;
    if (integral_time_ > 0.0 && std::abs(error) < kIntegralBand && std::abs(v) < max_velocity_) {
      integral = std::clamp(integral + gain_ * error * dt_ / integral_time_, -max_velocity_, max_velocity_);
    }
    return std::clamp(v, -max_velocity_, max_velocity_);
  }

 private:
  static constexpr double kIntegralBand = 0.2;
  static constexpr double kApproachFraction = 0.05;
  bool approach_ = false;
  double gain_;           // m/s per unit relative error
  double max_velocity_;   // m/s
  double integral_time_;  // s
  double dt_;             // s
  double target_ = 0.0;   // N
};

}  // namespace gouge::dem
