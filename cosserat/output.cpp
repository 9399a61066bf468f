#include "cosserat/output.h"

#include <hdf5.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkCellData.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkXMLRectilinearGridWriter.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "cosserat/errors.h"

namespace gouge::cosserat {

namespace {

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

void Rename(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cosserat: cannot rename " + tmp + " to " + path + ": " + ec.message());
}

// Integration-point values averaged per element (cell data for VTK).
std::vector<double> PerCell(const std::vector<double>& gp, int stride, int comp) {
  std::vector<double> out(gp.size() / stride / 2);
  for (size_t e = 0; e < out.size(); ++e) out[e] = 0.5 * (gp[stride * (2 * e) + comp] + gp[stride * (2 * e + 1) + comp]);
  return out;
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cosserat: cannot write " + tmp);
    f << content;
    f.flush();
    if (!f) throw std::runtime_error("cosserat: write failed for " + tmp);
  }
  Rename(tmp, path);
}

std::string ResponseCsv(const std::vector<StepRecord>& steps) {
  std::ostringstream o;
  o << "step,strain,U_m,time_s,tau_Pa,sigma_n_Pa,stress_ratio,height_m,dgamma,iterations,cuts,plastic_points,"
       "max_gp_eq,work_J_m2,elastic_J_m2,dissipation_J_m2,dissipation_rolling_J_m2,energy_balance_J_m2\n";
  for (const StepRecord& r : steps)
    o << r.step << ',' << Num(r.strain) << ',' << Num(r.U) << ',' << Num(r.time) << ',' << Num(r.tau) << ','
      << Num(r.sigma_n) << ',' << Num(r.stress_ratio) << ',' << Num(r.height) << ',' << Num(r.dgamma) << ','
      << r.iterations << ',' << r.cuts << ',' << r.plastic_points << ',' << Num(r.max_gp_eq) << ','
      << Num(r.work_external) << ',' << Num(r.energy_elastic) << ',' << Num(r.dissipation) << ','
      << Num(r.dissipation_rolling) << ',' << Num(r.energy_balance) << '\n';
  return o.str();
}

std::string NodalProfileCsv(const Profile& p) {
  std::ostringstream o;
  o << "y_m,u_x_m,u_y_m,omega_z,v_x_over_V,Omega_z,omega_minus_Omega\n";
  const size_t n = p.y.size();
  for (size_t i = 0; i < n; ++i) {
    // Nodal Omega_z = -u_x'/2 from the adjacent elements' mean gradient.
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
    const double Om = -0.5 * (p.ux[b] - p.ux[a]) / (p.y[b] - p.y[a]);
    o << Num(p.y[i]) << ',' << Num(p.ux[i]) << ',' << Num(p.uy[i]) << ',' << Num(p.omega[i]) << ','
      << Num(p.vx[i]) << ',' << Num(Om) << ',' << Num(p.omega[i] - Om) << '\n';
  }
  return o.str();
}

std::string PointProfileCsv(const Profile& p) {
  std::ostringstream o;
  o << "y_m,gp_eq,gp_rate,omega_z,Omega_z,omega_minus_Omega,sigma_xx_Pa,sigma_yy_Pa,sigma_zz_Pa,sigma_xy_Pa,"
       "sigma_yx_Pa,skew_Pa,mu_zy_N_m,mu_yz_N_m,dissipation_J_m3\n";
  for (size_t k = 0; k < p.y_gp.size(); ++k) {
    const double* s = &p.sigma[9 * k];
    const double* m = &p.mu[9 * k];
    o << Num(p.y_gp[k]) << ',' << Num(p.gp_eq[k]) << ',' << Num(p.dgp_eq[k]) << ',' << Num(p.omega_gp[k]) << ','
      << Num(p.Omega_gp[k]) << ',' << Num(p.omega_gp[k] - p.Omega_gp[k]) << ',' << Num(s[0]) << ',' << Num(s[4])
      << ',' << Num(s[8]) << ',' << Num(s[1]) << ',' << Num(s[3]) << ',' << Num(s[1] - s[3]) << ',' << Num(m[7])
      << ',' << Num(m[5]) << ',' << Num(p.dissipation_density[k]) << '\n';
  }
  return o.str();
}

std::string BandCsv(const std::vector<ProfileRecord>& profiles) {
  std::ostringstream o;
  o << "index,step,strain,valid,wall_attached,t_b_m,y_c_m,s_m,fwhm_m,width_5_95_m,fit_rms\n";
  for (const ProfileRecord& r : profiles) {
    const BandFit& b = r.band;
    o << r.index << ',' << r.step << ',' << Num(r.strain) << ',' << (b.valid ? 1 : 0) << ','
      << (b.wall_attached ? 1 : 0) << ',' << Num(b.thickness) << ',' << Num(b.centre) << ',' << Num(b.s) << ','
      << Num(b.fwhm) << ',' << Num(b.width_5_95) << ',' << Num(b.rms) << '\n';
  }
  return o.str();
}

void CheckFinite(const ProfileRecord& rec) {
  const Profile& p = rec.profile;
  for (const std::vector<double>* v : {&p.ux, &p.uy, &p.omega, &p.vx, &p.gp_eq, &p.dgp_eq, &p.sigma, &p.mu,
                                       &p.gamma_p, &p.kappa_p, &p.dissipation_density})
    for (double x : *v)
      if (!std::isfinite(x))
        throw SolverError(static_cast<int>(rec.step), rec.strain, 0.0, "a non-finite value appeared in the profiles");
}

void WriteHdf5(const std::string& path, const std::vector<StepRecord>& steps,
               const std::vector<ProfileRecord>& profiles) {
  const std::string tmp = path + ".tmp";
  hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cosserat: cannot create " + tmp);
  auto dataset = [&](hid_t group, const std::string& name, const std::vector<double>& data, int columns) {
    hsize_t dims[2] = {static_cast<hsize_t>(columns > 1 ? data.size() / columns : data.size()),
                       static_cast<hsize_t>(columns)};
    hid_t space = H5Screate_simple(columns > 1 ? 2 : 1, dims, nullptr);
    hid_t ds = H5Dcreate2(group, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (!data.empty()) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    H5Dclose(ds);
    H5Sclose(space);
  };
  auto attribute = [&](hid_t obj, const char* name, double v) {
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t at = H5Acreate2(obj, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(at, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(at);
    H5Sclose(space);
  };
  hid_t resp = H5Gcreate2(file, "response", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const std::vector<std::pair<const char*, std::function<double(const StepRecord&)>>> cols = {
      {"strain", [](const StepRecord& r) { return r.strain; }},
      {"U", [](const StepRecord& r) { return r.U; }},
      {"time", [](const StepRecord& r) { return r.time; }},
      {"tau", [](const StepRecord& r) { return r.tau; }},
      {"sigma_n", [](const StepRecord& r) { return r.sigma_n; }},
      {"stress_ratio", [](const StepRecord& r) { return r.stress_ratio; }},
      {"height", [](const StepRecord& r) { return r.height; }},
      {"iterations", [](const StepRecord& r) { return static_cast<double>(r.iterations); }},
      {"dissipation", [](const StepRecord& r) { return r.dissipation; }},
      {"dissipation_rolling", [](const StepRecord& r) { return r.dissipation_rolling; }},
      {"work_external", [](const StepRecord& r) { return r.work_external; }},
  };
  for (const auto& [name, get] : cols) {
    std::vector<double> v;
    for (const StepRecord& r : steps) v.push_back(get(r));
    dataset(resp, name, v, 1);
  }
  H5Gclose(resp);
  hid_t profs = H5Gcreate2(file, "profiles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const ProfileRecord& r : profiles) {
    hid_t g = H5Gcreate2(profs, std::to_string(r.index).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attribute(g, "strain", r.strain);
    attribute(g, "band_thickness", r.band.thickness);
    attribute(g, "band_centre", r.band.centre);
    attribute(g, "band_wall_attached", r.band.wall_attached ? 1.0 : 0.0);
    const Profile& p = r.profile;
    dataset(g, "y", p.y, 1);
    dataset(g, "u_x", p.ux, 1);
    dataset(g, "u_y", p.uy, 1);
    dataset(g, "omega_z", p.omega, 1);
    dataset(g, "v_x_over_V", p.vx, 1);
    dataset(g, "y_gp", p.y_gp, 1);
    dataset(g, "Omega_z_gp", p.Omega_gp, 1);
    dataset(g, "omega_z_gp", p.omega_gp, 1);
    dataset(g, "gp_eq", p.gp_eq, 1);
    dataset(g, "gp_rate", p.dgp_eq, 1);
    dataset(g, "dissipation_density", p.dissipation_density, 1);
    dataset(g, "sigma", p.sigma, 9);
    dataset(g, "mu", p.mu, 9);
    dataset(g, "gamma_p", p.gamma_p, 9);
    dataset(g, "kappa_p", p.kappa_p, 9);
    H5Gclose(g);
  }
  H5Gclose(profs);
  if (H5Fclose(file) < 0) throw std::runtime_error("cosserat: HDF5 write failed for " + tmp);
  Rename(tmp, path);
}

void WriteVtr(const std::string& path, const Profile& p) {
  const int n = static_cast<int>(p.y.size());
  vtkNew<vtkRectilinearGrid> grid;
  grid->SetDimensions(1, n, 1);
  vtkNew<vtkDoubleArray> xc, yc, zc;
  xc->InsertNextValue(0.0);
  zc->InsertNextValue(0.0);
  for (double y : p.y) yc->InsertNextValue(y);
  grid->SetXCoordinates(xc);
  grid->SetYCoordinates(yc);
  grid->SetZCoordinates(zc);
  auto point = [&](const char* name, const std::vector<double>& v) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    for (double x : v) a->InsertNextValue(x);
    grid->GetPointData()->AddArray(a);
  };
  auto cell = [&](const char* name, const std::vector<double>& v) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    for (double x : v) a->InsertNextValue(x);
    grid->GetCellData()->AddArray(a);
  };
  point("u_x", p.ux);
  point("u_y", p.uy);
  point("omega_z", p.omega);
  point("v_x_over_V", p.vx);
  cell("gp_eq", PerCell(p.gp_eq, 1, 0));
  cell("gp_rate", PerCell(p.dgp_eq, 1, 0));
  cell("Omega_z", PerCell(p.Omega_gp, 1, 0));
  std::vector<double> rel(p.omega_gp.size());
  for (size_t k = 0; k < rel.size(); ++k) rel[k] = p.omega_gp[k] - p.Omega_gp[k];
  cell("omega_minus_Omega", PerCell(rel, 1, 0));
  cell("sigma_xy", PerCell(p.sigma, 9, 1));
  cell("sigma_yx", PerCell(p.sigma, 9, 3));
  cell("sigma_yy", PerCell(p.sigma, 9, 4));
  cell("sigma_xx", PerCell(p.sigma, 9, 0));
  cell("mu_zy", PerCell(p.mu, 9, 7));
  cell("dissipation_density", PerCell(p.dissipation_density, 1, 0));
  const std::string tmp = path + ".tmp";
  vtkNew<vtkXMLRectilinearGridWriter> w;
  w->SetFileName(tmp.c_str());
  w->SetInputData(grid);
  w->SetDataModeToBinary();
  w->SetCompressorTypeToZLib();
  if (w->Write() != 1) throw std::runtime_error("cosserat: VTK write failed for " + tmp);
  Rename(tmp, path);
}

void WritePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       "  <Collection>\n";
  for (const auto& [strain, file] : files)
    o << "    <DataSet timestep=\"" << Num(strain) << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
  o << "  </Collection>\n</VTKFile>\n";
  WriteFileAtomic(path, o.str());
}

}  // namespace gouge::cosserat
