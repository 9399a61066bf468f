#include "dem/writers/vtk_datasets.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeInt8Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace gouge::dem {

namespace {

namespace fs = std::filesystem;

template <class Array>
vtkSmartPointer<Array> NewArray(const char* name, int components, vtkIdType tuples) {
  auto a = vtkSmartPointer<Array>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

vtkSmartPointer<vtkDoubleArray> Vectors(const char* name, const Eigen::Matrix3Xd& m) {
  auto a = NewArray<vtkDoubleArray>(name, 3, m.cols());
  for (Eigen::Index i = 0; i < m.cols(); ++i) a->SetTuple3(i, m(0, i), m(1, i), m(2, i));
  return a;
}

// Time, step and strain as field data, so that a single file read without its .pvd still knows when
// it is ("TimeValue" is the name VTK's XML readers report as the data set's time).
void AddTimeFields(vtkDataObject* data, const Snapshot& s) {
  auto time = NewArray<vtkDoubleArray>("TimeValue", 1, 1);
  time->SetValue(0, s.time);
  auto step = NewArray<vtkTypeInt64Array>("step", 1, 1);
  step->SetValue(0, s.step);
  auto strain = NewArray<vtkDoubleArray>("strain", 1, 1);
  strain->SetValue(0, s.strain);
  data->GetFieldData()->AddArray(time);
  data->GetFieldData()->AddArray(step);
  data->GetFieldData()->AddArray(strain);
}

int NearestClass(double r, const std::vector<double>& class_radii) {
  int best = 0;
  for (std::size_t k = 1; k < class_radii.size(); ++k) {
    if (std::abs(class_radii[k] - r) < std::abs(class_radii[best] - r)) best = static_cast<int>(k);
  }
  return best;
}

}  // namespace

vtkSmartPointer<vtkUnstructuredGrid> ParticlesDataSet(const Snapshot& s, const std::vector<double>& class_radii) {
  namespace f = vtk_fields;
  const auto& p = s.particles;
  const auto n = static_cast<vtkIdType>(p.size());
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i) points->SetPoint(i, p.x(0, i), p.x(1, i), p.x(2, i));
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(points);
  grid->Allocate(n);
  for (vtkIdType i = 0; i < n; ++i) grid->InsertNextCell(VTK_VERTEX, 1, &i);

  // per-grain contact statistics from the contact list (each pair contact counts for both grains)
  std::vector<int> count(p.size(), 0), rolling(p.size(), 0), sliding(p.size(), 0);
  const auto& c = s.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    for (const int i : {c.p[k], c.q[k]}) {
      if (i < 0) continue;
      ++count[i];
      rolling[i] += c.rolling_at_cap[k];
      sliding[i] += c.sliding[k];
    }
  }
  auto radius = NewArray<vtkDoubleArray>(f::kRadius, 1, n);
  auto id = NewArray<vtkTypeInt64Array>(f::kId, 1, n);
  auto size_class = NewArray<vtkIntArray>(f::kSizeClass, 1, n);
  auto contacts = NewArray<vtkIntArray>(f::kContacts, 1, n);
  auto rolling_fraction = NewArray<vtkDoubleArray>(f::kRollingFraction, 1, n);
  auto sliding_fraction = NewArray<vtkDoubleArray>(f::kSlidingFraction, 1, n);
  for (vtkIdType i = 0; i < n; ++i) {
    radius->SetValue(i, p.radius[i]);
    id->SetValue(i, p.id[i]);
    size_class->SetValue(i, NearestClass(p.radius[i], class_radii));
    contacts->SetValue(i, count[i]);
    rolling_fraction->SetValue(i, count[i] > 0 ? static_cast<double>(rolling[i]) / count[i] : 0.0);
    sliding_fraction->SetValue(i, count[i] > 0 ? static_cast<double>(sliding[i]) / count[i] : 0.0);
  }
  vtkPointData* pd = grid->GetPointData();
  pd->AddArray(radius);
  pd->AddArray(id);
  pd->AddArray(size_class);
  pd->AddArray(Vectors(f::kVelocity, p.v));
  pd->AddArray(Vectors(f::kAngularVelocity, p.w));
  pd->AddArray(Vectors(f::kRotation, p.theta));
  pd->AddArray(contacts);
  pd->AddArray(rolling_fraction);
  pd->AddArray(sliding_fraction);
  pd->SetActiveScalars(f::kRadius);
  AddTimeFields(grid, s);
  return grid;
}

