#include "common/mu_of_i.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gouge {

double MuOfI::Value(double inertial, double* dmu_di) const {
  double d = 0.0, mu = 0.0;
  switch (form) {
    case Form::kLogarithmic: {
      // outside the fitted range the law is not known: held at its end values
      const double i = std::clamp(inertial, i_min, i_max);
      mu = mu_ref + slope * std::log(i / i_ref);
      d = (inertial > i_min && inertial < i_max) ? slope / inertial : 0.0;
      break;
    }
    case Form::kJop: {
      const double i = std::max(inertial, 0.0);
      const double q = 1.0 / (i0 + i);
      mu = mu_s + (mu_2 - mu_s) * i * q;
      d = (mu_2 - mu_s) * i0 * q * q;
      break;
    }
  }
  if (dmu_di) *dmu_di = d;
  return mu;
}

std::string MuOfI::Text() const {
  char buf[256];
  if (form == Form::kLogarithmic) {
    std::snprintf(buf, sizeof buf, "mu(I) = %.4f %+.4f ln(I / %.3g) for I in [%.3g, %.3g]", mu_ref, slope, i_ref,
                  i_min, i_max);
  } else {
    std::snprintf(buf, sizeof buf, "mu(I) = %.4f + (%.4f - %.4f) / (1 + %.3g / I)", mu_s, mu_2, mu_s, i0);
  }
  return buf;
}

}  // namespace gouge
