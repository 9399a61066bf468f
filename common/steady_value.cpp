#include "common/steady_value.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "common/input_error.h"

namespace gouge {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MeanOf(const std::vector<double>& x, std::size_t begin, std::size_t end) {
  if (end <= begin) return kNaN;
  return std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(begin), x.begin() + static_cast<std::ptrdiff_t>(end),
                         0.0) /
         static_cast<double>(end - begin);
}

// Least-squares slope of x against its sample index over [begin, end).
double IndexSlope(const std::vector<double>& x, std::size_t begin, std::size_t end) {
  const double n = static_cast<double>(end - begin);
  const double mi = 0.5 * (n - 1.0), mx = MeanOf(x, begin, end);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const double di = static_cast<double>(i - begin) - mi;
    sxx += di * di;
    sxy += di * (x[i] - mx);
  }
  return sxx > 0.0 ? sxy / sxx : 0.0;
}
}  // namespace

SeriesStatistics MeasureSeries(const std::vector<double>& x, std::size_t begin, std::size_t end, double dgamma) {
  SeriesStatistics s;
  end = std::min(end, x.size());
  const std::size_t n = end > begin ? end - begin : 0;
  if (n < 2) {
    s.mean = MeanOf(x, begin, end);
    s.spread = s.spectral_error = s.batch_error = s.standard_error = kNaN;
    return s;
  }
  s.mean = MeanOf(x, begin, end);
  double c0 = 0.0;
  for (std::size_t i = begin; i < end; ++i) c0 += (x[i] - s.mean) * (x[i] - s.mean);
  s.spread = std::sqrt(c0 / static_cast<double>(n - 1));
  c0 /= static_cast<double>(n);
  // Integrated autocorrelation time with Sokal's automatic window: the smallest M >= 5 tau(M). A
  // window that reaches a quarter of the series has not resolved the correlation (the series wanders
  // on the scale of the window): tau_converged = false.
  s.tau_int = 0.5;
  if (c0 > 0.0) {
    for (std::size_t m = 1; m < n / 4; ++m) {
      double cm = 0.0;
      for (std::size_t i = begin; i + m < end; ++i) cm += (x[i] - s.mean) * (x[i + m] - s.mean);
      s.tau_int += cm / (static_cast<double>(n) * c0);
      if (static_cast<double>(m) >= 5.0 * s.tau_int) {
        s.tau_converged = true;
        break;
      }
    }
  } else {
    s.tau_converged = true;
  }
  s.tau_int = std::max(s.tau_int, 0.5);
  const double g = 2.0 * s.tau_int;  // samples per independent sample
  s.correlation_strain = g * dgamma;
  // Zero-frequency spectral estimate, with the mean-subtraction bias of the sample variance removed
  // (E s^2 = sigma^2 (1 - g/n) for n >> g).
  const double frac = std::min(g / static_cast<double>(n), 0.9);
  s.spectral_error = s.spread * std::sqrt(g / static_cast<double>(n)) / std::sqrt(1.0 - frac);
  // Batch means with batches of two correlation strains.
  const std::size_t b = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(2.0 * g)));
  s.batches = static_cast<int>(n / b);
  if (s.batches >= 2) {
    std::vector<double> means;
    // batches end at the window's end (its start is the less steady part)
    const std::size_t first = end - static_cast<std::size_t>(s.batches) * b;
    for (int k = 0; k < s.batches; ++k) means.push_back(MeanOf(x, first + k * b, first + (k + 1) * b));
    const double mb = std::accumulate(means.begin(), means.end(), 0.0) / static_cast<double>(means.size());
    double ss = 0.0;
    for (double v : means) ss += (v - mb) * (v - mb);
    s.batch_error = std::sqrt(ss / static_cast<double>(s.batches - 1) / static_cast<double>(s.batches));
  } else {
    s.batch_error = kNaN;
  }
  const double base = std::isfinite(s.batch_error) ? std::max(s.batch_error, s.spectral_error) : s.spectral_error;
  s.standard_error = base * std::sqrt(1.0 + kShortWindowWidening * g / static_cast<double>(n));
  return s;
}

std::vector<double> ResampleSeries(const std::vector<double>& strain, const std::vector<double>& x, double dgamma,
                                   std::vector<double>* new_strain) {
  std::vector<double> out, gs;
  if (strain.size() < 2 || x.size() != strain.size() || !(dgamma > 0.0)) return out;
  std::size_t i = 1;
  for (double g = strain.front(); g <= strain.back() + 1e-12 * dgamma; g += dgamma) {
    while (i + 1 < strain.size() && strain[i] < g) ++i;
    const double t = (g - strain[i - 1]) / (strain[i] - strain[i - 1]);
    out.push_back((1.0 - t) * x[i - 1] + t * x[i]);
    gs.push_back(g);
  }
  if (new_strain) *new_strain = gs;
  return out;
}

