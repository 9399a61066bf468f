#include "dem/writers/run_h5.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "common/h5_string_attribute.h"
#include "common/input_error.h"
#include "common/key_schema.h"
#include "dem/run_identity.h"

namespace gouge::dem {

namespace {

namespace fs = std::filesystem;

void Check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("HDF5: ") + what + " failed");
}
hid_t CheckId(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("HDF5: ") + what + " failed");
  return id;
}

void StringAttribute(hid_t obj, const char* name, const std::string& value) {
  if (!WriteStringAttribute(obj, name, value)) throw std::runtime_error(std::string("HDF5: ") + name + " failed");
}

template <class T>
void ScalarAttribute(hid_t obj, const char* name, hid_t type, T value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = CheckId(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  Check(H5Awrite(attr, type, &value), name);
  H5Aclose(attr);
  H5Sclose(space);
}

// Elements of a dataspace (closed here), 0 for a null or unreadable one.
hsize_t Elements(hid_t space) {
  const hssize_t n = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
  if (space >= 0) H5Sclose(space);
  return n > 0 ? static_cast<hsize_t>(n) : 0;
}

// One value: an attribute of another shape (an array, written by hand) would be read past `value`.
template <class T>
T ReadScalarAttribute(hid_t obj, const char* name, hid_t type) {
  T value{};
  const hid_t attr = CheckId(H5Aopen(obj, name, H5P_DEFAULT), name);
  if (Elements(H5Aget_space(attr)) != 1) {
    H5Aclose(attr);
    throw std::runtime_error(std::string("HDF5: attribute ") + name + " is not a single value");
  }
  const herr_t status = H5Aread(attr, type, &value);
  H5Aclose(attr);
  Check(status, name);
  return value;
}

// false if the attribute is not there (a file of an older gouge)
template <class T>
bool ReadOptionalAttribute(hid_t obj, const char* name, hid_t type, T& value) {
  if (H5Aexists(obj, name) <= 0) return false;
  value = ReadScalarAttribute<T>(obj, name, type);
  return true;
}

// rows x cols dataset from contiguous row-major data (an Eigen 3xN matrix is N x 3 row-major)
void WriteArray(hid_t group, const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols,
                const char* unit) {
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  hid_t plist = H5P_DEFAULT;
  if (rows > 0) {
    plist = H5Pcreate(H5P_DATASET_CREATE);
    const hsize_t chunk[2] = {std::min<hsize_t>(rows, 65536), cols};
    H5Pset_chunk(plist, cols > 1 ? 2 : 1, chunk);
    H5Pset_deflate(plist, 1);
    H5Pset_fletcher32(plist);  // a checksum per chunk, checked by every read: a damaged file fails to read
  }
  const hid_t ds = CheckId(H5Dcreate2(group, name, type, space, H5P_DEFAULT, plist, H5P_DEFAULT), name);
  if (rows > 0) Check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
  if (unit != nullptr) StringAttribute(ds, "unit", unit);
  H5Dclose(ds);
  if (plist != H5P_DEFAULT) H5Pclose(plist);
  H5Sclose(space);
}

void WriteMatrix(hid_t g, const char* name, const Eigen::Matrix3Xd& m, const char* unit) {
  WriteArray(g, name, H5T_NATIVE_DOUBLE, m.data(), static_cast<hsize_t>(m.cols()), 3, unit);
}
template <class T>
void WriteVector(hid_t g, const char* name, hid_t type, const std::vector<T>& v, const char* unit) {
  WriteArray(g, name, type, v.data(), v.size(), 1, unit);
}

// Rows of a dataset of `cols` columns: (rows) for cols == 1, (rows, cols) otherwise, as WriteArray
// writes them. A dataset of another shape (replaced by hand) is refused: its elements would not fit the
// buffer the reader gives HDF5.
hsize_t Rows(hid_t ds, hsize_t cols, const char* name) {
  const hid_t space = H5Dget_space(ds);
  const int rank = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
  hsize_t dims[2] = {0, 0};
  const bool shaped = rank == (cols > 1 ? 2 : 1) && H5Sget_simple_extent_dims(space, dims, nullptr) == rank &&
                      (cols == 1 || dims[1] == cols);
  if (space >= 0) H5Sclose(space);
  if (!shaped) {
    H5Dclose(ds);
    throw std::runtime_error(std::string("HDF5: ") + name + " is not of shape (n" + (cols > 1 ? ", 3)" : ")"));
  }
  return dims[0];
}

void ReadMatrix(hid_t g, const char* name, Eigen::Matrix3Xd& m) {
  const hid_t ds = CheckId(H5Dopen2(g, name, H5P_DEFAULT), name);
  m.resize(3, static_cast<Eigen::Index>(Rows(ds, 3, name)));
  const herr_t status = m.cols() > 0 ? H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()) : 0;
  H5Dclose(ds);
  Check(status, name);
}
template <class T>
void ReadVector(hid_t g, const char* name, hid_t type, std::vector<T>& v) {
  const hid_t ds = CheckId(H5Dopen2(g, name, H5P_DEFAULT), name);
  v.resize(Rows(ds, 1, name));
  const herr_t status = v.empty() ? 0 : H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(ds);
  Check(status, name);
}

