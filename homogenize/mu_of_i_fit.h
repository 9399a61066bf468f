// The rate law mu(I) fitted over the shear stages of a run (docs/theory/cosserat.md#rate-dependence):
// one point per stage, its steady friction with its 1-sigma error (common/steady_value.h) against its
// band inertial number; a stage that is not steady is left out. The form is chosen by the data: the
// logarithmic law when its slope differs from zero by more than two standard errors, the Jop form in its
// place when four or more stages allow its three parameters and it fits better (lower AIC), otherwise
// none (the friction is rate-independent within the errors).
#pragma once

#include <string>
#include <vector>

#include "common/mu_of_i.h"

namespace gouge::homogenize {

/// One stage's steady friction at its inertial number.
struct RatePoint {
  int stage = 0;
  double inertial = 0;  ///< band inertial number, -
  double mu = 0;        ///< steady friction, -
  double se = 0;        ///< its 1-sigma error, -
  bool steady = false;  ///< a stage that is not steady is not fitted
};

struct MuOfIFit {
  bool chosen = false;       ///< a rate law is supported by the data (else: rate-independent)
  MuOfI law;                 ///< the chosen form (or the logarithmic fit when none is chosen)
  double se_mu_ref = 0, se_slope = 0;  ///< logarithmic form: 1-sigma errors (uncorrelated at i_ref)
  double se_mu_s = 0, se_mu_2 = 0, se_i0 = 0;  ///< Jop form: 1-sigma errors
  double chi2 = 0;           ///< of the chosen (or logarithmic) fit
  int dof = 0;               ///< points - parameters
  std::vector<int> stages;   ///< the stages fitted
  std::vector<int> left_out; ///< stages not steady
  std::string why;           ///< one line: the choice and its reason
};

/// Fits the points (at least two steady ones for any fit).
MuOfIFit FitMuOfI(const std::vector<RatePoint>& points);

}  // namespace gouge::homogenize
