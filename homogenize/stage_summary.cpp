#include "homogenize/stage_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>
#include <utility>

namespace gouge::homogenize {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> BatchMeans(const std::vector<double>& x, int batch, std::vector<double>* sd = nullptr) {
  std::vector<double> b;
  for (std::size_t i = 0; i + static_cast<std::size_t>(batch) <= x.size(); i += static_cast<std::size_t>(batch)) {
    double m = 0.0;
    for (int k = 0; k < batch; ++k) m += x[i + static_cast<std::size_t>(k)];
    m /= batch;
    b.push_back(m);
    if (sd) {
      double ss = 0.0;
      for (int k = 0; k < batch; ++k) ss += (x[i + static_cast<std::size_t>(k)] - m) * (x[i + static_cast<std::size_t>(k)] - m);
      sd->push_back(std::sqrt(ss / (batch - 1)));
    }
  }
  return b;
}

// Mean and SE of per-block values.
std::pair<double, double> MeanSe(const std::vector<double>& x) {
  if (x.empty()) return {kNaN, kNaN};
  const double m = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  if (x.size() < 2) return {m, kNaN};
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()))};
}

double Dev2(const Eigen::Matrix3d& a) { return (a.array() * a.array()).sum(); }
}  // namespace

PlateStress PlateFriction(const dem::Snapshot& s) {
  PlateStress p;
  const double a = s.area();
  p.tau = 0.5 * (std::abs(s.top_plate_force(0)) + std::abs(s.bottom_plate_force(0))) / a;
  p.sigma_n = 0.5 * (std::abs(s.top_plate_force(1)) + std::abs(s.bottom_plate_force(1))) / a;
  p.mu = p.sigma_n > 0.0 ? p.tau / p.sigma_n : 0.0;
  return p;
}

Peak FindPeak(const std::vector<double>& strain, const std::vector<double>& x) {
  Peak pk;
  std::vector<double> sd;
  const auto b = BatchMeans(x, 5, &sd);
  if (b.empty()) return pk;
  const auto it = std::max_element(b.begin(), b.end());
  const auto j = static_cast<std::size_t>(it - b.begin());
  pk.value = *it;
  pk.index = static_cast<int>(5 * j);
  pk.strain = 0.5 * (strain[5 * j] + strain[5 * j + 4]);
  pk.standard_error = sd[j] / std::sqrt(5.0);
  return pk;
}

DilatancyFit FitDilatancy(const std::vector<double>& strain, const std::vector<double>& height, double h0) {
  DilatancyFit d;
  const auto g = BatchMeans(strain, 5), h = BatchMeans(height, 5);
  if (g.size() < 4) return d;
  std::vector<double> beta(g.size() - 1), gm(g.size() - 1);
  for (std::size_t i = 0; i + 1 < g.size(); ++i) {
    beta[i] = (h[i + 1] - h[i]) / ((g[i + 1] - g[i]) * h0);  // dH/dU, U = gamma H0
    gm[i] = 0.5 * (g[i] + g[i + 1]);
  }
  const auto it = std::max_element(beta.begin(), beta.end());
  const auto k = static_cast<std::size_t>(it - beta.begin());
  d.beta_peak = *it;
  d.gamma_peak = gm[k];
  // ln beta = ln beta_peak - (gamma - gamma_peak)/gamma_beta over the positive part after the peak.
  std::vector<double> x, y;
  for (std::size_t i = k; i < beta.size() && beta[i] > 0.02 * d.beta_peak; ++i) {
    x.push_back(gm[i] - d.gamma_peak);
    y.push_back(std::log(beta[i]));
  }
  if (x.size() >= 3 && d.beta_peak > 0.0) {
    const auto [slope, icpt] = LinearFit(x, y);
    if (slope < 0.0) {
      d.decay_found = true;
      d.gamma_beta = -1.0 / slope;
      double ss = 0.0, sxx = 0.0, mx = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = y[i] - (icpt + slope * x[i]);
        ss += r * r;
        sxx += (x[i] - mx) * (x[i] - mx);
      }
      const double se_slope = std::sqrt(ss / std::max<double>(1.0, static_cast<double>(x.size()) - 2.0) / sxx);
      d.se_gamma_beta = se_slope / (slope * slope);
    }
  }
  return d;
}