void WriteVector3(hid_t g, const char* name, const Eigen::Vector3d& v, const char* unit) {
  WriteArray(g, name, H5T_NATIVE_DOUBLE, v.data(), 3, 1, unit);
}
Eigen::Vector3d ReadVector3(hid_t g, const char* name) {
  std::vector<double> v;
  ReadVector(g, name, H5T_NATIVE_DOUBLE, v);
  if (v.size() != 3) throw std::runtime_error(std::string("HDF5: ") + name + " is not a 3-vector");
  return {v[0], v[1], v[2]};
}

std::string ReadString(hid_t obj, const char* name) {
  std::string value;
  if (!ReadStringAttribute(obj, name, value)) throw std::runtime_error(std::string("HDF5: ") + name + " failed");
  return value;
}

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string SnapshotName(int k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", k);
  return buf;
}

// What homogenize/ follows in a snapshot must fit together: one entry per grain in every per-grain
// array, one per contact in every per-contact one, contacts that name grains of the snapshot, and
// finite numbers with positive sizes and an open gap between the plates.
void CheckSnapshotContents(const Snapshot& s, const std::string& path) {
  auto fail = [&](const std::string& key, const std::string& value, const std::string& what) {
    throw InputError(path, key, value, what + ": a damaged or hand-made snapshot; run the scene again");
  };
  auto num = [](double v) { return NumberText(v, 6); };
  const auto& p = s.particles;
  const std::size_t n = p.radius.size();
  const auto grains = [&](std::size_t size, const char* name) {
    if (size != n) fail(std::string("particles/") + name, std::to_string(size) + " entries", "one per grain (" + std::to_string(n) + ")");
  };
  grains(p.id.size(), "id");
  grains(static_cast<std::size_t>(p.x.cols()), "x");
  grains(static_cast<std::size_t>(p.v.cols()), "v");
  grains(static_cast<std::size_t>(p.w.cols()), "w");
  grains(static_cast<std::size_t>(p.theta.cols()), "theta");
  grains(static_cast<std::size_t>(p.unwrapped_x.cols()), "unwrapped_x");
  grains(p.mass.size(), "mass");
  grains(p.inertia.size(), "inertia");
  const auto& c = s.contacts;
  const std::size_t m = c.p.size();
  const auto contacts = [&](std::size_t size, const char* name) {
    if (size != m) fail(std::string("contacts/") + name, std::to_string(size) + " entries", "one per contact (" + std::to_string(m) + ")");
  };
  contacts(c.q.size(), "q");
  contacts(c.partner.size(), "partner");
  contacts(static_cast<std::size_t>(c.force.cols()), "force");
  contacts(static_cast<std::size_t>(c.moment.cols()), "moment");
  contacts(static_cast<std::size_t>(c.point.cols()), "point");
  contacts(static_cast<std::size_t>(c.branch.cols()), "branch");
  contacts(c.normal_force.size(), "normal_force");
  contacts(c.sliding.size(), "sliding");
  contacts(c.rolling_at_cap.size(), "rolling_at_cap");
  for (const auto& [name, v] : {std::pair<const char*, double>{"time", s.time}, {"strain", s.strain}, {"y_bottom", s.y_bottom},
                                {"y_top", s.y_top}}) {
    if (!std::isfinite(v)) fail(name, num(v), "a finite number");
  }
  if (!(s.lx > 0.0 && std::isfinite(s.lx))) fail("lx", num(s.lx), "a finite length > 0");
  if (!(s.lz > 0.0 && std::isfinite(s.lz))) fail("lz", num(s.lz), "a finite length > 0");
  if (!(s.y_top > s.y_bottom)) fail("y_top", num(s.y_top), "above y_bottom (" + num(s.y_bottom) + ")");
  if (s.stage < 0) fail("stage", std::to_string(s.stage), "a stage index >= 0");
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [name, v] : {std::pair<const char*, double>{"radius", p.radius[i]}, {"mass", p.mass[i]}, {"inertia", p.inertia[i]}}) {
      if (!(v > 0.0 && std::isfinite(v))) fail(std::string("particles/") + name, num(v), "finite and > 0 for every grain");
    }
  }
  for (const auto& [name, mat] : {std::pair<const char*, const Eigen::Matrix3Xd*>{"x", &p.x}, {"v", &p.v}, {"w", &p.w},
                                  {"theta", &p.theta}, {"unwrapped_x", &p.unwrapped_x}, {"contacts/force", &c.force},
                                  {"contacts/moment", &c.moment}, {"contacts/point", &c.point}, {"contacts/branch", &c.branch}}) {
    if (!mat->allFinite()) fail(name, "", "finite values only");
  }
  for (const Eigen::Vector3d* v : {&s.bottom_plate_velocity, &s.top_plate_velocity, &s.bottom_plate_force, &s.top_plate_force}) {
    if (!v->allFinite()) fail("plates", "", "finite plate velocities and forces");
  }
  for (std::size_t k = 0; k < m; ++k) {
    const auto kind = static_cast<int>(c.partner[k]);
    if (kind < 0 || kind > 2) fail("contacts/partner", std::to_string(kind), "0 (a grain), 1 or 2 (a plate)");
    if (c.p[k] < 0 || static_cast<std::size_t>(c.p[k]) >= n) {
      fail("contacts/p", std::to_string(c.p[k]), "a grain of the snapshot (an index below " + std::to_string(n) + ")");
    }
    const bool grain = c.partner[k] == PartnerKind::kParticle;
    if (grain ? (c.q[k] < 0 || static_cast<std::size_t>(c.q[k]) >= n) : c.q[k] != -1) {
      fail("contacts/q", std::to_string(c.q[k]), grain ? "a grain of the snapshot" : "-1 for a plate contact");
    }
    if (!std::isfinite(c.normal_force[k])) fail("contacts/normal_force", num(c.normal_force[k]), "a finite force");
  }
}

}  // namespace

