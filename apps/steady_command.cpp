// `gouge steady FILE.csv`: the steady value of one column of any CSV table against its strain column,
// by the same definition the run summary, homogenize, study and bench accuracy quote
// (common/steady_value.h). It is how a series from another code (a LIGGGHTS log turned into a table,
// bench/validate/) gets exactly the window and the error gouge's own runs get.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "common/input_error.h"
#include "common/steady_value.h"
#include "dem/writers/timeseries_reader.h"

namespace gouge::apps {

namespace {

// The column, checked finite, as a copy.
std::vector<double> FiniteColumn(const dem::TimeseriesTable& t, const std::string& name) {
  const std::vector<double>& c = t.Column(name);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i])) {
      throw InputError(t.source(), name, "row " + std::to_string(i + 1) + " is not finite", "finite numbers");
    }
  }
  return c;
}

// The median spacing of an increasing series: the resampling step when none is given.
double MedianSpacing(const std::vector<double>& x) {
  std::vector<double> d;
  for (std::size_t i = 1; i < x.size(); ++i) d.push_back(x[i] - x[i - 1]);
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

nlohmann::json ToJson(const SteadyValue& v) {
  auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"steady", v.steady},
          {"mean", number(v.mean)},
          {"standard_error", number(v.standard_error)},
          {"spread", number(v.spread)},
          {"start_strain", number(v.start_strain)},
          {"end_strain", number(v.end_strain)},
          {"correlation_strain", number(v.correlation_strain)},
          {"correlation_lengths", number(v.correlation_lengths)},
          {"transient_strain", number(v.transient_strain)},
          {"needed_strain", number(v.needed_strain)},
          {"reason", v.reason},
          {"text", v.Text()}};
}

}  // namespace

void AddSteadyCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "steady", "steady value and 1-sigma error of a CSV column against its strain, gouge's definition for any series");
  static std::string file, value = "mu", strain = "strain";
  static std::vector<std::string> also;
  static std::string flagged_column;
  static double dgamma = 0.0;
  static bool json = false;
  cmd->add_option("file", file, "CSV table with one header line of column names (e.g. timeseries.csv)")->required();
  cmd->add_option("--value", value, "column to measure (default mu)");
  cmd->add_option("--strain", strain, "column of the shear strain, increasing (default strain)");
  cmd->add_option("--also", also, "column that must be steady over the same window (repeatable), e.g. height");
  cmd->add_option("--flagged", flagged_column,
                  "column whose nonzero rows are flagged (e.g. watchdog): a window holding one is not steady");
  cmd->add_option("--dgamma", dgamma, "resampling step in strain (default: the median spacing of the rows)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", json, "print the result as one JSON object");
  cmd->callback([] {
    const dem::TimeseriesTable t = dem::ReadTimeseries(file);
    if (t.rows() < 20) {
      throw InputError(file, "rows", std::to_string(t.rows()), "at least 20 rows for a steady window");
    }
    const std::vector<double> g = FiniteColumn(t, strain);
    for (std::size_t i = 1; i < g.size(); ++i) {
      if (!(g[i] > g[i - 1])) {
        throw InputError(file, strain, "row " + std::to_string(i + 1) + " does not increase", "a strictly increasing strain");
      }
    }
    const double step = dgamma > 0.0 ? dgamma : MedianSpacing(g);
    if (!(step < g.back() - g.front())) {
      throw InputError("command line", "--dgamma", std::to_string(step), "a step below the strain span of the rows");
    }
    std::vector<double> grid;
    const std::vector<double> x = ResampleSeries(g, FiniteColumn(t, value), step, &grid);
    std::vector<std::vector<double>> others;
    for (const std::string& a : also) others.push_back(ResampleSeries(g, FiniteColumn(t, a), step));
    std::vector<double> flagged;
    if (!flagged_column.empty()) {
      const std::vector<double> f = FiniteColumn(t, flagged_column);
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] != 0.0) flagged.push_back(g[i]);
      }
    }
    const SteadyValue v = RefuseFlaggedWindow(EstimateSteadyValue(grid, x, others), flagged);
    if (json) {
      std::printf("%s\n", ToJson(v).dump().c_str());
    } else {
      std::printf("%s %s: %s\n", file.c_str(), value.c_str(), v.Text().c_str());
    }
  });
}

}  // namespace gouge::apps