SofteningFit FitSoftening(const std::vector<double>& strain, const std::vector<double>& mu, double mu_ss,
                          const Peak& peak, double h0, double t_b) {
  SofteningFit f;
  if (!(t_b > 0.0) || !(peak.value > mu_ss)) return f;
  const auto g = BatchMeans(strain, 5), m = BatchMeans(mu, 5);
  std::vector<double> x, y;
  const double excess0 = peak.value - mu_ss;
  double x_5 = -1.0;  // band-local strain at which the excess fell below 5 % (none: -1)
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g[i] < peak.strain) continue;
    const double xi = (g[i] - peak.strain) * h0 / t_b;  // band-local plastic strain
    const double e = m[i] - mu_ss;
    if (e < 0.05 * excess0) {  // into the noise
      x_5 = xi;
      break;
    }
    x.push_back(xi);
    y.push_back(std::log(e / excess0));
  }
  const auto [slope, icpt] = x.size() >= 3 ? LinearFit(x, y) : std::pair<double, double>{0.0, 0.0};
  if (x.size() < 3 || !(slope < 0.0)) {
    // no fit; the Cosserat layer still needs a strain scale for the peak it is given (cosserat/params.cpp),
    // and the drop to 5 % bounds it: exp(-x_5 / gamma_s) = 0.05
    if (x_5 > 0.0) {
      f.found = f.one_point = true;
      f.x_5 = x_5;
      f.gamma_s = x_5 / std::log(20.0);
      f.standard_error = std::numeric_limits<double>::quiet_NaN();
    }
    return f;
  }
  f.found = true;
  f.gamma_s = -1.0 / slope;
  double ss = 0.0, sxx = 0.0;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (icpt + slope * x[i]);
    ss += r * r;
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  f.standard_error = std::sqrt(ss / std::max<double>(1.0, static_cast<double>(x.size()) - 2.0) / sxx) / (slope * slope);
  return f;
}

BandStress BandAverages(const Profile& p, double y_c, double t_b, double r_internal, const std::array<double, 4>& h) {
  BandStress b;
  for (Eigen::Index g = 0; g < p.size(); ++g) {
    if (std::abs(p.grid.y(g) - y_c) >= 0.5 * t_b) continue;
    Eigen::Matrix3d sig, mu;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        sig(i, j) = p.sigma(Tij(i, j), g);
        mu(i, j) = p.mu(Tij(i, j), g);
      }
    }
    if (!sig.allFinite() || !mu.allFinite()) continue;
    // docs/theory/cosserat.md#plasticity: tau^2 = h1 s:s + h2 s:s^T + (h3 mu:mu + h4 mu:mu^T)/R^2, s = dev sigma, p = -tr/3.
    const double pr = -sig.trace() / 3.0;
    const Eigen::Matrix3d s = sig + pr * Eigen::Matrix3d::Identity();
    const double ts2 = h[0] * Dev2(s) + h[1] * (s.array() * s.transpose().array()).sum();
    const double tm2 = (h[2] * Dev2(mu) + h[3] * (mu.array() * mu.transpose().array()).sum()) /
                       (r_internal * r_internal);
    b.p += pr;
    b.tau_s += std::sqrt(std::max(ts2, 0.0));
    b.tau_m += std::sqrt(std::max(tm2, 0.0));
    b.tau_inv += std::sqrt(std::max(ts2 + tm2, 0.0));
    b.abs_mu_zy += std::abs(mu(2, 1));
    b.shear_rate += p.shear_rate(g);
    ++b.points;
  }
  if (b.points > 0) {
    const double n = b.points;
    b.p /= n;
    b.tau_s /= n;
    b.tau_m /= n;
    b.tau_inv /= n;
    b.abs_mu_zy /= n;
    b.shear_rate /= n;
  }
  return b;
}

double InternalLengthFromFlow(const Profile& p, double lo, double hi, const std::array<double, 4>& h) {
  double rate_max = 0.0;
  for (Eigen::Index g = 0; g < p.size(); ++g) {
    if (p.grid.y(g) >= lo && p.grid.y(g) <= hi && std::isfinite(p.shear_rate(g))) rate_max = std::max(rate_max, p.shear_rate(g));
  }
  double sak = 0.0, skk = 0.0;
  for (Eigen::Index g = 0; g < p.size(); ++g) {
    const double rate = p.shear_rate(g);
    if (p.grid.y(g) < lo || p.grid.y(g) > hi || !(rate > 0.1 * rate_max)) continue;
    const double tau_xy = -0.5 * (p.sigma(Tij(0, 1), g) + p.sigma(Tij(1, 0), g));
    const double k = p.curvature_rate(Tij(2, 1), g);
    const double a = (h[2] * p.mu(Tij(2, 1), g) + h[3] * p.mu(Tij(1, 2), g)) * rate / (2.0 * (h[0] + h[1]) * tau_xy);
    if (!std::isfinite(a) || !std::isfinite(k) || !(tau_xy > 0.0)) continue;
    sak += a * k;
    skk += k * k;
  }
  const double r2 = skk > 0.0 ? sak / skk : kNaN;
  return r2 > 0.0 ? std::sqrt(r2) : kNaN;
}

