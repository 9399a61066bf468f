// The rate law of the steady friction, mu(I), with I = gamma_dot d50 sqrt(rho_s / p) the inertial number
// (docs/theory/cosserat.md#rate-dependence). One definition, used by the fit over a run's stages
// (homogenize/mu_of_i_fit.h) and by the viscoplastic Cosserat law (cosserat/material.h).
#pragma once

#include <string>

namespace gouge {

struct MuOfI {
  enum class Form {
    kLogarithmic,  ///< mu = mu_ref + slope ln(I / i_ref) on [i_min, i_max], constant beyond
    kJop,          ///< Jop-Forterre-Pouliquen: mu = mu_s + (mu_2 - mu_s) / (1 + i0 / I)
  };
  Form form = Form::kLogarithmic;
  double mu_ref = 0, slope = 0, i_ref = 1;  ///< logarithmic form, -
  double i_min = 0, i_max = 0;              ///< range of the data the logarithmic form was fitted over, -
  double mu_s = 0, mu_2 = 0, i0 = 1;        ///< Jop form, -

  /// mu at inertial number I >= 0 and dmu/dI (0 where the law is constant).
  double Value(double inertial, double* dmu_di) const;
  /// One line: the form and its numbers.
  std::string Text() const;
};

}  // namespace gouge