RunH5Writer::RunH5Writer(const std::string& run_dir, const std::string& scene_toml,
                         const std::string& command_line, bool append, std::uint64_t run_id)
    : dir_(run_dir), scene_toml_(scene_toml), command_line_(command_line), version_(GOUGE_VERSION_STRING),
      run_id_(run_id) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by exceptions, not printed
  fs::create_directories(fs::path(dir_) / "snapshots");
  const std::string path = (fs::path(dir_) / "run.h5").string();
  if (append && fs::exists(path)) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw InputError(path, "", "", "not a readable HDF5 file: cannot resume its time series");
    try {
      scene_toml_ = ReadString(f, "scene");
      command_line_ = ReadString(f, "command_line");
      version_ = ReadString(f, "gouge_version");
      std::uint64_t file_run = 0;
      if (ReadOptionalAttribute(f, "run_id", H5T_NATIVE_UINT64, file_run) && run_id_ != 0 && file_run != run_id_) {
        H5Fclose(f);
        throw InputError(path, "run_id", RunIdText(file_run),
                         "the run.h5 of this folder's run " + RunIdText(run_id_) +
                             ": it was copied from another run folder; put back this folder's own, or start afresh "
                             "with --force");
      }
      const hid_t g = CheckId(H5Gopen2(f, "timeseries", H5P_DEFAULT), "open /timeseries");
      for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) {
        std::vector<double> column;
        ReadVector(g, kTimeseriesColumns[k], H5T_NATIVE_DOUBLE, column);
        if (k == 0) rows_.resize(column.size());
        if (column.size() != rows_.size()) throw std::runtime_error("columns of different lengths");
        for (std::size_t i = 0; i < column.size(); ++i) rows_[i][k] = column[i];
      }
      H5Gclose(g);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      H5Fclose(f);
      throw InputError(path, "", "", std::string("incomplete run.h5: ") + e.what());
    }
    H5Fclose(f);
    scene_hash_ = HashText(scene_toml_);
    snapshot_names_ = ListSnapshots(dir_);
    return;
  }
  scene_hash_ = HashText(scene_toml_);
  Flush();
}

RunH5Writer::~RunH5Writer() {
  try {
    Flush();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gouge: warning: %s\n", e.what());
  }
}

