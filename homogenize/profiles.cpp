#include "homogenize/profiles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "common/input_error.h"
#include "homogenize/coarse_grain.h"

namespace gouge::homogenize {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Calls fn(kernel) with the kernel the options select: the one run-time switch over the kernels.
template <class Fn>
auto WithKernel(KernelKind kind, double w, Fn&& fn) {
  switch (kind) {
    case KernelKind::kGaussian: return fn(GaussianKernel(w));
    case KernelKind::kLucy: return fn(LucyKernel(w));
    case KernelKind::kHeaviside: return fn(HeavisideKernel(w));
  }
  throw InputError("options", "kernel", std::to_string(static_cast<int>(kind)), "gaussian, lucy, heaviside");
}
}  // namespace

KernelKind ParseKernel(std::string_view name, const std::string& source) {
  if (name == GaussianKernel::kName) return KernelKind::kGaussian;
  if (name == LucyKernel::kName) return KernelKind::kLucy;
  if (name == HeavisideKernel::kName) return KernelKind::kHeaviside;
  throw InputError(source, "kernel", std::string(name), "one of gaussian, lucy, heaviside");
}

double MedianDiameter(const dem::ParticleSnapshot& p) {
  if (p.size() == 0) return 0.0;
  std::vector<double> d(p.radius.begin(), p.radius.end());
  const std::size_t mid = d.size() / 2;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(mid), d.end());
  double median = d[mid];
  if (d.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return 2.0 * median;
}

double ResolveWidth(const dem::Snapshot& s, const CgOptions& o) {
  // docs/theory/homogenization.md#coarse-graining: the default w = d50 / 2 removes grain layering (0.7 % left) and biases bands of
  // s >= 2.5 d50 by < 2 %, a bias the band fit removes exactly.
  const double w = o.width > 0.0 ? o.width : 0.5 * MedianDiameter(s.particles);
  if (!(w > 0.0)) throw InputError("options", "width", std::to_string(w), "> 0 (or grains to take d50 from)");
  return w;
}

double ResolveCutoff(const dem::Snapshot& s, const CgOptions& o) {
  return WithKernel(o.kernel, ResolveWidth(s, o), [](const auto& k) { return k.cutoff(); });
}

double KernelVariance(const dem::Snapshot& s, const CgOptions& o) {
  const double w = ResolveWidth(s, o);
  // The Gaussian's truncated variance equals m1 w^2: int u^2 phi = -w^2 int u phi' (phi' = -u phi / w^2).
  return o.kernel == KernelKind::kGaussian ? GaussianKernel(w).GradientMoment() * w * w : w * w;
}

ProfileGrid GridFor(const dem::Snapshot& s, const CgOptions& o) {
  const double w = ResolveWidth(s, o);
  const auto [yb, yt] = PlateContactHeights(s);
  const auto [lo, hi] = GrainExtent(s);
  return MakeCoveringGrid(yb, yt, lo, hi, w, ResolveCutoff(s, o), o.spacing);
}

Profile ComputeProfile(const dem::Snapshot& s, const CgOptions& o, const ProfileGrid& grid) {
  return WithKernel(o.kernel, ResolveWidth(s, o), [&](const auto& k) {
    using K = std::decay_t<decltype(k)>;
    return CoarseGrain<YCoordinates, K>(k, grid).Evaluate(s);
  });
}

WindowProfile ComputeWindowProfile(const dem::Snapshot& begin, const dem::Snapshot& end,
                                   const CgOptions& o, const ProfileGrid& grid) {
  return WithKernel(o.kernel, ResolveWidth(end, o), [&](const auto& k) {
    using K = std::decay_t<decltype(k)>;
    return CoarseGrain<YCoordinates, K>(k, grid).EvaluateWindow(begin, end);
  });
}

