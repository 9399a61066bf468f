#include "homogenize/profile_vtr.h"

#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkXMLRectilinearGridWriter.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/input_error.h"

namespace gouge::homogenize {

namespace {

namespace fs = std::filesystem;

void AddField(vtkRectilinearGrid* grid, std::string_view name, Eigen::Ref<const Eigen::ArrayXXd> data) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(std::string(name).c_str());
  a->SetNumberOfComponents(static_cast<int>(data.rows()));  // 1 scalar, 3 vector, 9 tensor (force-first)
  a->SetNumberOfTuples(data.cols());
  for (Eigen::Index j = 0; j < data.cols(); ++j) {
    for (Eigen::Index c = 0; c < data.rows(); ++c) a->SetComponent(j, static_cast<int>(c), data(c, j));
  }
  grid->GetPointData()->AddArray(a);
}

// profiles.pvd: one DataSet per stage, ordered by stage, each at its steady window's end strain
void UpdatePvd(const fs::path& vtk_dir, int stage, double strain, const std::string& file) {
  const fs::path pvd = vtk_dir / "profiles.pvd";
  std::map<int, std::pair<double, std::string>> entries;
  std::ifstream in(pvd);
  for (std::string line; std::getline(in, line);) {
    int s = 0;
    double t = 0.0;
    char name[512];
    if (std::sscanf(line.c_str(), " <DataSet timestep=\"%lf\" part=\"%d\" file=\"%511[^\"]\"", &t, &s, name) == 3) {
      entries[s] = {t, name};
    }
  }
  entries[stage] = {strain, file};
  std::ostringstream o;
  o.precision(12);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [s, e] : entries) {
    o << "    <DataSet timestep=\"" << e.first << "\" part=\"" << s << "\" file=\"" << e.second << "\"/>\n";
  }
  o << "  </Collection>\n</VTKFile>\n";
  const fs::path tmp = pvd.string() + ".tmp";
  std::ofstream(tmp) << o.str();
  fs::rename(tmp, pvd);
}

}  // namespace

void WriteProfileVtr(const std::string& run_dir, const ProfileGroupInfo& info, const ProfileStatistics& stats) {
  const fs::path vtk_dir = fs::path(run_dir) / "vtk";
  std::error_code ec;
  fs::create_directories(vtk_dir, ec);
  const Profile& mean = stats.mean;
  const auto n = static_cast<int>(mean.grid.size());
  vtkNew<vtkRectilinearGrid> grid;
  grid->SetDimensions(1, n, 1);
  vtkNew<vtkDoubleArray> xc, yc, zc;
  xc->InsertNextValue(0.0);
  zc->InsertNextValue(0.0);
  for (int j = 0; j < n; ++j) yc->InsertNextValue(mean.grid.y(j));
  grid->SetXCoordinates(xc);
  grid->SetYCoordinates(yc);
  grid->SetZCoordinates(zc);
  // only per-point fields (the profile also carries a few per-plate or scalar records)
  mean.ForEachField([&](std::string_view name, std::string_view, Eigen::Ref<const Eigen::ArrayXXd> d) {
    if (d.cols() == n) AddField(grid, name, d);
  });
  stats.standard_error.ForEachField([&](std::string_view name, std::string_view, Eigen::Ref<const Eigen::ArrayXXd> d) {
    if (d.cols() == n) AddField(grid, std::string(name) + "_se", d);
  });
  const std::string file = "profiles_stage_" + std::to_string(info.stage) + ".vtr";
  const fs::path path = vtk_dir / file;
  const std::string tmp = path.string() + ".tmp";
  vtkNew<vtkXMLRectilinearGridWriter> w;
  w->SetFileName(tmp.c_str());
  w->SetInputData(grid);
  w->SetDataModeToBinary();
  w->SetCompressorTypeToZLib();
  if (w->Write() != 1) throw InputError(path.string(), "", "", "cannot be written");
  fs::rename(tmp, path);
  UpdatePvd(vtk_dir, info.stage, info.strain_end, file);
}

}  // namespace gouge::homogenize
