#include "cosserat/run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cosserat/errors.h"

namespace gouge::cosserat {

namespace {

bool AllFinite(const StepRecord& r) {
  const double v[] = {r.strain, r.U, r.time, r.tau, r.sigma_n, r.stress_ratio, r.height, r.max_gp_eq,
                      r.work_external, r.energy_elastic, r.dissipation, r.dissipation_rolling,
                      r.energy_balance};
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

RunSummary RunLayer(Layer1D& layer, const std::vector<Stage>& stages, const StepControl& control,
                    const std::vector<double>& profile_strains, RunObserver* observer) {
  RunSummary summary;
  const double h0 = layer.Setup().height;
  const double tol = 1e-12;
  std::vector<double> pending(profile_strains);
  double gamma = 0, time = 0, dgamma = control.dgamma;
  int easy = 0, cuts_this_step = 0, profile_index = 0;
  long step = 0;
  auto take_profile = [&](double at) {
    ProfileRecord rec;
    rec.index = profile_index++;
    rec.step = step;
    rec.strain = at;
    rec.profile = layer.GatherProfile();
    if (layer.Rank() == 0)
      rec.band = FitBand(rec.profile.y_gp, rec.profile.dgp_eq, h0, layer.Setup().cells);
    if (observer) observer->OnProfile(rec);
  };
  // A profile requested at strain 0 is the initial state.
  for (auto it = pending.begin(); it != pending.end();)
    if (std::abs(*it) <= tol) {
      take_profile(0.0);
      it = pending.erase(it);
    } else {
      ++it;
    }
  // A solve that stops early on a step it cannot take answers the profile requests it will not reach
  // with one profile of the last converged state (all finite), so that a caller can still compare the
  // layer where it stopped; then it throws.
  auto stop = [&](int at_step, double d, const std::string& why) {
    if (!pending.empty()) take_profile(gamma);
    throw SolverError(at_step, gamma, d, why);
  };
  for (const Stage& stage : stages) {
    while (std::abs(stage.strain - gamma) > tol) {
      if (step >= control.max_steps) stop(static_cast<int>(step), dgamma, "the step limit was reached");
      const double dir = stage.strain > gamma ? 1.0 : -1.0;
      double d = std::min(dgamma, std::abs(stage.strain - gamma));
      // Land exactly on requested profile strains that lie ahead in this direction.
      for (double p : pending) {
        const double ahead = (p - gamma) * dir;
        if (ahead > tol && ahead < d) d = ahead;
      }
      const double target = (std::abs(stage.strain - gamma) - d <= tol) ? stage.strain : gamma + dir * d;
      layer.SetTimeStep(std::abs(target - gamma) * h0 / std::max(stage.velocity, 1e-300));
      const SolveInfo info = layer.Solve(target * h0);
      if (!info.converged) {
        ++summary.cuts;
        ++cuts_this_step;
        easy = 0;
        if (observer) observer->OnCut(step + 1, gamma, d, info);
        dgamma = 0.5 * d;
        if (dgamma < control.dgamma_min) {
          char why[256];
          std::snprintf(why, sizeof why,
                        "Newton did not converge (%s after %d iterations) even with the step cut to %.3g "
                        "(minimum %.3g); with a softening material this is most likely a snap-back of the layer response "
                        "that displacement control cannot follow",
                        info.reason_name.c_str(), info.iterations, d, control.dgamma_min);
          stop(static_cast<int>(step + 1), d, why);
        }
        continue;
      }
      layer.Commit();
      ++step;
      time += d * h0 / std::max(stage.velocity, 1e-300);
      gamma = target;
      const Response r = layer.Measure();
      StepRecord rec;
      rec.step = step;
      rec.strain = gamma;
      rec.U = r.U;
      rec.time = time;
      rec.tau = r.tau;
      rec.sigma_n = r.sigma_n;
      rec.stress_ratio = r.tau / r.sigma_n;
      rec.height = r.height;
      rec.dgamma = d;
      rec.iterations = info.iterations;
      rec.cuts = cuts_this_step;
      rec.plastic_points = r.plastic_points;
      rec.max_gp_eq = r.max_gp_eq;
      rec.work_external = r.work_external;
      rec.energy_elastic = r.energy_elastic;
      rec.dissipation = r.dissipation;
      rec.dissipation_rolling = r.dissipation_rolling;
      rec.energy_balance = r.work_external - r.energy_elastic - r.dissipation_mid;
      cuts_this_step = 0;
      if (!AllFinite(rec))
        throw SolverError(static_cast<int>(step), gamma, d, "a non-finite value appeared in the response");
      if (r.apex_points > 0) {
        char why[200];
        std::snprintf(why, sizeof why,
                      "%d integration points returned to the Drucker-Prager apex (tension): the layer "
                      "has lost confinement",
                      r.apex_points);
        throw SolverError(static_cast<int>(step), gamma, d, why);
      }
      summary.steps.push_back(rec);
      summary.total_iterations += info.iterations;
      if (rec.stress_ratio > summary.peak_ratio) {
        summary.peak_ratio = rec.stress_ratio;
        summary.peak_strain = gamma;
      }
      if (observer) observer->OnStep(rec);
      for (auto it = pending.begin(); it != pending.end();)
        if (std::abs(*it - gamma) <= tol) {
          take_profile(gamma);
          it = pending.erase(it);
        } else {
          ++it;
        }
      easy = info.iterations <= control.easy_iterations ? easy + 1 : 0;
      if (easy >= control.easy_steps) {
        dgamma = std::min(dgamma * control.growth, control.dgamma_max);
        easy = 0;
      }
    }
  }
  return summary;
}

}  // namespace gouge::cosserat
