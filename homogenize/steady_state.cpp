#include "homogenize/steady_state.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "common/input_error.h"

namespace gouge::homogenize {

namespace {
double Mean(const std::vector<double>& x, std::size_t from = 0) {
  if (x.size() <= from) return std::numeric_limits<double>::quiet_NaN();
  return std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(from), x.end(), 0.0) /
         static_cast<double>(x.size() - from);
}
}  // namespace

BlockAverageResult BlockAverage(const std::vector<double>& x, double dgamma) {
  BlockAverageResult r;
  r.mean = Mean(x);
  std::vector<double> b = x;
  int length = 1;
  while (b.size() >= 2) {
    const double m = Mean(b);
    double c0 = 0.0;
    for (double v : b) c0 += (v - m) * (v - m);
    c0 /= static_cast<double>(b.size());
    BlockingLevel lv;
    lv.block_length = length;
    lv.blocks = static_cast<int>(b.size());
    lv.standard_error = std::sqrt(c0 / static_cast<double>(b.size() - 1));
    lv.error_of_error = lv.standard_error / std::sqrt(2.0 * static_cast<double>(b.size() - 1));
    r.levels.push_back(lv);
    std::vector<double> next(b.size() / 2);
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
    b.swap(next);
    length *= 2;
  }
  // Reliable levels only.
  std::vector<BlockingLevel> ok;
  for (const auto& lv : r.levels) {
    if (lv.blocks >= kMinBlocks) ok.push_back(lv);
  }
  if (ok.empty()) {
    r.standard_error = r.levels.empty() ? std::numeric_limits<double>::quiet_NaN() : r.levels.back().standard_error;
    return r;
  }
  for (std::size_t k = 0; k + 2 < ok.size(); ++k) {
    // Plateau: the next two levels lie within the combined one-sigma bars of this one.
    bool flat = true;
    for (std::size_t j = k + 1; j <= k + 2; ++j) {
      if (ok[j].standard_error > ok[k].standard_error + ok[k].error_of_error + ok[j].error_of_error) flat = false;
    }
    if (flat) {
      r.plateau_found = true;
      r.standard_error = ok[k].standard_error;
      r.plateau_block_length = ok[k].block_length;
      break;
    }
  }
  if (!r.plateau_found) {
    // Still rising: report the largest reliable SE (a lower bound) and say so.
    const auto it = std::max_element(ok.begin(), ok.end(), [](const auto& a, const auto& c) {
      return a.standard_error < c.standard_error;
    });
    r.standard_error = it->standard_error;
    r.plateau_block_length = it->block_length;
  }
  r.decorrelation_strain = r.plateau_block_length * dgamma;
  return r;
}

int MserTruncation(const std::vector<double>& x, int batch) { return static_cast<int>(MserStart(x, batch)); }

std::pair<double, double> LinearFit(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = Mean(x), my = Mean(y);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
  return {slope, my - slope * mx};
}

SteadyStateResult DetectSteadyState(const std::vector<double>& strain,
                                    const std::vector<std::vector<double>>& series,
                                    const std::vector<double>& flagged_strains) {
  SteadyStateResult r;
  if (series.empty()) return r;
  const std::vector<std::vector<double>> also(series.begin() + 1, series.end());
  const SteadyValue v = RefuseFlaggedWindow(EstimateSteadyValue(strain, series.front(), also), flagged_strains);
  r.steady = v.steady;
  r.start_index = static_cast<int>(v.start_index);
  r.start_strain = v.start_strain;
  r.end_strain = v.end_strain;
  r.trend = v.trend;
  r.trend_limit = v.trend_limit;
  r.reason = v.reason;
  r.value = v;
  return r;
}

std::vector<double> ResampleAtStrain(const std::vector<double>& strain, const std::vector<double>& x,
                                     double dgamma, std::vector<double>* new_strain) {
  return ResampleSeries(strain, x, dgamma, new_strain);
}

double GammaQ(double a, double x) {
  // Numerical Recipes gser / gcf, to 1e-14.
  if (x <= 0.0) return 1.0;
  const double gln = std::lgamma(a);
  if (x < a + 1.0) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 1000; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-x + a * std::log(x) - gln);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - gln) * h;
}

EnsembleResult CombineSeeds(const std::vector<double>& values, const std::vector<double>& se) {
  EnsembleResult r;
  r.seeds = static_cast<int>(values.size());
  if (values.size() != se.size()) {
    throw InputError("ensemble", "standard_errors", std::to_string(se.size()),
                     "one standard error per seed (" + std::to_string(values.size()) + ")");
  }
  if (values.empty()) return r;
  r.mean = Mean(values);
  double ss = 0.0;
  for (std::size_t k = 0; k < values.size(); ++k) {
    ss += (values[k] - r.mean) * (values[k] - r.mean);
    r.chi2 += (values[k] - r.mean) * (values[k] - r.mean) / (se[k] * se[k]);
  }
  r.dof = r.seeds - 1;
  if (r.dof > 0) {
    r.standard_error = std::sqrt(ss / r.dof) / std::sqrt(static_cast<double>(r.seeds));
    r.p_value = GammaQ(0.5 * r.dof, 0.5 * r.chi2);
    r.consistent = r.p_value >= 0.01;
  } else {
    r.standard_error = se.front();
  }
  return r;
}

}  // namespace gouge::homogenize
