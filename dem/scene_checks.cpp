#include "dem/scene_checks.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "common/constants.h"
#include "common/input_error.h"
#include "dem/time_step.h"

namespace gouge::dem {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// finite, positive and not subnormal: a number the force kernel can divide by and square
// the layer check's figures are quoted to 4 digits
std::string Num4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

bool Usable(double v) { return std::isfinite(v) && v >= DBL_MIN; }

double PresentRadiusMax(const Scene& s) {
  const auto counts = GrainsPerClass(s);
  double r = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    if (counts[k] > 0) r = std::max(r, s.radii[k]);
  }
  return r > 0.0 ? r : s.r_max();
}

}  // namespace

double NeighborGridCells(const Scene& s) {
  const double cutoff = 2.0 * PresentRadiusMax(s) + s.skin;
  const double ncx = std::max(1.0, std::floor(s.lx / cutoff));
  const double ncz = std::max(1.0, std::floor(s.lz / cutoff));
  const double ncy = std::max(1.0, std::ceil(s.ly / cutoff) + 1.0);
  return ncx * ncy * ncz;
}

void CheckDerivedNumbers(const Scene& s) {
  const std::string& src = s.source;
  // grain masses and moments of inertia of every class
  for (double r : s.radii) {
    const double m = s.material.density * 4.0 / 3.0 * M_PI * r * r * r;
    if (!Usable(m) || !Usable(0.4 * m * r * r)) {
      throw InputError(src, "material.density", Num(s.material.density),
                       "with the radius " + Num(r) + " m the grain mass is " + Num(m) +
                           " kg, outside the floating-point range: allowed densities and radii give a finite, "
                           "normal mass and moment of inertia");
    }
  }
  const double wave = std::sqrt(s.material.youngs_modulus / s.material.density);
  if (!Usable(wave) || !Usable(s.servo_gain) || !Usable(s.servo_max_velocity)) {
    throw InputError(src, "material.youngs_modulus", Num(s.material.youngs_modulus),
                     "with density " + Num(s.material.density) + " the elastic wave speed is " + Num(wave) +
                         " m/s: allowed values give a finite, positive wave speed and servo speed");
  }
  const StepBounds b = ComputeStepBounds(s);
  if (!Usable(b.rayleigh) || !Usable(s.dt)) {
    throw InputError(src, "material.youngs_modulus", Num(s.material.youngs_modulus),
                     "the Rayleigh time step is " + Num(b.rayleigh) + " s and the step " + Num(s.dt) +
                         " s: allowed material values give a finite, positive step");
  }
  if (b.expected_force > 0.0) {
    // the contact at three times the mean force, as the step bounds use it
    const std::pair<const char*, double> contact[] = {
        {"stiffness number", b.kappa}, {"oscillation period (s)", b.hertz_period}, {"collision time (s)", b.hertz_duration}};
    for (const auto& [name, v] : contact) {
      if (!Usable(v)) {
        throw InputError(src, "material.youngs_modulus", Num(s.material.youngs_modulus),
                         std::string("the Hertz contact at the stages' stress has a ") + name + " of " + Num(v) +
                             ", out of floating-point range: allowed values keep the contact numbers finite and "
                             "normal (a physical modulus, 1e6 to 1e12 Pa, always does)");
      }
    }
  }
  if (s.effects.rolling_resistance && b.expected_force > 0.0) {
    if (!Usable(b.rolling_spring_period) || !Usable(b.rolling_spring_limit)) {
      throw InputError(src, "material.rolling_friction", Num(s.material.rolling_friction),
                       "the rolling stiffness 2.25 k_n (mu_r R*)^2 is out of floating-point range (spring period " +
                           Num(b.rolling_spring_period) +
                           " s): allowed values give a finite, positive stiffness (for no rolling resistance set "
                           "effects.rolling_resistance = false)");
    }
    if (s.effects.rolling_damping && !Usable(b.rolling_dashpot_limit)) {
      throw InputError(src, "material.rolling_damping", Num(s.material.rolling_damping),
                       "the rolling dashpot's step bound is " + Num(b.rolling_dashpot_limit) +
                           " s: allowed values give a finite, positive bound");
    }
  }
  const double cells = NeighborGridCells(s);
  const double allowed = kMaxCellsPerGrain * s.count + kMaxCellsFloor;
  if (!(cells <= allowed)) {
    const double cutoff = 2.0 * PresentRadiusMax(s) + s.skin;
    // a grid made fine by small grains names the radii (the larger classes may have no grain at all)
    const bool small_grains = PresentRadiusMax(s) < s.r_max();
    throw InputError(src, small_grains ? "particles.radii" : "box.lx", small_grains ? Num(s.r_min()) : Num(s.lx),
                     "the neighbour grid would have " + Num(cells) + " cells of " + Num(cutoff) +
                         " m (2 r_max + skin, r_max = " + Num(PresentRadiusMax(s)) +
                         " m the largest radius that has grains) for " + std::to_string(s.count) +
                         " grains; allowed at most " + Num(allowed) +
                         ": a smaller box, larger grains or more grains");
  }
}

void CheckRunnable(const Scene& s) {
  const auto counts = GrainsPerClass(s);
  double solid = 0.0, r_max = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    solid += counts[k] * 4.0 / 3.0 * M_PI * std::pow(s.radii[k], 3);
    if (counts[k] > 0) r_max = std::max(r_max, s.radii[k]);
  }
  const double height = solid / (kPackedSolidFraction * s.lx * s.lz);
  const double teeth = s.roughness == Roughness::kSawtooth ? s.tooth_height : 0.0;
  const double needed = 2.0 * r_max + teeth;
  if (!(height >= needed)) {
    // the count the layer would need, as a double: a nearly empty gap asks for more than a long holds
    const double more = std::ceil(s.count * needed / std::max(height, 1e-300));
    const std::string more_text = more < 1e15 ? std::to_string(static_cast<long long>(more)) : Num4(more);
    throw InputError(s.source, "particles.count", std::to_string(s.count),
                     "too few grains for a layer: at solid fraction 0.6 they fill " + Num4(height) +
                         " m of the gap; allowed at least one largest diameter above the teeth, " + Num4(needed) +
                         " m (about " + more_text + " grains, or a smaller box)");
  }
}

}  // namespace gouge::dem