void RunH5Writer::AppendTimeseries(const TimeseriesRow& row) {
  rows_.push_back(RowValues(row));
  if (NowSeconds() - last_flush_ >= kFlushSeconds) Flush();
}

void RunH5Writer::TruncateAfterStep(std::int64_t step) {
  std::erase_if(rows_, [step](const auto& r) { return r[0] > static_cast<double>(step); });
  std::vector<std::string> kept;
  for (const std::string& name : snapshot_names_) {
    const fs::path file = fs::path(dir_) / "snapshots" / (name + ".h5");
    std::int64_t snapshot_step = 0;
    std::uint64_t snapshot_run = 0;
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    bool readable = f >= 0;
    if (readable) {
      try {
        snapshot_step = ReadScalarAttribute<std::int64_t>(f, "step", H5T_NATIVE_INT64);
        (void)ReadOptionalAttribute(f, "run_id", H5T_NATIVE_UINT64, snapshot_run);
      } catch (const std::exception&) {
        readable = false;
      }
      H5Fclose(f);
    }
    if (readable && snapshot_run != 0 && run_id_ != 0 && snapshot_run != run_id_) {
      throw InputError(file.string(), "run_id", RunIdText(snapshot_run),
                       "a snapshot of this folder's run " + RunIdText(run_id_) +
                           ": it was copied in from another run folder; remove it (and the snapshots after it) "
                           "to resume, or start afresh with --force");
    }
    if (readable && snapshot_step <= step) kept.push_back(name);
    else fs::remove(file);
  }
  // snapshots are numbered in order: a gap would mean a lost file, so keep only the leading run
  for (std::size_t k = 0; k < kept.size(); ++k) {
    if (kept[k] != SnapshotName(static_cast<int>(k))) {
      for (std::size_t j = k; j < kept.size(); ++j) fs::remove(fs::path(dir_) / "snapshots" / (kept[j] + ".h5"));
      kept.resize(k);
      break;
    }
  }
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "snapshots", ec)) {
    if (e.path().extension() == ".tmp") fs::remove(e.path(), ec);
  }
  snapshot_names_ = std::move(kept);
  Flush();
}