vtkSmartPointer<vtkPolyData> ContactsDataSet(const Snapshot& s) {
  namespace f = vtk_fields;
  const auto& c = s.contacts;
  const auto& x = s.particles.x;
  const auto n = static_cast<vtkIdType>(c.size());
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(2 * n);
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto normal = NewArray<vtkDoubleArray>(f::kNormalForce, 1, n);
  auto tangential = NewArray<vtkDoubleArray>(f::kTangentialForce, 3, n);
  auto rolling = NewArray<vtkUnsignedCharArray>(f::kRollingAtCap, 1, n);
  auto sliding = NewArray<vtkUnsignedCharArray>(f::kSliding, 1, n);
  auto partner = NewArray<vtkTypeInt8Array>(f::kPartner, 1, n);
  for (vtkIdType k = 0; k < n; ++k) {
    const Eigen::Vector3d a = x.col(c.p[k]);
    // the branch vector is the minimum image (grains) or centre to contact point (plates): the line
    // stays as short as the contact even where the partner sits across a periodic boundary
    const Eigen::Vector3d b = a + c.branch.col(k);
    points->SetPoint(2 * k, a.data());
    points->SetPoint(2 * k + 1, b.data());
    const vtkIdType ends[2] = {2 * k, 2 * k + 1};
    lines->InsertNextCell(2, ends);
    const double len = c.branch.col(k).norm();
    const Eigen::Vector3d nhat = len > 0 ? Eigen::Vector3d(c.branch.col(k) / len) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d ft = c.force.col(k) - c.force.col(k).dot(nhat) * nhat;
    normal->SetValue(k, c.normal_force[k]);
    tangential->SetTuple3(k, ft.x(), ft.y(), ft.z());
    rolling->SetValue(k, c.rolling_at_cap[k]);
    sliding->SetValue(k, c.sliding[k]);
    partner->SetValue(k, static_cast<std::int8_t>(c.partner[k]));
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(lines);
  vtkCellData* cd = poly->GetCellData();
  cd->AddArray(normal);
  cd->AddArray(tangential);
  cd->AddArray(Vectors(f::kRollingMoment, c.moment));
  cd->AddArray(Vectors("force", c.force));
  cd->AddArray(rolling);
  cd->AddArray(sliding);
  cd->AddArray(partner);
  cd->SetActiveScalars(f::kNormalForce);
  AddTimeFields(poly, s);
  return poly;
}

namespace {

// The profile of one plate across [0, lx] as (x, y) vertices: the sawtooth shifted by x_offset
// (vertex k at k * width / 2 + x_offset, tips at odd k), cut at the box edges.
std::vector<std::array<double, 2>> Profile(const PlateView& plate, double lx) {
  const PlateSurface& surface = *plate.surface;
  const double base = plate.state.base_y;
  if (surface.flat()) return {{0.0, base}, {lx, base}};
  const double half = 0.5 * surface.width();
  const double sign = surface.facing_up() ? 1.0 : -1.0;
  const double off = plate.state.x_offset;
  auto vertex = [&](long k) -> std::array<double, 2> {
    return {k * half + off, base + ((k & 1) ? sign * surface.height() : 0.0)};
  };
  const long k_lo = static_cast<long>(std::floor(-off / half));
  const long k_hi = static_cast<long>(std::ceil((lx - off) / half));
  std::vector<std::array<double, 2>> out;
  for (long k = k_lo; k < k_hi; ++k) {
    auto a = vertex(k), b = vertex(k + 1);
    auto at = [&](double xc) -> std::array<double, 2> {
      return {xc, a[1] + (b[1] - a[1]) * (xc - a[0]) / (b[0] - a[0])};
    };
    if (a[0] < 0.0) a = at(0.0);
    if (b[0] > lx) b = at(lx);
    if (b[0] <= a[0]) continue;
    if (out.empty()) out.push_back(a);
    out.push_back(b);
  }
  return out;
}

}  // namespace

vtkSmartPointer<vtkPolyData> PlatesDataSet(const PlateView& bottom, const PlateView& top, double lx, double lz) {
  namespace f = vtk_fields;
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto quads = vtkSmartPointer<vtkCellArray>::New();
  auto plate_index = NewArray<vtkIntArray>(f::kPlate, 1, 0);
  auto force = NewArray<vtkDoubleArray>(f::kPlateForce, 3, 0);
  auto velocity = NewArray<vtkDoubleArray>(f::kPlateVelocity, 3, 0);
  auto add_quad = [&](std::array<std::array<double, 3>, 4> corners, int plate, const PlateState& state) {
    vtkIdType ids[4];
    for (int c = 0; c < 4; ++c) ids[c] = points->InsertNextPoint(corners[c].data());
    quads->InsertNextCell(4, ids);
    plate_index->InsertNextValue(plate);
    force->InsertNextTuple3(state.force.x(), state.force.y(), state.force.z());
    velocity->InsertNextTuple3(state.velocity.x(), state.velocity.y(), state.velocity.z());
  };
  int index = 0;
  for (const PlateView* plate : {&bottom, &top}) {
    const auto profile = Profile(*plate, lx);
    // the surface the grains touch, extruded along z; then the plate's two end faces (z = 0 and lz),
    // one convex trapezoid per facet down to a back line, so that the plate reads as a solid body
    // seen along z (render) and in ParaView
    const double sign = plate->surface->facing_up() ? 1.0 : -1.0;
    const double back = plate->state.base_y - sign * std::max(plate->surface->height(), 0.1 * lx);
    for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
      const auto& a = profile[k];
      const auto& b = profile[k + 1];
      add_quad({{{a[0], a[1], 0.0}, {b[0], b[1], 0.0}, {b[0], b[1], lz}, {a[0], a[1], lz}}}, index, plate->state);
      for (const double z : {0.0, lz}) {
        add_quad({{{a[0], back, z}, {b[0], back, z}, {b[0], b[1], z}, {a[0], a[1], z}}}, index, plate->state);
      }
    }
    ++index;
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(quads);
  poly->GetCellData()->AddArray(plate_index);
  poly->GetCellData()->AddArray(force);
  poly->GetCellData()->AddArray(velocity);
  return poly;
}

void WriteVtkXml(vtkDataObject* data, const std::string& path, VtkDataMode mode) {
  const std::string tmp = path + ".tmp";
  vtkSmartPointer<vtkXMLWriter> writer;
  if (vtkUnstructuredGrid::SafeDownCast(data) != nullptr) writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  else writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputDataObject(data);
  writer->SetFileName(tmp.c_str());
  // Inline binary by default: ParaView 5.11 (Debian 12) fails to parse any appended section, raw or
  // base64, once its expat defers reparsing (bookworm's security updates); bench/vtk_data_modes.sh
  // measures what each mode costs and which ones ParaView reads.
  if (mode == VtkDataMode::kAppended) {
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();  // raw bytes, not base64
  } else {
    writer->SetDataModeToBinary();
  }
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();
  if (writer->Write() != 1) throw std::runtime_error("VTK: cannot write " + tmp);
  fs::rename(tmp, path);
}

}  // namespace gouge::dem