std::size_t MserStart(const std::vector<double>& x, int batch) {
  const std::size_t bl = static_cast<std::size_t>(std::max(1, batch));
  const std::size_t m = x.size() / bl;
  if (m < 4) return 0;
  std::vector<double> b(m);
  for (std::size_t j = 0; j < m; ++j) b[j] = MeanOf(x, j * bl, (j + 1) * bl);
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_d = 0;
  for (std::size_t d = 0; d <= m / 2; ++d) {
    const double mean = std::accumulate(b.begin() + static_cast<std::ptrdiff_t>(d), b.end(), 0.0) /
                        static_cast<double>(m - d);
    double ss = 0.0;
    for (std::size_t j = d; j < m; ++j) ss += (b[j] - mean) * (b[j] - mean);
    const double k = static_cast<double>(m - d);
    if (ss / (k * k) < best) {
      best = ss / (k * k);
      best_d = d;
    }
  }
  return best_d * bl;
}

double WindowStrainForPrecision(double spread, double correlation_strain, double precision) {
  if (!(spread >= 0.0) || !(correlation_strain > 0.0) || !(precision > 0.0)) return kNaN;
  const double independent = (spread / precision) * (spread / precision);
  return correlation_strain * std::max(independent, kMinCorrelationLengths);
}

SteadyValue EstimateSteadyValue(const std::vector<double>& strain, const std::vector<double>& x,
                                const std::vector<std::vector<double>>& also) {
  SteadyValue r;
  const std::size_t n = strain.size();
  if (x.size() != n) {
    throw InputError("time series", "length", std::to_string(x.size()),
                     "one sample per strain (" + std::to_string(n) + ")");
  }
  for (const auto& y : also) {
    if (y.size() != n) {
      throw InputError("time series", "length", std::to_string(y.size()),
                       "one sample per strain (" + std::to_string(n) + ")");
    }
  }
  r.end_index = n;
  r.standard_error = kNaN;
  r.needed_strain = kNaN;
  if (n < 2) {
    r.reason = "fewer than 2 samples";
    r.mean = MeanOf(x, 0, n);
    r.spread = kNaN;
    return r;
  }
  const double span_all = strain.back() - strain.front();
  const double dgamma = span_all / static_cast<double>(n - 1);
  std::size_t from = MserStart(x);
  for (const auto& y : also) from = std::max(from, MserStart(y));
  const std::size_t mser_from = from;
  const std::size_t step = std::max<std::size_t>(1, n / 20);
  // Candidate windows keep at least a quarter of the stage: a shorter one says more about where the
  // series happened to be quiet than about a steady state.
  const std::size_t min_keep = std::max<std::size_t>(8, n / 4);
  bool any_long_enough = false;
  double ell_max = kNaN;   // the largest resolved correlation strain among the windows tried
  std::string first_reason;  // why the longest window with a resolved correlation failed
  double short_start = kNaN;  // where the first window too short for its correlation began (stage strain)
  for (; from + min_keep <= n; from += step) {
    const SeriesStatistics s = MeasureSeries(x, from, n, dgamma);
    const double span = strain.back() - strain[from];
    if (!s.tau_converged) continue;  // drift or wandering on the scale of the window: a later start may do
    if (!(ell_max >= s.correlation_strain)) ell_max = s.correlation_strain;
    const double lengths = s.correlation_strain > 0.0 ? span / s.correlation_strain : 0.0;
    if (lengths < kMinCorrelationLengths) {
      if (first_reason.empty()) {
        short_start = strain[from] - strain.front();
        char buf[200];
        std::snprintf(buf, sizeof buf, "the window of strain %.3g spans %.1f correlation strains of %.3g (needs %.0f)",
                      span, lengths, s.correlation_strain, kMinCorrelationLengths);
        first_reason = buf;
      }
      break;  // later windows are shorter still
    }
    any_long_enough = true;
    // Trend test on every series: |slope| span against 2 SE of the fitted trend (a stationary series'
    // least-squares trend over the window has SE sqrt(12) SE(mean), SE with the correlation).
    bool pass = true;
    double worst = -1.0;
    std::vector<const std::vector<double>*> all = {&x};
    for (const auto& y : also) all.push_back(&y);
    for (const auto* y : all) {
      const SeriesStatistics sy = y == &x ? s : MeasureSeries(*y, from, n, dgamma);
      const double trend = std::abs(IndexSlope(*y, from, n)) * static_cast<double>(n - 1 - from);
      const double limit = 2.0 * std::sqrt(12.0) * sy.standard_error;
      const double ratio = limit > 0.0 ? trend / limit : (trend > 0.0 ? 1e300 : 0.0);
      if (ratio > worst) {
        worst = ratio;
        r.trend = trend;
        r.trend_limit = limit;
      }
      if (!(trend <= limit)) pass = false;
    }
    if (pass) {
      r.steady = true;
      r.start_index = from;
      r.start_strain = strain[from];
      r.end_strain = strain.back();
      r.mean = s.mean;
      r.spread = s.spread;
      r.standard_error = s.standard_error;
      r.spectral_error = s.spectral_error;
      r.batch_error = s.batch_error;
      r.batches = s.batches;
      r.correlation_strain = s.correlation_strain;
      r.correlation_lengths = lengths;
      r.transient_strain = strain[from] - strain.front();
      return r;
    }
    if (first_reason.empty()) {
      first_reason = "the trend test fails on every window of at least " +
                     std::to_string(static_cast<int>(kMinCorrelationLengths)) + " correlation strains";
    }
  }
  r.reason = !first_reason.empty() ? first_reason
             : n >= 2 * min_keep    ? "the series wanders on the scale of every window (its correlation is not resolved)"
                                    : "too few samples";
  r.transient_strain = strain[std::min(mser_from, n - 1)] - strain.front();
  // Not steady: the mean and spread over the stage's second half, and the strain a steady value needs.
  const std::size_t half = n / 2;
  const SeriesStatistics h = MeasureSeries(x, half, n, dgamma);
  r.start_index = half;
  r.start_strain = strain[half];
  r.end_strain = strain.back();
  r.mean = h.mean;
  r.spread = h.spread;
  r.correlation_strain = std::isfinite(ell_max) ? ell_max : (h.tau_converged ? h.correlation_strain : kNaN);
  r.correlation_lengths = r.correlation_strain > 0.0 ? (strain.back() - strain[half]) / r.correlation_strain : kNaN;
  if (std::isfinite(r.correlation_strain) && r.correlation_strain > 0.0) {
    if (any_long_enough) {
      // the trend persisted on every long window: the transient lasts at least the whole stage
      r.transient_strain = span_all;
      r.needed_is_lower_bound = true;
    } else if (std::isfinite(short_start)) {
      r.transient_strain = std::max(r.transient_strain, short_start);  // the window that fell short began there
    }
    r.needed_strain = r.transient_strain + kMinCorrelationLengths * r.correlation_strain;
  }
  return r;
}