std::pair<double, double> K0FromProfile(const Profile& p) {
  const double lo = p.BulkLow(), hi = p.BulkHigh();
  double xx = 0.0, yy = 0.0, zz = 0.0;
  for (Eigen::Index g = 0; g < p.size(); ++g) {
    if (p.grid.y(g) < lo || p.grid.y(g) > hi) continue;
    xx += p.sigma(Tij(0, 0), g);
    yy += p.sigma(Tij(1, 1), g);
    zz += p.sigma(Tij(2, 2), g);
  }
  return {xx / yy, zz / yy};
}

StageSummary SummarizeStage(const StageInput& in) {
  StageSummary out;
  // d50/2 until the steady profiles measure it (InternalLengthFromFlow), unless given
  double r_int = in.internal_length > 0.0 ? in.internal_length : 0.5 * in.d50;
  Provenance prov;
  prov.runs = {in.run};
  prov.stage = in.stage;
  prov.seeds = {in.seed};

  // Steady state of mu and H and mu's steady value (docs/theory/homogenization.md#steady-state-and-uncertainty;
  // the one definition, common/steady_value.h). Not steady: the stage's second half, its mean and no error.
  out.steady = DetectSteadyState(in.strain, {in.mu, in.height}, in.flagged_strains);
  if (!out.steady.steady) out.failures.push_back("no steady state: " + out.steady.reason);
  const auto from = static_cast<std::ptrdiff_t>(out.steady.start_index);
  const double dgamma = in.strain.size() > 1 ? (in.strain.back() - in.strain.front()) / (in.strain.size() - 1) : 1.0;
  const SteadyValue& sv = out.steady.value;
  out.mu.mean = sv.mean;
  out.mu.standard_error = sv.standard_error;
  // the block length of the steady profiles' statistics: the batch length of mu's error
  out.mu.decorrelation_strain = 2.0 * sv.correlation_strain;
  out.mu.plateau_found = sv.steady;
  out.mu_peak = FindPeak(in.strain, in.mu);
  prov.strain_begin = out.steady.start_strain;
  prov.strain_end = out.steady.end_strain;

  Provenance p_all = prov;
  p_all.strain_begin = in.strain.empty() ? kNaN : in.strain.front();
  auto set = [&](const char* key, double v, double se, const Provenance& pv, const std::string& method) {
    if (!std::isfinite(v)) return;
    Provenance q = pv;
    q.method = method;
    out.params.Set(key, v, se, q);
  };
  set("d50", in.d50, 0.0, p_all, "median grain diameter by number");
  set("r_mean", in.r_mean, 0.0, p_all, "mean grain radius");
  set("R", r_int, 0.0, p_all, in.internal_length > 0.0 ? "given" : "default d50/2");
  {
    char method[400];
    if (sv.steady) {
      std::snprintf(method, sizeof method,
                    "steady mean of tau/sigma_n (plates); 1 sigma of the mean from batches of 2 correlation strains "
                    "(%.3g each, %.1f in the window), at least the spectral estimate",
                    sv.correlation_strain, sv.correlation_lengths);
    } else {
      std::snprintf(method, sizeof method, "NOT STEADY: mean of tau/sigma_n over the stage's second half, no error; %s",
                    sv.Text().c_str());
    }
    set("mu_ss", out.mu.mean, out.mu.standard_error, prov, method);
  }
  set("mu_peak", out.mu_peak.value, out.mu_peak.standard_error, p_all, "max of 5-sample batch means of tau/sigma_n");
  set("gamma_peak", out.mu_peak.strain, 2.5 * dgamma, p_all, "strain of the peak batch");
  if (in.solid_density > 0.0 && in.pressure > 0.0 && !in.height.empty()) {
    const double hmean = std::accumulate(in.height.begin() + from, in.height.end(), 0.0) / (in.height.end() - (in.height.begin() + from));
    set("inertial_number", in.plate_velocity * in.d50 * std::sqrt(in.solid_density / in.pressure) / hmean, kNaN, prov,
        "V d50 sqrt(rho_s/P) / <H>");
  }
  if (in.h0 > 0.0) {
    const DilatancyFit dil = FitDilatancy(in.strain, in.height, in.h0);
    set("beta_peak", dil.beta_peak, kNaN, p_all, "max of dH/dU from 5-sample batch means");
    if (dil.decay_found) set("beta_decay", dil.gamma_beta, dil.se_gamma_beta, p_all, "log-linear fit of beta after the peak");
  }

  // Band: per-window erf fits, averaged (docs/theory/homogenization.md#shear-band-thickness).
  out.band = AverageBands(in.band_fits);
  if (out.band.windows > 0) {
    set("t_b", out.band.t_b, out.band.se_t_b, prov, "erf fit of particle velocities per window, averaged");
    set("t_b_over_d50", out.band.t_b / in.d50, out.band.se_t_b / in.d50, prov, "t_b / d50");
    set("y_c", out.band.y_c, out.band.se_y_c, prov, "band centre per window, averaged");
    if (in.h0 > 0.0) {
      const SofteningFit sf = FitSoftening(in.strain, in.mu, out.mu.mean, out.mu_peak, in.h0, out.band.t_b);
      if (sf.found && !sf.one_point) {
        set("softening", sf.gamma_s, sf.standard_error, p_all, "log-linear fit in band-local plastic strain");
      } else if (sf.found) {
        char method[256];
        std::snprintf(method, sizeof method,
                      "one-point estimate: the excess over mu_ss fell below 5 %% at band-local plastic strain %.3g, "
                      "too soon after the peak for a fit at this output spacing: %.3g / ln 20; a first guess",
                      sf.x_5, sf.x_5);
        set("softening", sf.gamma_s, sf.standard_error, p_all, method);
      }
    }
  }

  // Profiles over the steady window: block averages (one mean profile per block, docs/theory/homogenization.md#steady-state-and-uncertainty).
  std::vector<Profile> steady_profiles;
  std::vector<double> ps;
  for (std::size_t k = 0; k < in.profiles.size(); ++k) {
    if (k < in.profile_strain.size() && in.profile_strain[k] >= out.steady.start_strain) {
      steady_profiles.push_back(in.profiles[k]);
      ps.push_back(in.profile_strain[k]);
    }
  }
  if (steady_profiles.size() >= 2) {
    const double dps = (ps.back() - ps.front()) / (ps.size() - 1);
    const int bl = std::max(1, static_cast<int>(std::ceil(out.mu.decorrelation_strain / std::max(dps, 1e-300))));
    const ProfileStatistics stats = BlockAverage(steady_profiles, bl);
    if (stats.blocks >= 2) {
      out.profile_check = CheckSteadyProfile(stats);
      if (!out.profile_check->constant_stress) out.failures.push_back("C2: steady sigma_xy or sigma_yy not constant (largest deviation beyond the limit in SE)");
      if (!out.profile_check->moment_balance) out.failures.push_back("C3: time-averaged moment balance residual > 1e-2 tau");
    }
    // The internal length from the flow rule, per block-mean profile over the bulk (docs/theory/cosserat.md#internal-length-from-the-grains).
    if (in.internal_length <= 0.0) {
      std::vector<double> lengths;
      for (std::size_t b = 0; b + static_cast<std::size_t>(bl) <= steady_profiles.size(); b += static_cast<std::size_t>(bl)) {
        const Profile m = MeanProfile(std::vector<Profile>(steady_profiles.begin() + static_cast<std::ptrdiff_t>(b),
                                                           steady_profiles.begin() + static_cast<std::ptrdiff_t>(b + bl)));
        const double r = InternalLengthFromFlow(m, m.BulkLow(), m.BulkHigh(), in.h);
        if (std::isfinite(r)) lengths.push_back(r);
      }
      if (lengths.size() >= 2) {
        const auto [m, se] = MeanSe(lengths);
        r_int = m;
        set("R", m, se, prov,
            "flow rule: kappa_dot_zy = (h3 mu_zy + h4 mu_yz) gamma_dot / (2 (h1 + h2) tau_xy R^2), least squares over the "
            "flowing bulk of each block-mean profile; mean and SE over blocks");
      }
    }
    const RotationBoundaryRatio eta = EtaOmega(stats.mean, in.d50);
    set("eta_omega_bottom", eta.bottom, kNaN, prov, "W_z / Omega_dot_z at y_b + d50, mean profile");
    set("eta_omega_top", eta.top, kNaN, prov, "W_z / Omega_dot_z at y_t - d50, mean profile");
    // Spin at the plates against the layer's largest: W_z / Omega_dot_z is a ratio of two small numbers
    // where the grains move with a plate, this is not (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection).
    {
      const Profile& mp = stats.mean;
      double w_max = 0.0;
      for (Eigen::Index g = 0; g < mp.size(); ++g) {
        const double y = mp.grid.y(g), w = mp.micro_rotation_rate(2, g);
        if (y >= mp.grid.y_bottom && y <= mp.grid.y_top && std::isfinite(w)) w_max = std::max(w_max, std::abs(w));
      }
      const double wb = Interpolate(mp, mp.micro_rotation_rate, 2, mp.grid.y_bottom + in.d50);
      const double wt = Interpolate(mp, mp.micro_rotation_rate, 2, mp.grid.y_top - in.d50);
      if (w_max > 0.0 && std::isfinite(wb) && std::isfinite(wt)) {
        set("spin_ratio_plates", 0.5 * (std::abs(wb) + std::abs(wt)) / w_max, kNaN, prov,
            "mean |W_z| at y_b + d50 and y_t - d50 over the largest |W_z| of the layer, mean profile");
      }
    }
    // Band measures per block profile -> mean and SE over blocks.
    if (out.band.windows > 0) {
      std::vector<double> mu_dp, zeta, mu_rho, ratio, ib;
      for (std::size_t b = 0; b + static_cast<std::size_t>(bl) <= steady_profiles.size(); b += static_cast<std::size_t>(bl)) {
        const Profile m = MeanProfile(std::vector<Profile>(steady_profiles.begin() + static_cast<std::ptrdiff_t>(b),
                                                           steady_profiles.begin() + static_cast<std::ptrdiff_t>(b + bl)));
        const BandStress bs = BandAverages(m, out.band.y_c, out.band.t_b, r_int, in.h);
        if (bs.points == 0 || !(bs.p > 0.0)) continue;
        mu_dp.push_back(bs.tau_inv / bs.p);
        zeta.push_back(bs.abs_mu_zy / (r_int * bs.p));
        mu_rho.push_back(bs.tau_m / bs.p);
        ratio.push_back(bs.tau_s > 0.0 ? bs.tau_m / bs.tau_s : kNaN);
        if (in.solid_density > 0.0 && in.pressure > 0.0) {
          ib.push_back(bs.shear_rate * in.d50 * std::sqrt(in.solid_density / in.pressure));
        }
      }
      auto put = [&](const char* key, const std::vector<double>& v, const char* method) {
        const auto [m, se] = MeanSe(v);
        set(key, m, se, prov, method);
      };
      put("mu_dp", mu_dp, "<tau_inv>_b / <p>_b over block-mean profiles (invariant of docs/theory/cosserat.md#plasticity)");
      put("zeta_r", zeta, "<|mu_zy|>_b / (R <p>_b) over block-mean profiles");
      put("mu_rho", mu_rho, "<tau_m>_b / <p>_b over block-mean profiles");
      put("couple_ratio", ratio, "<tau_m>_b / <tau_s>_b over block-mean profiles");
      put("inertial_number_band", ib, "<gamma_dot>_b d50 sqrt(rho_s/P)");
    }
  }
  // The problem of the stage (plates, load, grains), for the layer that solves it again.
  set("H0", in.h0 > 0.0 ? in.h0 : kNaN, 0.0, p_all, "plate gap at the start of the stage (time series)");
  set("P", in.pressure > 0.0 ? in.pressure : kNaN, 0.0, p_all, "normal stress of the stage (scene)");
  set("V", in.plate_velocity > 0.0 ? in.plate_velocity : kNaN, 0.0, p_all, "plate speed of the stage (scene)");
  set("strain_stage", in.stage_strain > 0.0 ? in.stage_strain : kNaN, 0.0, p_all, "stage strain (scene)");
  set("rho_s", in.solid_density > 0.0 ? in.solid_density : kNaN, 0.0, p_all, "grain density (scene)");
  if (in.rolling_friction > 0.0) set("mu_roll_dem", in.rolling_friction, 0.0, p_all, "DEM rolling friction (scene)");
  if (in.rolling_damping > 0.0) {
    set("eta_roll_dem", in.rolling_damping, 0.0, p_all, "DEM rolling damping ratio (scene)");
    set("eta_roll_eff", in.rolling_damping_effective, 0.0, p_all,
        "eta_r C_eff / C_r of the scene's rolling-dashpot scheme at its step (gouge check)");
  }

  // Moduli.
  if (in.g_measured) set("G", *in.g_measured, kNaN, p_all, "initial slope of tau vs gamma (given)");
  if (in.k_measured) set("K", *in.k_measured, kNaN, p_all, "dP/d eps_v in confinement (given)");
  if (in.affine) {
    set("G_voigt", in.affine->g_voigt, kNaN, p_all, "affine Hertz-Mindlin contact estimate");
    set("Gc_voigt", in.affine->gc_voigt, kNaN, p_all, "affine Hertz-Mindlin contact estimate");
  }
  if (in.g_measured) {
    const double g = *in.g_measured;
    set("Gc", in.affine ? in.affine->Gc(g) : 0.5 * g, kNaN, p_all, in.affine ? "G Gc_voigt / G_voigt" : "fallback G/2");
    set("M_std", 4.0 * g * r_int * r_int, kNaN, p_all, "4 G R^2");
    if (in.affine) set("M_roll", in.affine->MRoll(g), kNaN, p_all, "(G/G_voigt) affine rolling-spring sum");
  }
  const std::array<double, 4> gg = DualCoefficients(in.h);
  const char* hk[4] = {"h1", "h2", "h3", "h4"};
  const char* gk[4] = {"g1", "g2", "g3", "g4"};
  for (int i = 0; i < 4; ++i) {
    set(hk[i], in.h[i], 0.0, p_all, "invariant coefficient (default of docs/theory/cosserat.md#plasticity unless given)");
    set(gk[i], gg[i], 0.0, p_all, "dual of h (docs/theory/cosserat.md#plasticity)");
  }

  // Dissipation and energy balance (docs/theory/homogenization.md#energy-dissipation-split).
  if (in.steady_ledger) {
    out.fractions = Fractions(*in.steady_ledger);
    out.energy = CheckEnergyBalance(*in.steady_ledger, in.energy_tolerance);
    set("chi_r", out.fractions->chi_r, kNaN, prov, "ledger totals over the steady window");
    set("chi_r_plastic", out.fractions->chi_r_plastic, kNaN, prov, "ledger totals over the steady window");
    set("chi_v", out.fractions->chi_v, kNaN, prov, "ledger totals over the steady window");
    if (!out.energy->closed) out.failures.push_back("C5: " + out.energy->Summary());
  }

  // Snapshot checks C1-C4.
  std::vector<double> c1s, c1n;
  for (const BalanceReport& r : in.snapshot_checks) {
    out.worst_c2 = std::max(out.worst_c2, r.momentum_error);
    out.worst_c3 = std::max(out.worst_c3, r.angular_error);
    out.worst_c4 = std::max(out.worst_c4, r.mass_error);
    c1s.push_back(r.shear.mismatch);
    c1n.push_back(r.normal.mismatch);
  }
  if (!c1s.empty()) {
    const auto [ms, ses] = MeanSe(c1s);
    const auto [mn, sen] = MeanSe(c1n);
    out.c1_shear_mismatch = ms;
    out.c1_shear_error = ses;
    out.c1_normal_mismatch = mn;
    // C1 (docs/theory/homogenization.md#consistency-checks): within 2 % or within 2 standard errors.
    if (std::abs(ms) > 0.02 && !(std::abs(ms) <= 2.0 * ses)) out.failures.push_back("C1: layer-mean sigma_xy differs from F_top_x/A");
    if (std::abs(mn) > 0.02 && !(std::abs(mn) <= 2.0 * sen)) out.failures.push_back("C1: layer-mean sigma_yy differs from F_top_y/A");
  }
  if (out.worst_c2 > 1e-9) out.failures.push_back("C2: per-snapshot momentum identity broken");
  if (out.worst_c3 > 1e-9) out.failures.push_back("C3: per-snapshot angular momentum identity broken");
  if (out.worst_c4 > 1e-9) out.failures.push_back("C4: coarse-grained mass differs from the grain mass");
  return out;
}