double Interpolate(const Profile& p, const Eigen::ArrayXXd& field, int row, double y) {
  const auto& g = p.grid.y;
  if (g.size() < 2 || y < g(0) || y > g(g.size() - 1)) return kNaN;
  const auto it = std::upper_bound(g.data(), g.data() + g.size(), y);
  const Eigen::Index i = std::min<Eigen::Index>(std::max<Eigen::Index>(it - g.data(), 1), g.size() - 1);
  const double t = (y - g(i - 1)) / (g(i) - g(i - 1));
  return (1.0 - t) * field(row, i - 1) + t * field(row, i);
}

RotationBoundaryRatio EtaOmega(const Profile& p, double d50) {
  // docs/theory/homogenization.md#fields: eta = W_z / Omega_dot_z one grain diameter inside each plate.
  RotationBoundaryRatio r;
  const double yb = p.grid.y_bottom + d50, yt = p.grid.y_top - d50;
  r.bottom = Interpolate(p, p.micro_rotation_rate, 2, yb) / Interpolate(p, p.macro_rotation_rate, 2, yb);
  r.top = Interpolate(p, p.micro_rotation_rate, 2, yt) / Interpolate(p, p.macro_rotation_rate, 2, yt);
  return r;
}

RotationBoundaryRatio EtaOmega(const dem::Snapshot& s, const CgOptions& o) {
  const double d50 = MedianDiameter(s.particles);
  const auto [yb, yt] = PlateContactHeights(s);
  ProfileGrid g;
  g.y.resize(2);
  g.y << yb + d50, yt - d50;
  g.near_plate.setConstant(2, true);
  g.y_bottom = yb;
  g.y_top = yt;
  const Profile p = ComputeProfile(s, o, g);
  return {p.micro_rotation_rate(2, 0) / p.macro_rotation_rate(2, 0),
          p.micro_rotation_rate(2, 1) / p.macro_rotation_rate(2, 1)};
}

namespace {
// Applies op(dst, src) to every field pair of two profiles.
template <class Op>
void ZipFields(Profile& dst, const Profile& src, Op op) {
  std::vector<Eigen::ArrayXXd> values;
  src.ForEachField([&](std::string_view, std::string_view, Eigen::Ref<const Eigen::ArrayXXd> a) {
    values.emplace_back(a);
  });
  std::size_t i = 0;
  dst.ForEachField([&](std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd> a) { op(a, values[i++]); });
}
}  // namespace

Profile MeanProfile(const std::vector<Profile>& profiles) {
  if (profiles.empty()) return {};
  Profile sum = profiles.front(), count = profiles.front();
  sum.ForEachField([](std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd> a) {
    a = a.isFinite().select(a, 0.0);
  });
  count.ForEachField([](std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd> a) {
    a = a.isFinite().select(Eigen::ArrayXXd::Ones(a.rows(), a.cols()), 0.0);
  });
  for (std::size_t k = 1; k < profiles.size(); ++k) {
    if (profiles[k].size() != sum.size()) {
      throw InputError("profiles", "grid", std::to_string(profiles[k].size()),
                       "all profiles of an average must share one grid of " + std::to_string(sum.size()) + " points");
    }
    ZipFields(sum, profiles[k], [](Eigen::Ref<Eigen::ArrayXXd> a, const Eigen::ArrayXXd& b) {
      a += b.isFinite().select(b, 0.0);
    });
    ZipFields(count, profiles[k], [](Eigen::Ref<Eigen::ArrayXXd> a, const Eigen::ArrayXXd& b) {
      a += b.isFinite().select(Eigen::ArrayXXd::Ones(b.rows(), b.cols()), 0.0);
    });
  }
  ZipFields(sum, count, [](Eigen::Ref<Eigen::ArrayXXd> a, const Eigen::ArrayXXd& n) {
    a = (n > 0).select(a / n.max(1.0), kNaN);
  });
  return sum;
}

