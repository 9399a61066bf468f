#include "study/aggregate.h"

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dem/scene.h"
#include "common/input_error.h"
#include "common/json_input.h"
#include "dem/writers/timeseries_reader.h"

namespace gouge::study {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json ReadJsonFile(const fs::path& path) {
  return ParseJsonFile(path.string(), "a file written by gouge homogenize (is the run homogenized?)");
}

double Num(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) return kNaN;
  return j.at(key).get<double>();
}

std::string Cell(double x) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Axis labels of every set, in first-seen order.
std::vector<std::string> AllLabels(const Study& study) {
  std::vector<std::string> labels;
  std::set<std::string> seen;
  for (const auto& s : study.sets) {
    for (const auto& a : s.axes) {
      if (seen.insert(a.label).second) labels.push_back(a.label);
    }
  }
  return labels;
}

std::string PointName(const Study& study, std::size_t set, const std::vector<std::size_t>& point, const std::string& label) {
  const ParameterSet& s = study.sets[set];
  for (std::size_t a = 0; a < s.axes.size(); ++a) {
    if (s.axes[a].label == label) return s.axes[a].points[point[a]].name;
  }
  return "";
}

// A table of columns for CSV and HDF5: strings or numbers.
struct Column {
  std::string name;
  bool text = false;
  std::vector<std::string> s;
  std::vector<double> x;
};

void WriteH5Group(hid_t file, const char* group, const std::vector<Column>& cols) {
  const hid_t g = H5Gcreate2(file, group, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const Column& c : cols) {
    const hsize_t n = c.text ? c.s.size() : c.x.size();
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    if (c.text) {
      const hid_t type = H5Tcopy(H5T_C_S1);
      H5Tset_size(type, H5T_VARIABLE);
      const hid_t d = H5Dcreate2(g, c.name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      std::vector<const char*> ptrs;
      for (const auto& s : c.s) ptrs.push_back(s.c_str());
      if (n > 0) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data());
      H5Dclose(d);
      H5Tclose(type);
    } else {
      const hid_t d = H5Dcreate2(g, c.name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (n > 0) H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.x.data());
      H5Dclose(d);
    }
    H5Sclose(space);
  }
  H5Gclose(g);
}

}  // namespace

const std::vector<std::string>& QuantityNames() {
  static const std::vector<std::string> names = {
      "mu_ss",          "omega_z_mean",       "omega_z_abs_mean",   "omega_abs_mean",  "omega_rms", "height",
      "t_b",            "t_b_over_d50",       "f_sliding",          "f_rolling_plastic", "f_rolling_viscous",
      "f_normal_viscous", "f_tangential_viscous"};
  return names;
}

EnsembleValue Ensemble(const std::vector<double>& values, double single_se) {
  EnsembleValue e;
  double sum = 0.0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    sum += v;
    ++e.n;
  }
  if (e.n == 0) return {kNaN, kNaN, 0};
  e.mean = sum / e.n;
  if (e.n == 1) {
    e.se = single_se;
    return e;
  }
  double ss = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - e.mean) * (v - e.mean);
  }
  e.se = std::sqrt(ss / (e.n - 1)) / std::sqrt(static_cast<double>(e.n));
  return e;
}