std::string StageSummary::Text() const {
  std::ostringstream o;
  char buf[256];
  const auto& prov = params.Has("mu_ss") ? params.Get("mu_ss").provenance : Provenance{};
  std::snprintf(buf, sizeof buf, "stage %d  steady from gamma = %.3f to %.3f%s\n", prov.stage, steady.start_strain,
                steady.end_strain, steady.steady ? "" : "  (NO STEADY STATE)");
  o << buf;
  o << "  mu_ss = " << steady.value.Text() << "\n";
  std::snprintf(buf, sizeof buf, "  mu_peak = %.4f at gamma = %.3f\n", mu_peak.value, mu_peak.strain);
  o << buf;
  if (band.windows > 0) {
    std::snprintf(buf, sizeof buf, "  band: t_b = %.4g +- %.2g m, y_c = %.4g +- %.2g m over %d windows%s\n", band.t_b,
                  band.se_t_b, band.y_c, band.se_y_c, band.windows, band.wall_attached ? " (wall-attached in some)" : "");
    o << buf;
  }
  if (fractions) {
    std::snprintf(buf, sizeof buf,
                  "  dissipation: sliding %.1f %%, rolling plastic %.1f %%, rolling viscous %.1f %%, normal visc. %.1f %%, "
                  "tangential visc. %.1f %%\n  chi_r = %.3f, chi_r_plastic = %.3f, chi_v = %.3f\n",
                  100 * fractions->sliding, 100 * fractions->rolling_plastic, 100 * fractions->rolling_viscous,
                  100 * fractions->normal_viscous, 100 * fractions->tangential_viscous, fractions->chi_r,
                  fractions->chi_r_plastic, fractions->chi_v);
    o << buf;
  }
  if (energy) o << "  " << energy->Summary() << "\n";
  std::snprintf(buf, sizeof buf, "  C1 layer mean vs plate: shear %+.2e (SE %.1e), normal %+.2e\n", c1_shear_mismatch,
                c1_shear_error, c1_normal_mismatch);
  o << buf;
  std::snprintf(buf, sizeof buf, "  C2/C3/C4 per-snapshot identities: worst %.1e / %.1e / %.1e\n", worst_c2, worst_c3, worst_c4);
  o << buf;
  if (profile_check) o << profile_check->Summary();
  if (failures.empty()) {
    o << "  all checks passed\n";
  } else {
    for (const auto& f : failures) o << "  FAILED: " << f << "\n";
  }
  return o.str();
}