std::vector<WindowedProfile> StrainWindows(const std::vector<Profile>& profiles, const std::vector<double>& strain,
                                           double dgamma_w) {
  std::vector<WindowedProfile> out;
  if (profiles.empty() || strain.size() != profiles.size() || !(dgamma_w > 0.0)) return out;
  const double g0 = strain.front();
  std::size_t k = 0;
  for (double lo = g0; k < profiles.size(); lo += dgamma_w) {
    const double hi = lo + dgamma_w;
    std::vector<Profile> in;
    while (k < profiles.size() && strain[k] < hi) in.push_back(profiles[k++]);
    if (in.empty()) continue;
    WindowedProfile w;
    w.strain_begin = lo;
    w.strain_end = hi;
    w.strain_centre = 0.5 * (lo + hi);
    w.count = static_cast<int>(in.size());
    w.mean = MeanProfile(in);
    out.push_back(std::move(w));
  }
  return out;
}

ProfileStatistics BlockAverage(const std::vector<Profile>& profiles, int block_length) {
  ProfileStatistics st;
  const int bl = std::max(block_length, 1);
  std::vector<Profile> block_means;
  for (std::size_t b = 0; b + static_cast<std::size_t>(bl) <= profiles.size(); b += static_cast<std::size_t>(bl)) {
    block_means.push_back(MeanProfile(std::vector<Profile>(profiles.begin() + static_cast<std::ptrdiff_t>(b),
                                                           profiles.begin() + static_cast<std::ptrdiff_t>(b + bl))));
  }
  st.blocks = static_cast<int>(block_means.size());
  if (block_means.empty()) return st;
  st.mean = MeanProfile(block_means);
  // SE = sqrt(sum (x_b - mean)^2 / (nb (nb - 1))), per point and component.
  Profile var = st.mean;
  var.ForEachField([](std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd> a) { a.setZero(); });
  for (const Profile& b : block_means) {
    Profile dev = b;
    ZipFields(dev, st.mean, [](Eigen::Ref<Eigen::ArrayXXd> a, const Eigen::ArrayXXd& m) { a = (a - m).square(); });
    ZipFields(var, dev, [](Eigen::Ref<Eigen::ArrayXXd> a, const Eigen::ArrayXXd& d) { a += d; });
  }
  const double nb = static_cast<double>(st.blocks);
  var.ForEachField([nb](std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd> a) {
    a = nb > 1 ? (a / (nb * (nb - 1))).sqrt().eval() : Eigen::ArrayXXd::Constant(a.rows(), a.cols(), kNaN);
  });
  st.standard_error = var;
  return st;
}

WidthStudy StudyWidths(const std::vector<dem::Snapshot>& snapshots, KernelKind kernel,
                       const std::vector<double>& widths_over_d50, double tolerance) {
  WidthStudy st;
  if (snapshots.empty()) return st;
  const double d50 = MedianDiameter(snapshots.front().particles);
  for (double f : widths_over_d50) {
    WidthStudyRow row;
    CgOptions o{kernel, f * d50, 0.0};
    row.width = o.width;
    for (const auto& s : snapshots) {
      const Profile p = ComputeProfile(s, o, GridFor(s, o));
      const double lo = p.BulkLow(), hi = p.BulkHigh();
      for (Eigen::Index g = 0; g < p.size(); ++g) {
        if (p.grid.y(g) <= lo || p.grid.y(g) >= hi) continue;
        row.tau -= p.sigma(Tij(0, 1), g);
        row.sigma_n -= p.sigma(Tij(1, 1), g);
        row.pressure -= (p.sigma(Tij(0, 0), g) + p.sigma(Tij(1, 1), g) + p.sigma(Tij(2, 2), g)) / 3.0;
        row.solid_fraction += p.nu(g);
        ++row.bulk_points;
      }
    }
    if (row.bulk_points > 0) {
      const double n = row.bulk_points;
      row.tau /= n;
      row.sigma_n /= n;
      row.pressure /= n;
      row.solid_fraction /= n;
    }
    st.rows.push_back(row);
  }
  // Reference: the width closest to the default 0.5 d50.
  std::size_t ref = 0;
  for (std::size_t i = 0; i < st.rows.size(); ++i) {
    if (std::abs(st.rows[i].width - 0.5 * d50) < std::abs(st.rows[ref].width - 0.5 * d50)) ref = i;
  }
  const WidthStudyRow& r0 = st.rows[ref];
  auto rel = [](double a, double b) { return std::abs(b) > 0.0 ? std::abs(a - b) / std::abs(b) : 0.0; };
  for (const auto& r : st.rows) {
    if (r.bulk_points == 0) continue;
    st.max_deviation = std::max({st.max_deviation, rel(r.tau, r0.tau), rel(r.sigma_n, r0.sigma_n),
                                 rel(r.pressure, r0.pressure), rel(r.solid_fraction, r0.solid_fraction)});
  }
  st.plateau = st.max_deviation <= tolerance;
  return st;
}