std::vector<StageRecord> ReadRunRecords(const std::string& run_dir, std::size_t run_index) {
  const fs::path dir(run_dir);
  const dem::Scene scene = dem::ParseSceneFile((dir / "scene.toml").string());
  const dem::TimeseriesTable ts = dem::ReadTimeseries((dir / "timeseries.csv").string());
  const nlohmann::json checks = ReadJsonFile(dir / "homogenize_checks.json");
  if (!checks.contains("stages") || !checks.at("stages").is_array()) {
    throw InputError((dir / "homogenize_checks.json").string(), "stages", "", "an array of stage checks");
  }
  std::vector<StageRecord> out;
  for (const auto& c : checks.at("stages")) {
    StageRecord r;
    r.run = run_index;
    r.stage = c.value("stage", -1);
    if (r.stage < 0 || r.stage >= static_cast<int>(scene.stages.size())) {
      throw InputError((dir / "homogenize_checks.json").string(), "stage", std::to_string(r.stage), "a stage of the run's scene");
    }
    const dem::StageSpec& spec = scene.stages[static_cast<std::size_t>(r.stage)];
    r.velocity = spec.velocity;
    r.normal_stress = spec.normal_stress;
    for (const auto& n : QuantityNames()) r.q[n] = kNaN;
    const nlohmann::json steady = c.value("steady", nlohmann::json::object());
    r.steady = steady.value("found", false);
    const nlohmann::json mu = c.value("mu_ss", nlohmann::json::object());
    r.q["mu_ss"] = Num(mu, "value");
    r.mu_ss_se = Num(mu, "standard_error");
    const nlohmann::json band = c.value("band", nlohmann::json::object());
    r.q["t_b"] = Num(band, "t_b");
    const nlohmann::json params = ReadJsonFile(dir / ("params_stage_" + std::to_string(r.stage) + ".json"));
    const double d50 = params.contains("parameters") && params["parameters"].contains("d50")
                           ? Num(params["parameters"]["d50"], "value")
                           : scene.d50();
    r.q["t_b_over_d50"] = r.q["t_b"] / d50;
    const nlohmann::json f = c.value("dissipation_fractions", nlohmann::json::object());
    r.q["f_sliding"] = Num(f, "sliding");
    r.q["f_rolling_plastic"] = Num(f, "rolling_plastic");
    r.q["f_rolling_viscous"] = Num(f, "rolling_viscous");
    r.q["f_normal_viscous"] = Num(f, "normal_viscous");
    r.q["f_tangential_viscous"] = Num(f, "tangential_viscous");
    // Time-series means over the window of mu_ss (the stage's second half if homogenize gave none).
    // homogenize's window (also when its trend test failed: mu_ss is computed over it); none if empty
    double begin = Num(steady, "strain_begin"), end = Num(steady, "strain_end");
    if (!(end > begin)) begin = end = kNaN;
    const auto& stage = ts.Column("stage");
    const auto& strain = ts.Column("strain");
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < ts.rows(); ++i) {
      if (std::lround(stage[i]) != r.stage) continue;
      if (std::isfinite(begin) && strain[i] < begin - 1e-12) continue;
      if (std::isfinite(end) && strain[i] > end + 1e-12) continue;
      rows.push_back(i);
    }
    if (!std::isfinite(begin) && rows.size() > 1) rows.erase(rows.begin(), rows.begin() + static_cast<long>(rows.size() / 2));
    for (const char* col : {"omega_z_mean", "omega_z_abs_mean", "omega_abs_mean", "omega_rms", "height"}) {
      if (rows.empty()) continue;
      double s = 0.0;
      for (std::size_t i : rows) s += ts.Column(col)[i];
      r.q[col] = s / static_cast<double>(rows.size());
    }
    out.push_back(r);
  }
  return out;
}

std::vector<EnsembleRecord> MakeEnsembles(const StudyPlan& plan, const std::vector<StageRecord>& records) {
  std::vector<EnsembleRecord> out;
  std::map<std::tuple<std::size_t, std::vector<std::size_t>, int>, std::vector<const StageRecord*>> groups;
  std::vector<std::tuple<std::size_t, std::vector<std::size_t>, int>> order;
  for (const StageRecord& r : records) {
    const StudyRun& run = plan.runs[r.run];
    auto key = std::make_tuple(run.set, run.point, r.stage);
    if (groups.count(key) == 0) order.push_back(key);
    groups[key].push_back(&r);
  }
  for (const auto& key : order) {
    const auto& members = groups.at(key);
    EnsembleRecord e;
    e.set = std::get<0>(key);
    e.point = std::get<1>(key);
    e.stage = std::get<2>(key);
    e.velocity = members.front()->velocity;
    e.normal_stress = members.front()->normal_stress;
    for (const StageRecord* m : members) {
      e.runs.push_back(m->run);
      e.steady_seeds += m->steady ? 1 : 0;
    }
    for (const auto& n : QuantityNames()) {
      std::vector<double> v;
      double single_se = kNaN;
      for (const StageRecord* m : members) {
        v.push_back(m->q.at(n));
        if (std::isfinite(m->q.at(n)) && n == "mu_ss") single_se = m->mu_ss_se;
      }
      e.q[n] = Ensemble(v, single_se);
    }
    out.push_back(e);
  }
  return out;
}

