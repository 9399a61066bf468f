#include "homogenize/profile_output.h"

#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "common/h5_string_attribute.h"
#include "common/input_error.h"

namespace gouge::homogenize {

namespace {

const char* kAxis[3] = {"x", "y", "z"};

// Closes an HDF5 handle on scope exit.
struct Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~Handle() {
    if (id >= 0 && close) close(id);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
};

void Fail(const std::string& file, const std::string& what) {
  throw InputError(file, what, "", "an HDF5 file gouge can write (HDF5 call failed)");
}

void StringAttribute(const std::string& file, hid_t obj, const char* name, const std::string& value) {
  if (!WriteStringAttribute(obj, name, value)) Fail(file, name);
}

template <class T>
void ScalarAttribute(const std::string& file, hid_t obj, const char* name, hid_t type, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr.id < 0 || H5Awrite(attr.id, type, &value) < 0) Fail(file, name);
}

// rows x points, stored as a (rows, points) dataset (1D if rows == 1). Eigen is column-major, so the
// data are transposed into row-major order first.
void WriteField(const std::string& file, hid_t group, const std::string& name, const Eigen::ArrayXXd& a,
                std::string_view unit) {
  const Eigen::Index rows = a.rows(), cols = a.cols();
  std::vector<double> data(static_cast<std::size_t>(rows * cols));
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) data[static_cast<std::size_t>(r * cols + c)] = a(r, c);
  }
  const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  Handle space(rows > 1 ? H5Screate_simple(2, dims, nullptr) : H5Screate_simple(1, dims + 1, nullptr), H5Sclose);
  Handle ds(H5Dcreate2(group, name.c_str(), H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (ds.id < 0) Fail(file, name);
  if (!data.empty() && H5Dwrite(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
    Fail(file, name);
  }
  StringAttribute(file, ds.id, "unit", std::string(unit));
}

// Scalar fields are n x 1 columns: as 1 x n rows like the vectors and tensors.
Eigen::ArrayXXd AsRows(Eigen::Ref<const Eigen::ArrayXXd> ref, Eigen::Index points) {
  return ref.cols() == points ? Eigen::ArrayXXd(ref) : Eigen::ArrayXXd(ref.transpose());
}

}  // namespace

void ForEachWindowField(const WindowProfile& w,
                        const std::function<void(std::string_view, std::string_view, const Eigen::ArrayXXd&)>& f) {
  f("rho", "kg/m^3", Eigen::ArrayXXd(w.rho.transpose()));
  f("delta_theta", "rad", w.delta_theta);
  f("delta_u", "m", w.delta_u);
  f("d_delta_u", "1", w.d_delta_u);
  f("delta_macro_rotation", "rad", w.delta_macro_rotation);
  f("delta_relative_rotation", "rad", w.delta_relative_rotation);
  f("d_delta_theta", "rad/m", w.d_delta_theta);
}

void WriteProfilesH5(const std::string& run_h5, const ProfileGroupInfo& info, const ProfileStatistics& stats,
                     const WindowProfile* window) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle file(H5Fopen(run_h5.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
  if (file.id < 0) throw InputError(run_h5, "", "", "an existing run.h5 that gouge can open for writing");
  if (H5Lexists(file.id, "profiles", H5P_DEFAULT) <= 0) {
    Handle g(H5Gcreate2(file.id, "profiles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (g.id < 0) Fail(run_h5, "/profiles");
  }
  Handle profiles(H5Gopen2(file.id, "profiles", H5P_DEFAULT), H5Gclose);
  if (profiles.id < 0) Fail(run_h5, "/profiles");
  const std::string name = "stage_" + std::to_string(info.stage);
  if (H5Lexists(profiles.id, name.c_str(), H5P_DEFAULT) > 0 && H5Ldelete(profiles.id, name.c_str(), H5P_DEFAULT) < 0) {
    Fail(run_h5, "/profiles/" + name);
  }
  Handle g(H5Gcreate2(profiles.id, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (g.id < 0) Fail(run_h5, "/profiles/" + name);
  ScalarAttribute(run_h5, g.id, "stage", H5T_NATIVE_INT, info.stage);
  ScalarAttribute(run_h5, g.id, "strain_begin", H5T_NATIVE_DOUBLE, info.strain_begin);
  ScalarAttribute(run_h5, g.id, "strain_end", H5T_NATIVE_DOUBLE, info.strain_end);
  ScalarAttribute(run_h5, g.id, "snapshots", H5T_NATIVE_INT, info.snapshots);
  ScalarAttribute(run_h5, g.id, "blocks", H5T_NATIVE_INT, stats.blocks);
  ScalarAttribute(run_h5, g.id, "block_length", H5T_NATIVE_INT, info.block_length);
  ScalarAttribute(run_h5, g.id, "width", H5T_NATIVE_DOUBLE, info.width);
  ScalarAttribute(run_h5, g.id, "y_bottom", H5T_NATIVE_DOUBLE, stats.mean.grid.y_bottom);
  ScalarAttribute(run_h5, g.id, "y_top", H5T_NATIVE_DOUBLE, stats.mean.grid.y_top);
  StringAttribute(run_h5, g.id, "kernel", info.kernel);
  StringAttribute(run_h5, g.id, "layout",
                  "vectors as 3 x points (x, y, z), tensors as 9 x points (xx, xy, xz, yx, ..., force-first: "
                  "component i of the traction on a face of normal j); <field>_se: standard error of the mean "
                  "over blocks of the steady window (NaN with fewer than 2 blocks)");
  const Eigen::Index n = stats.mean.size();
  WriteField(run_h5, g.id, "y", Eigen::ArrayXXd(stats.mean.grid.y.transpose()), "m");
  WriteField(run_h5, g.id, "near_plate", Eigen::ArrayXXd(stats.mean.grid.near_plate.cast<double>().transpose()), "1");
  std::vector<std::pair<std::string, Eigen::ArrayXXd>> se;
  stats.standard_error.ForEachField([&](std::string_view f, std::string_view, Eigen::Ref<const Eigen::ArrayXXd> a) {
    se.emplace_back(std::string(f), AsRows(a, stats.standard_error.size()));
  });
  std::size_t k = 0;
  stats.mean.ForEachField([&](std::string_view f, std::string_view unit, Eigen::Ref<const Eigen::ArrayXXd> a) {
    WriteField(run_h5, g.id, std::string(f), AsRows(a, n), unit);
    if (k < se.size() && se[k].second.cols() == n) WriteField(run_h5, g.id, std::string(f) + "_se", se[k].second, unit);
    ++k;
  });
  if (window != nullptr) {
    Handle wg(H5Gcreate2(g.id, "window", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (wg.id < 0) Fail(run_h5, "/profiles/" + name + "/window");
    ScalarAttribute(run_h5, wg.id, "strain_begin", H5T_NATIVE_DOUBLE, window->strain_begin);
    ScalarAttribute(run_h5, wg.id, "strain_end", H5T_NATIVE_DOUBLE, window->strain_end);
    WriteField(run_h5, wg.id, "y", Eigen::ArrayXXd(window->grid.y.transpose()), "m");
    ForEachWindowField(*window, [&](std::string_view f, std::string_view unit, const Eigen::ArrayXXd& a) {
      WriteField(run_h5, wg.id, std::string(f), a, unit);
    });
  }
  H5Fflush(file.id, H5F_SCOPE_LOCAL);
}

void WriteWindowProfileCsv(const std::string& path, const WindowProfile& w) {
  std::vector<std::string> names, units;
  std::vector<Eigen::ArrayXXd> keep;
  ForEachWindowField(w, [&](std::string_view f, std::string_view unit, const Eigen::ArrayXXd& a) {
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      std::string col(f);
      if (a.rows() == 3) col += std::string("_") + kAxis[r];
      names.push_back(col);
      units.emplace_back(unit);
    }
    keep.push_back(a);
  });
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path, "", "", "a writable path");
    out << "y";
    for (const auto& c : names) out << ',' << c;
    out << "\nm";
    for (const auto& u : units) out << ',' << u;
    out << '\n';
    out.precision(12);
    for (Eigen::Index g = 0; g < w.grid.size(); ++g) {
      out << w.grid.y(g);
      for (const auto& a : keep) {
        for (Eigen::Index r = 0; r < a.rows(); ++r) out << ',' << a(r, g);
      }
      out << '\n';
    }
    if (!out) throw InputError(path, "", "", "a writable path (write failed)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path, "", "", "a writable path (rename failed: " + ec.message() + ")");
}

}  // namespace gouge::homogenize