void RunH5Writer::Flush() {
  const fs::path final_path = fs::path(dir_) / "run.h5";
  const std::string tmp = final_path.string() + ".tmp";
  const hid_t file = CheckId(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create run.h5");
  StringAttribute(file, "scene", scene_toml_);
  StringAttribute(file, "gouge_version", version_);
  StringAttribute(file, "command_line", command_line_);
  if (run_id_ != 0) ScalarAttribute(file, "run_id", H5T_NATIVE_UINT64, run_id_);
  ScalarAttribute(file, "scene_hash", H5T_NATIVE_UINT64, scene_hash_);
  const hid_t g = CheckId(H5Gcreate2(file, "timeseries", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/timeseries");
  std::vector<double> column(rows_.size());
  for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) {
    for (std::size_t i = 0; i < rows_.size(); ++i) column[i] = rows_[i][k];
    WriteArray(g, kTimeseriesColumns[k], H5T_NATIVE_DOUBLE, column.data(), column.size(), 1, kTimeseriesUnits[k]);
  }
  H5Gclose(g);
  const hid_t sg = CheckId(H5Gcreate2(file, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/snapshots");
  for (const std::string& name : snapshot_names_) {
    const std::string target = "snapshots/" + name + ".h5";
    Check(H5Lcreate_external(target.c_str(), "/", sg, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), "link snapshot");
  }
  H5Gclose(sg);
  Check(H5Fclose(file), "close run.h5");
  fs::rename(tmp, final_path);
  last_flush_ = NowSeconds();
}

int RunH5Writer::WriteSnapshot(const Snapshot& s) {
  const int k = snapshots();
  const std::string name = SnapshotName(k);
  const fs::path final_path = fs::path(dir_) / "snapshots" / (name + ".h5");
  const fs::path tmp = final_path.string() + ".tmp";
  const hid_t f = CheckId(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create snapshot");
  ScalarAttribute(f, "step", H5T_NATIVE_INT64, static_cast<std::int64_t>(s.step));
  ScalarAttribute(f, "index", H5T_NATIVE_INT, k);
  if (run_id_ != 0) ScalarAttribute(f, "run_id", H5T_NATIVE_UINT64, run_id_);
  ScalarAttribute(f, "scene_hash", H5T_NATIVE_UINT64, scene_hash_);
  ScalarAttribute(f, "time", H5T_NATIVE_DOUBLE, s.time);
  ScalarAttribute(f, "stage", H5T_NATIVE_INT, s.stage);
  ScalarAttribute(f, "strain", H5T_NATIVE_DOUBLE, s.strain);
  ScalarAttribute(f, "lx", H5T_NATIVE_DOUBLE, s.lx);
  ScalarAttribute(f, "lz", H5T_NATIVE_DOUBLE, s.lz);
  ScalarAttribute(f, "y_bottom", H5T_NATIVE_DOUBLE, s.y_bottom);
  ScalarAttribute(f, "y_top", H5T_NATIVE_DOUBLE, s.y_top);
  const hid_t plates = H5Gcreate2(f, "plates", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  WriteVector3(plates, "bottom_velocity", s.bottom_plate_velocity, "m/s");
  WriteVector3(plates, "top_velocity", s.top_plate_velocity, "m/s");
  WriteVector3(plates, "bottom_force", s.bottom_plate_force, "N");
  WriteVector3(plates, "top_force", s.top_plate_force, "N");
  H5Gclose(plates);
  const hid_t pg = H5Gcreate2(f, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const auto& p = s.particles;
  WriteVector(pg, "id", H5T_NATIVE_INT64, p.id, "1");
  WriteMatrix(pg, "x", p.x, "m");
  WriteMatrix(pg, "v", p.v, "m/s");
  WriteMatrix(pg, "w", p.w, "rad/s");
  WriteMatrix(pg, "theta", p.theta, "rad");
  WriteMatrix(pg, "unwrapped_x", p.unwrapped_x, "m");
  WriteVector(pg, "radius", H5T_NATIVE_DOUBLE, p.radius, "m");
  WriteVector(pg, "mass", H5T_NATIVE_DOUBLE, p.mass, "kg");
  WriteVector(pg, "inertia", H5T_NATIVE_DOUBLE, p.inertia, "kg m^2");
  H5Gclose(pg);
  const hid_t cg = H5Gcreate2(f, "contacts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const auto& c = s.contacts;
  std::vector<std::int8_t> partner(c.partner.size());
  std::transform(c.partner.begin(), c.partner.end(), partner.begin(), [](PartnerKind kind) { return static_cast<std::int8_t>(kind); });
  WriteVector(cg, "p", H5T_NATIVE_INT32, c.p, "1");
  WriteVector(cg, "q", H5T_NATIVE_INT32, c.q, "1");
  WriteVector(cg, "partner", H5T_NATIVE_INT8, partner, "0 particle, 1 bottom plate, 2 top plate");
  WriteMatrix(cg, "force", c.force, "N");
  WriteMatrix(cg, "moment", c.moment, "N m");
  WriteMatrix(cg, "point", c.point, "m");
  WriteMatrix(cg, "branch", c.branch, "m");
  WriteVector(cg, "normal_force", H5T_NATIVE_DOUBLE, c.normal_force, "N");
  WriteVector(cg, "sliding", H5T_NATIVE_UINT8, c.sliding, "1");
  WriteVector(cg, "rolling_at_cap", H5T_NATIVE_UINT8, c.rolling_at_cap, "1");
  H5Gclose(cg);
  Check(H5Fclose(f), "close snapshot");
  fs::rename(tmp, final_path);
  snapshot_names_.push_back(name);
  Flush();
  return k;
}

std::vector<std::string> ListSnapshots(const std::string& run_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(run_dir) / "snapshots", ec)) {
    if (e.path().extension() == ".h5") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Snapshot ReadSnapshot(const std::string& run_dir, const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string path = (fs::path(run_dir) / "snapshots" / (name + ".h5")).string();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError(path, "", "", "not a readable snapshot file");
  Snapshot s;
  try {
    s.step = ReadScalarAttribute<std::int64_t>(f, "step", H5T_NATIVE_INT64);
    (void)ReadOptionalAttribute(f, "index", H5T_NATIVE_INT, s.index);
    (void)ReadOptionalAttribute(f, "run_id", H5T_NATIVE_UINT64, s.run_id);
    (void)ReadOptionalAttribute(f, "scene_hash", H5T_NATIVE_UINT64, s.scene_hash);
    s.time = ReadScalarAttribute<double>(f, "time", H5T_NATIVE_DOUBLE);
    s.stage = ReadScalarAttribute<int>(f, "stage", H5T_NATIVE_INT);
    s.strain = ReadScalarAttribute<double>(f, "strain", H5T_NATIVE_DOUBLE);
    s.lx = ReadScalarAttribute<double>(f, "lx", H5T_NATIVE_DOUBLE);
    s.lz = ReadScalarAttribute<double>(f, "lz", H5T_NATIVE_DOUBLE);
    s.y_bottom = ReadScalarAttribute<double>(f, "y_bottom", H5T_NATIVE_DOUBLE);
    s.y_top = ReadScalarAttribute<double>(f, "y_top", H5T_NATIVE_DOUBLE);
    const hid_t plates = CheckId(H5Gopen2(f, "plates", H5P_DEFAULT), "plates");
    s.bottom_plate_velocity = ReadVector3(plates, "bottom_velocity");
    s.top_plate_velocity = ReadVector3(plates, "top_velocity");
    s.bottom_plate_force = ReadVector3(plates, "bottom_force");
    s.top_plate_force = ReadVector3(plates, "top_force");
    H5Gclose(plates);
    const hid_t pg = CheckId(H5Gopen2(f, "particles", H5P_DEFAULT), "particles");
    auto& p = s.particles;
    ReadVector(pg, "id", H5T_NATIVE_INT64, p.id);
    ReadMatrix(pg, "x", p.x);
    ReadMatrix(pg, "v", p.v);
    ReadMatrix(pg, "w", p.w);
    ReadMatrix(pg, "theta", p.theta);
    ReadMatrix(pg, "unwrapped_x", p.unwrapped_x);
    ReadVector(pg, "radius", H5T_NATIVE_DOUBLE, p.radius);
    ReadVector(pg, "mass", H5T_NATIVE_DOUBLE, p.mass);
    ReadVector(pg, "inertia", H5T_NATIVE_DOUBLE, p.inertia);
    H5Gclose(pg);
    const hid_t cg = CheckId(H5Gopen2(f, "contacts", H5P_DEFAULT), "contacts");
    auto& c = s.contacts;
    std::vector<std::int8_t> partner;
    ReadVector(cg, "p", H5T_NATIVE_INT32, c.p);
    ReadVector(cg, "q", H5T_NATIVE_INT32, c.q);
    ReadVector(cg, "partner", H5T_NATIVE_INT8, partner);
    c.partner.resize(partner.size());
    std::transform(partner.begin(), partner.end(), c.partner.begin(), [](std::int8_t k) { return static_cast<PartnerKind>(k); });
    ReadMatrix(cg, "force", c.force);
    ReadMatrix(cg, "moment", c.moment);
    ReadMatrix(cg, "point", c.point);
    ReadMatrix(cg, "branch", c.branch);
    ReadVector(cg, "normal_force", H5T_NATIVE_DOUBLE, c.normal_force);
    ReadVector(cg, "sliding", H5T_NATIVE_UINT8, c.sliding);
    ReadVector(cg, "rolling_at_cap", H5T_NATIVE_UINT8, c.rolling_at_cap);
    H5Gclose(cg);
  } catch (const std::exception& e) {
    H5Fclose(f);
    throw InputError(path, "", "",
                     std::string("a damaged or incomplete snapshot (a dataset or attribute fails its checksum, is "
                                 "missing or of another shape): ") +
                         e.what());
  }
  H5Fclose(f);
  CheckSnapshotContents(s, path);
  return s;
}

void CheckSnapshotIdentity(const std::string& run_dir, const std::string& name, const Snapshot& s,
                           std::uint64_t run_id, std::uint64_t scene_hash) {
  const std::string path = (fs::path(run_dir) / "snapshots" / (name + ".h5")).string();
  if (s.run_id != 0 && run_id != 0 && s.run_id != run_id) {
    throw InputError(path, "run_id", RunIdText(s.run_id),
                     "a snapshot of this folder's run " + RunIdText(run_id) +
                         " (run.id): it was copied in from another run folder; put back this folder's own "
                         "snapshots, or run the scene again");
  }
  if (s.scene_hash != 0 && scene_hash != 0 && s.scene_hash != scene_hash) {
    throw InputError(path, "scene_hash", RunIdText(s.scene_hash),
                     "a snapshot of this folder's scene.toml (hash " + RunIdText(scene_hash) +
                         "): the snapshot or scene.toml was changed or copied in; run the scene again");
  }
  if (s.index >= 0 && SnapshotName(s.index) != name) {
    throw InputError(path, "index", std::to_string(s.index),
                     std::to_string(std::atoi(name.c_str())) + " here (the run wrote this snapshot as " +
                         SnapshotName(s.index) + ".h5: a snapshot renamed, copied or shuffled); put the snapshots "
                         "back under their names, or run the scene again");
  }
}

}  // namespace gouge::dem