void WriteResults(const Study& study, const StudyPlan& plan, const std::vector<StageRecord>& records,
                  const std::vector<EnsembleRecord>& ensembles, const std::string& out_dir) {
  const std::vector<std::string> labels = AllLabels(study);
  auto text = [](const std::string& n) { Column c; c.name = n; c.text = true; return c; };
  auto num = [](const std::string& n) { Column c; c.name = n; return c; };

  // runs
  std::vector<Column> rc = {text("set"), text("run"), text("dir")};
  for (const auto& l : labels) rc.push_back(text(l));
  for (const auto& l : labels) rc.push_back(num(l + "_value"));
  for (const char* n : {"seed", "stage", "velocity_um_per_s", "normal_stress_mpa", "steady"}) rc.push_back(num(n));
  for (const auto& n : QuantityNames()) {
    rc.push_back(num(n));
    if (n == "mu_ss") rc.push_back(num("mu_ss_se"));
  }
  auto point_value = [&](std::size_t set, const std::vector<std::size_t>& point, const std::string& label) {
    const ParameterSet& s = study.sets[set];
    for (std::size_t a = 0; a < s.axes.size(); ++a) {
      if (s.axes[a].label == label) {
        const AxisPoint& p = s.axes[a].points[point[a]];
        return p.numeric ? p.value : kNaN;
      }
    }
    return kNaN;
  };
  for (const StageRecord& r : records) {
    const StudyRun& run = plan.runs[r.run];
    const RunJob& job = plan.jobs[run.job];
    std::size_t c = 0;
    rc[c++].s.push_back(study.sets[run.set].name);
    rc[c++].s.push_back(job.id);
    rc[c++].s.push_back(fs::relative(job.dir, out_dir).string());
    for (const auto& l : labels) rc[c++].s.push_back(PointName(study, run.set, run.point, l));
    for (const auto& l : labels) rc[c++].x.push_back(point_value(run.set, run.point, l));
    rc[c++].x.push_back(static_cast<double>(run.seed));
    rc[c++].x.push_back(r.stage);
    rc[c++].x.push_back(r.velocity * 1e6);
    rc[c++].x.push_back(r.normal_stress * 1e-6);
    rc[c++].x.push_back(r.steady ? 1.0 : 0.0);
    for (const auto& n : QuantityNames()) {
      rc[c++].x.push_back(r.q.at(n));
      if (n == "mu_ss") rc[c++].x.push_back(r.mu_ss_se);
    }
  }
  // ensembles
  std::vector<Column> ec = {text("set"), text("runs")};
  for (const auto& l : labels) ec.push_back(text(l));
  for (const auto& l : labels) ec.push_back(num(l + "_value"));
  for (const char* n : {"n_seeds", "stage", "velocity_um_per_s", "normal_stress_mpa"}) ec.push_back(num(n));
  for (const auto& n : QuantityNames()) {
    ec.push_back(num(n));
    ec.push_back(num(n + "_se"));
  }
  for (const EnsembleRecord& e : ensembles) {
    std::size_t c = 0;
    ec[c++].s.push_back(study.sets[e.set].name);
    std::string runs;
    for (std::size_t r : e.runs) runs += (runs.empty() ? "" : ";") + plan.jobs[plan.runs[r].job].id;
    ec[c++].s.push_back(runs);
    for (const auto& l : labels) ec[c++].s.push_back(PointName(study, e.set, e.point, l));
    for (const auto& l : labels) ec[c++].x.push_back(point_value(e.set, e.point, l));
    ec[c++].x.push_back(e.q.at("mu_ss").n);
    ec[c++].x.push_back(e.stage);
    ec[c++].x.push_back(e.velocity * 1e6);
    ec[c++].x.push_back(e.normal_stress * 1e-6);
    for (const auto& n : QuantityNames()) {
      ec[c++].x.push_back(e.q.at(n).mean);
      ec[c++].x.push_back(e.q.at(n).se);
    }
  }

  // results.csv: the union of both tables' columns, one row per record, kind first.
  std::vector<std::string> header = {"kind"};
  std::set<std::string> seen = {"kind"};
  for (const auto* t : {&rc, &ec}) {
    for (const Column& c : *t) {
      if (seen.insert(c.name).second) header.push_back(c.name);
    }
  }
  std::ostringstream csv;
  for (std::size_t i = 0; i < header.size(); ++i) csv << (i ? "," : "") << header[i];
  csv << "\n";
  auto rows = [&](const std::vector<Column>& t, const char* kind) {
    const std::size_t n = t.front().s.size();
    for (std::size_t row = 0; row < n; ++row) {
      csv << kind;
      for (std::size_t h = 1; h < header.size(); ++h) {
        csv << ",";
        for (const Column& c : t) {
          if (c.name != header[h]) continue;
          csv << (c.text ? CsvText(c.s[row]) : Cell(c.x[row]));
        }
      }
      csv << "\n";
    }
  };
  rows(rc, "run");
  rows(ec, "ensemble");
  const fs::path csv_path = fs::path(out_dir) / "results.csv";
  {
    std::ofstream out(csv_path.string() + ".tmp");
    out << csv.str();
    if (!out) throw InputError(csv_path.string(), "", "", "a writable path");
  }
  fs::rename(csv_path.string() + ".tmp", csv_path);

  const fs::path h5_path = fs::path(out_dir) / "results.h5";
  const std::string tmp = h5_path.string() + ".tmp";
  const hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw InputError(h5_path.string(), "", "", "a writable path");
  WriteH5Group(file, "/runs", rc);
  WriteH5Group(file, "/ensemble", ec);
  H5Fclose(file);
  fs::rename(tmp, h5_path);
}

