#include "dem/scene_checks.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "common/constants.h"
#include "common/input_error.h"
#include "common/key_schema.h"
#include "dem/time_step.h"

namespace gouge::dem {

namespace {

// finite, positive and not subnormal: a number the force kernel can divide by and square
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
      throw InputError(src, "material.density", NumberText(s.material.density, 6),
                       "with the radius " + NumberText(r, 6) + " m the grain mass is " + NumberText(m, 6) +
                           " kg, outside the floating-point range: allowed densities and radii give a finite, "
                           "normal mass and moment of inertia");
    }
  }
  const double wave = std::sqrt(s.material.youngs_modulus / s.material.density);
  if (!Usable(wave) || !Usable(s.servo_gain) || !Usable(s.servo_max_velocity)) {
    throw InputError(src, "material.youngs_modulus", NumberText(s.material.youngs_modulus, 6),
                     "with density " + NumberText(s.material.density, 6) + " the elastic wave speed is " + NumberText(wave, 6) +
                         " m/s: allowed values give a finite, positive wave speed and servo speed");
  }
  const StepBounds b = ComputeStepBounds(s);
  if (!Usable(b.rayleigh) || !Usable(s.dt)) {
    throw InputError(src, "material.youngs_modulus", NumberText(s.material.youngs_modulus, 6),
                     "the Rayleigh time step is " + NumberText(b.rayleigh, 6) + " s and the step " + NumberText(s.dt, 6) +
                         " s: allowed material values give a finite, positive step");
  }
  if (b.expected_force > 0.0) {
    // the contact at three times the mean force, as the step bounds use it
    const std::pair<const char*, double> contact[] = {
        {"stiffness number", b.kappa}, {"oscillation period (s)", b.hertz_period}, {"collision time (s)", b.hertz_duration}};
    for (const auto& [name, v] : contact) {
      if (!Usable(v)) {
        throw InputError(src, "material.youngs_modulus", NumberText(s.material.youngs_modulus, 6),
                         std::string("the Hertz contact at the stages' stress has a ") + name + " of " + NumberText(v, 6) +
                             ", out of floating-point range: allowed values keep the contact numbers finite and "
                             "normal (a physical modulus, 1e6 to 1e12 Pa, always does)");
      }
    }
  }
  if (s.effects.rolling_resistance && b.expected_force > 0.0) {
    if (!Usable(b.rolling_spring_period) || !Usable(b.rolling_spring_limit)) {
      throw InputError(src, "material.rolling_friction", NumberText(s.material.rolling_friction, 6),
                       "the rolling stiffness 2.25 k_n (mu_r R*)^2 is out of floating-point range (spring period " +
                           NumberText(b.rolling_spring_period, 6) +
                           " s): allowed values give a finite, positive stiffness (for no rolling resistance set "
                           "effects.rolling_resistance = false)");
    }
    if (s.effects.rolling_damping && !Usable(b.rolling_dashpot_limit)) {
      throw InputError(src, "material.rolling_damping", NumberText(s.material.rolling_damping, 6),
                       "the rolling dashpot's step bound is " + NumberText(b.rolling_dashpot_limit, 6) +
                           " s: allowed values give a finite, positive bound");
    }
  }
  const double cells = NeighborGridCells(s);
  const double allowed = kMaxCellsPerGrain * s.count + kMaxCellsFloor;
  if (!(cells <= allowed)) {
    const double cutoff = 2.0 * PresentRadiusMax(s) + s.skin;
    // a grid made fine by small grains names the radii (the larger classes may have no grain at all)
    const bool small_grains = PresentRadiusMax(s) < s.r_max();
    throw InputError(src, small_grains ? "particles.radii" : "box.lx", small_grains ? NumberText(s.r_min(), 6) : NumberText(s.lx, 6),
                     "the neighbour grid would have " + NumberText(cells, 6) + " cells of " + NumberText(cutoff, 6) +
                         " m (2 r_max + skin, r_max = " + NumberText(PresentRadiusMax(s), 6) +
                         " m the largest radius that has grains) for " + std::to_string(s.count) +
                         " grains; allowed at most " + NumberText(allowed, 6) +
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
    const std::string more_text = more < 1e15 ? std::to_string(static_cast<long long>(more)) : NumberText(more, 4);
    throw InputError(s.source, "particles.count", std::to_string(s.count),
                     "too few grains for a layer: at solid fraction 0.6 they fill " + NumberText(height, 4) +
                         " m of the gap; allowed at least one largest diameter above the teeth, " + NumberText(needed, 4) +
                         " m (about " + more_text + " grains, or a smaller box)");
  }
}

}  // namespace gouge::dem
