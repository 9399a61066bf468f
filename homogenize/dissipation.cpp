#include "homogenize/dissipation.h"

#include <cmath>
#include <cstdio>

namespace gouge::homogenize {

DissipationLedger LedgerBetween(const EnergyRecord& a, const EnergyRecord& b) {
  DissipationLedger l;
  l.plate_work = b.plate_work - a.plate_work;
  l.d_kinetic = b.kinetic - a.kinetic;
  l.d_elastic = b.elastic - a.elastic;
  l.sliding = b.sliding - a.sliding;
  l.rolling_plastic = b.rolling_plastic - a.rolling_plastic;
  l.rolling_viscous = b.rolling_viscous - a.rolling_viscous;
  l.normal_viscous = b.normal_viscous - a.normal_viscous;
  l.tangential_viscous = b.tangential_viscous - a.tangential_viscous;
  return l;
}

DissipationFractions Fractions(const DissipationLedger& l) {
  // docs/theory/homogenization.md#energy-dissipation-split; a fraction whose denominator vanishes is reported as 0.
  auto ratio = [](double num, double den) { return den > 0.0 ? num / den : 0.0; };
  DissipationFractions f;
  const double total = l.Dissipated();
  f.chi_r = ratio(l.rolling_plastic + l.rolling_viscous, l.sliding + l.rolling_plastic + l.rolling_viscous);
  f.chi_r_plastic = ratio(l.rolling_plastic, l.sliding + l.rolling_plastic);
  f.chi_v = ratio(l.rolling_viscous + l.normal_viscous + l.tangential_viscous, total);
  f.sliding = ratio(l.sliding, total);
  f.rolling_plastic = ratio(l.rolling_plastic, total);
  f.rolling_viscous = ratio(l.rolling_viscous, total);
  f.normal_viscous = ratio(l.normal_viscous, total);
  f.tangential_viscous = ratio(l.tangential_viscous, total);
  return f;
}

EnergyBalance CheckEnergyBalance(const DissipationLedger& l, double tolerance) {
  EnergyBalance b;
  b.input = l.plate_work;
  b.accounted = l.Dissipated() + l.d_elastic + l.d_kinetic;
  b.tolerance = tolerance;
  b.relative_residual = std::abs(b.input) > 0.0 ? (b.input - b.accounted) / std::abs(b.input) : 0.0;
  b.closed = std::abs(b.relative_residual) <= tolerance;
  return b;
}

std::string EnergyBalance::Summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "C5 energy balance: plate work %.6g J, dissipated + stored + kinetic %.6g J, residual "
                "%+.3e (tolerance %.1e) -> %s",
                input, accounted, relative_residual, tolerance, closed ? "closed" : "NOT CLOSED");
  return buf;
}

double PlatePower(const dem::Snapshot& s) {
  return -(s.bottom_plate_force.dot(s.bottom_plate_velocity) + s.top_plate_force.dot(s.top_plate_velocity));
}

double IntegratePower(const std::vector<double>& t, const std::vector<double>& p) {
  double w = 0.0;
  for (std::size_t i = 1; i < t.size() && i < p.size(); ++i) w += 0.5 * (p[i] + p[i - 1]) * (t[i] - t[i - 1]);
  return w;
}

}  // namespace gouge::homogenize