ParameterSet CombineSeedParameters(const std::vector<StageSummary>& runs) {
  ParameterSet out;
  if (runs.empty()) return out;
  for (const auto& [key, first] : runs.front().params.entries()) {
    std::vector<double> v, se;
    Provenance prov = first.provenance;
    prov.runs.clear();
    prov.seeds.clear();
    bool all = true;
    for (const auto& r : runs) {
      if (!r.params.Has(key)) {
        all = false;
        break;
      }
      const Parameter& p = r.params.Get(key);
      v.push_back(p.value);
      se.push_back(p.standard_error);
      prov.runs.insert(prov.runs.end(), p.provenance.runs.begin(), p.provenance.runs.end());
      prov.seeds.insert(prov.seeds.end(), p.provenance.seeds.begin(), p.provenance.seeds.end());
      prov.strain_begin = std::max(prov.strain_begin, p.provenance.strain_begin);
    }
    if (!all) continue;
    const bool have_se = std::all_of(se.begin(), se.end(), [](double s) { return std::isfinite(s) && s > 0.0; });
    std::vector<double> se_used = se;
    if (!have_se) std::fill(se_used.begin(), se_used.end(), 1.0);
    const EnsembleResult e = CombineSeeds(v, se_used);
    char buf[200];
    if (have_se) {
      std::snprintf(buf, sizeof buf, "; ensemble of %d seeds, chi2 = %.3g (%d dof), p = %.3g%s", e.seeds, e.chi2, e.dof,
                    e.p_value, e.consistent ? "" : " INCONSISTENT");
    } else {
      std::snprintf(buf, sizeof buf, "; ensemble of %d seeds (no within-run errors: no chi2)", e.seeds);
    }
    prov.method = first.provenance.method + buf;
    out.Set(key, e.mean, runs.size() > 1 ? e.standard_error : first.standard_error, prov);
  }
  return out;
}

}  // namespace gouge::homogenize