SteadyValue RefuseFlaggedWindow(SteadyValue v, const std::vector<double>& flagged_strains) {
  if (!v.steady) return v;
  const double tol = 1e-9 * std::max(1.0, std::abs(v.end_strain));
  int flagged = 0;
  for (double g : flagged_strains) {
    if (g >= v.start_strain - tol && g <= v.end_strain + tol) ++flagged;
  }
  if (flagged == 0) return v;
  v.steady = false;
  v.standard_error = kNaN;
  v.needed_strain = kNaN;  // a longer stage of the same scheme would be flagged the same way
  v.reason = "the run's watchdog flagged " + std::to_string(flagged) +
             " rows of the window (energy drift, spin jitter or a non-finite state): the series shows the "
             "scheme's jitter, not the layer; change the time step as the run summary says";
  return v;
}

SteadyValue StageSteadyValue(const std::vector<double>& strain, const std::vector<double>& mu,
                             const std::vector<double>& height, double dgamma) {
  std::vector<double> g;
  const std::vector<double> m = ResampleSeries(strain, mu, dgamma, &g);
  const std::vector<double> h = ResampleSeries(strain, height, dgamma);
  return EstimateSteadyValue(g, m, {h});
}

std::string SteadyValue::Text() const {
  char buf[400];
  if (steady) {
    std::snprintf(buf, sizeof buf,
                  "%.4f +- %.4f (1 sigma of the mean; steady over strain %.3f-%.3f, %.1f correlation strains of %.3g)",
                  mean, standard_error, start_strain, end_strain, correlation_lengths, correlation_strain);
    return buf;
  }
  std::string need;
  if (std::isfinite(needed_strain)) {
    char nb[120];
    std::snprintf(nb, sizeof nb, "; a steady value needs a stage of strain %s%.2g", needed_is_lower_bound ? "at least " : "",
                  needed_strain);
    need = nb;
  }
  std::snprintf(buf, sizeof buf, "not steady (%s): mean %.4f, spread %.4f over strain %.3f-%.3f%s", reason.c_str(), mean,
                spread, start_strain, end_strain, need.c_str());
  return buf;
}

}  // namespace gouge