std::string SummaryTable(const Study& study, const std::vector<EnsembleRecord>& ensembles) {
  std::ostringstream o;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-34s %5s %9s %6s  %-17s %10s %10s %8s\n", "set / point", "stage", "V um/s",
                "P MPa", "mu_ss +- SE", "<|w_z|> r/s", "w_rms r/s", "t_b/d50");
  o << buf;
  for (const EnsembleRecord& e : ensembles) {
    const ParameterSet& s = study.sets[e.set];
    std::string name = study.sets.size() > 1 ? s.name + ":" : "";
    for (std::size_t a = 0; a < s.axes.size(); ++a) {
      name += (a ? " " : "") + s.axes[a].label + "=" + s.axes[a].points[e.point[a]].name;
    }
    if (name.empty()) name = s.name;
    if (name.size() > 34) name = name.substr(0, 33) + "~";
    char mu[64];
    if (e.steady_seeds == static_cast<int>(e.runs.size())) {
      std::snprintf(mu, sizeof mu, "%.4f +- %.4f", e.q.at("mu_ss").mean, e.q.at("mu_ss").se);
    } else {  // a stage that reached no steady state has no steady value to quote an error on
      std::snprintf(mu, sizeof mu, "%.4f not steady %d/%zu", e.q.at("mu_ss").mean,
                    static_cast<int>(e.runs.size()) - e.steady_seeds, e.runs.size());
    }
    std::snprintf(buf, sizeof buf, "%-34s %5d %9.1f %6.1f  %-17s %10.3g %10.3g %8.2f  (%d seeds)\n", name.c_str(),
                  e.stage, e.velocity * 1e6, e.normal_stress * 1e-6, mu, e.q.at("omega_z_abs_mean").mean,
                  e.q.at("omega_rms").mean, e.q.at("t_b_over_d50").mean, e.q.at("mu_ss").n);
    o << buf;
  }
  return o.str();
}

}  // namespace gouge::study