void WriteProfileCsv(const std::string& path, const Profile& p, const Profile* se) {
  static const char* kAxis[3] = {"x", "y", "z"};
  std::vector<std::string> names, units;
  std::vector<Eigen::ArrayXXd> keep;  // copies keep the column data alive
  auto add = [&](const Profile& q, const std::string& suffix) {
    q.ForEachField([&](std::string_view name, std::string_view unit, Eigen::Ref<const Eigen::ArrayXXd> ref) {
      // Scalar fields are column vectors (n x 1): store every field as components x points.
      const Eigen::ArrayXXd a = ref.cols() == q.size() ? Eigen::ArrayXXd(ref) : Eigen::ArrayXXd(ref.transpose());
      for (Eigen::Index r = 0; r < a.rows(); ++r) {
        std::string n(name);
        if (a.rows() == 3) n += std::string("_") + kAxis[r];
        if (a.rows() == 9) n += std::string("_") + kAxis[r / 3] + kAxis[r % 3];
        names.push_back(n + suffix);
        units.emplace_back(unit);
      }
      keep.emplace_back(a);
    });
  };
  add(p, "");
  if (se) {
    if (se->size() != p.size()) {
      throw InputError(path, "standard_error", std::to_string(se->size()), "a profile on the same grid");
    }
    add(*se, "_se");
  }
  // Gather row pointers: field f, component r -> keep[f].row(r).
  std::vector<std::pair<std::size_t, Eigen::Index>> index;
  for (std::size_t f = 0; f < keep.size(); ++f) {
    for (Eigen::Index r = 0; r < keep[f].rows(); ++r) index.emplace_back(f, r);
  }
  // Interleave value and SE columns when both are present.
  std::vector<std::size_t> order(index.size());
  const std::size_t nv = se ? index.size() / 2 : index.size();
  for (std::size_t i = 0; i < nv; ++i) {
    if (se) {
      order[2 * i] = i;
      order[2 * i + 1] = nv + i;
    } else {
      order[i] = i;
    }
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path, "", "", "a writable path");
    out << "y,near_plate";
    for (std::size_t i : order) out << ',' << names[i];
    out << "\nm,1";
    for (std::size_t i : order) out << ',' << units[i];
    out << '\n';
    out.precision(12);
    for (Eigen::Index g = 0; g < p.size(); ++g) {
      out << p.grid.y(g) << ',' << (p.grid.near_plate(g) ? 1 : 0);
      for (std::size_t i : order) {
        const auto [f, r] = index[i];
        out << ',' << keep[f](r, g);
      }
      out << '\n';
    }
    if (!out) throw InputError(path, "", "", "a writable path (write failed)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError(path, "", "", "rename from " + tmp + " failed");
}

SteadyProfileCheck CheckSteadyProfile(const ProfileStatistics& stats) {
  SteadyProfileCheck c;
  const Profile& m = stats.mean;
  const Profile& se = stats.standard_error;
  const double lo = m.BulkLow(), hi = m.BulkHigh();
  double sxy = 0.0, syy = 0.0;
  for (Eigen::Index g = 0; g < m.size(); ++g) {
    if (m.grid.y(g) <= lo || m.grid.y(g) >= hi) continue;  // strictly inside: no plate kernel reaches
    sxy += m.sigma(Tij(0, 1), g);
    syy += m.sigma(Tij(1, 1), g);
    ++c.bulk_points;
  }
  if (c.bulk_points == 0) return c;
  sxy /= c.bulk_points;
  syy /= c.bulk_points;
  c.tau = -sxy;
  c.sigma_n = -syy;
  const double h = m.grid.y_top - m.grid.y_bottom;
  double rms = 0.0;
  for (Eigen::Index g = 0; g < m.size(); ++g) {
    if (m.grid.y(g) <= lo || m.grid.y(g) >= hi) continue;
    c.shear_max_deviation = std::max(c.shear_max_deviation, std::abs(m.sigma(Tij(0, 1), g) - sxy) / se.sigma(Tij(0, 1), g));
    c.normal_max_deviation = std::max(c.normal_max_deviation, std::abs(m.sigma(Tij(1, 1), g) - syy) / se.sigma(Tij(1, 1), g));
    // d_y sigma_xy + t_x (t_x vanishes in the bulk; it is included so that a point at the edge of a
    // plate kernel does not count the plate force as a gradient).
    c.shear_gradient = std::max(c.shear_gradient, std::abs(m.momentum_balance(0, g)) * h / std::abs(c.tau));
    const double res = std::abs(m.moment_balance(2, g)) / std::abs(c.tau);
    c.moment_residual = std::max(c.moment_residual, res);
    rms += res * res;
  }
  c.moment_residual_rms = std::sqrt(rms / c.bulk_points);
  // "Constant within 2 SE" is tested on the largest of many deviations: with n independent points a
  // stationary profile exceeds 2 SE somewhere with probability 1 - 0.954^n (40 % for n = 11). The
  // smoothed noise decorrelates over about 2w, so n = (bulk length) / (2w) and the limit is the
  // Bonferroni-corrected two-sided 95 % point: P(|z| > limit) = 0.05 / n (2.0 for n = 1, 2.84 for n = 11).
  c.independent_points = std::max(1, static_cast<int>(std::floor((hi - lo) / (2.0 * m.width))));
  const double tail = 0.05 / c.independent_points;
  double a = 0.0, b = 10.0;
  for (int it = 0; it < 100; ++it) {
    const double z = 0.5 * (a + b);
    (std::erfc(z / std::sqrt(2.0)) > tail ? a : b) = z;
  }
  c.deviation_limit = std::max(2.0, 0.5 * (a + b));
  c.constant_stress = c.shear_max_deviation <= c.deviation_limit && c.normal_max_deviation <= c.deviation_limit;
  c.moment_balance = c.moment_residual_rms < 1e-2;
  return c;
}

std::string SteadyProfileCheck::Summary() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "steady profile: tau = %.6g Pa, sigma_n = %.6g Pa over %d bulk points\n"
                "  C2 constant stress: max |sigma_xy - mean| = %.2f SE, max |sigma_yy - mean| = %.2f SE (limit %.2f for %d "
                "independent points) -> %s\n"
                "  C2 max |d sigma_xy/dy| H / tau = %.3g\n"
                "  C3 moment balance residual / tau: rms %.2e, max %.2e -> %s\n",
                tau, sigma_n, bulk_points, shear_max_deviation, normal_max_deviation, deviation_limit,
                independent_points, constant_stress ? "ok" : "FAILED", shear_gradient, moment_residual_rms, moment_residual,
                moment_balance ? "ok" : "FAILED");
  return buf;
}

}  // namespace gouge::homogenize
