// VTK files of a snapshot read back through VTK's own XML readers: every array equal to what was
// written; contact lines across a periodic boundary stay short; .pvd collections round-trip; a resumed
// VTK writer keeps exactly the snapshots up to the restart time.
#include <gtest/gtest.h>

#include <unistd.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/input_error.h"
#include "dem/writers/vtk_writer.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;
namespace f = vtk_fields;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Three grains in a 1 mm periodic box: 0 and 1 touch across the x boundary, 2 touches the bottom plate.
Snapshot Sample() {
  Snapshot s;
  s.step = 4242;
  s.time = 0.125;
  s.strain = 0.0625;
  s.lx = 1e-3;
  s.lz = 1e-3;
  auto& p = s.particles;
  p.id = {7, 8, 9};
  p.x.resize(3, 3);
  p.x.col(0) << 0.02e-3, 0.5e-3, 0.5e-3;
  p.x.col(1) << 0.96e-3, 0.5e-3, 0.5e-3;
  p.x.col(2) << 0.5e-3, 0.12e-3, 0.3e-3;
  for (auto* m : {&p.v, &p.w, &p.theta}) m->setRandom(3, 3);
  p.unwrapped_x = p.x;
  p.radius = {0.03e-3, 0.03e-3, 0.1e-3};
  p.mass = {1, 1, 2};
  p.inertia = {1, 1, 2};
  auto& c = s.contacts;
  c.p = {0, 2};
  c.q = {1, -1};
  c.partner = {PartnerKind::kParticle, PartnerKind::kBottomPlate};
  c.force.resize(3, 2);
  c.force.col(0) << 3.0, 0.5, -0.25;   // normal along -x (the branch), plus a tangential part
  c.force.col(1) << 0.125, 2.0, 0.0;   // plate below: normal along +y
  c.moment.setRandom(3, 2);
  c.branch.resize(3, 2);
  c.branch.col(0) << -0.06e-3, 0.0, 0.0;  // minimum image: grain 1 sits at x = -0.04 mm seen from 0
  c.branch.col(1) << 0.0, -0.1e-3, 0.0;
  c.point = c.branch;
  c.normal_force = {3.0, 2.0};
  c.sliding = {1, 0};
  c.rolling_at_cap = {0, 1};
  return s;
}

template <class Reader>
vtkSmartPointer<vtkDataSet> Read(const fs::path& path) {
  auto reader = vtkSmartPointer<Reader>::New();
  reader->SetFileName(path.c_str());
  reader->Update();
  return vtkSmartPointer<vtkDataSet>(reader->GetOutput());
}

void ExpectVectors(vtkDataArray* a, const Eigen::Matrix3Xd& m) {
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->GetNumberOfComponents(), 3);
  ASSERT_EQ(a->GetNumberOfTuples(), m.cols());
  for (int i = 0; i < m.cols(); ++i) {
    for (int d = 0; d < 3; ++d) EXPECT_EQ(a->GetComponent(i, d), m(d, i)) << a->GetName() << " " << i << " " << d;
  }
}

TEST(VtkFiles, ParticlesRoundTripExactly) {
  const fs::path dir = TempDir("gouge_vtk_particles");
  const Snapshot s = Sample();
  WriteVtkXml(ParticlesDataSet(s, {0.1e-3, 0.03e-3}), (dir / "p.vtu").string());
  EXPECT_FALSE(fs::exists(dir / "p.vtu.tmp"));
  auto grid = Read<vtkXMLUnstructuredGridReader>(dir / "p.vtu");
  ASSERT_EQ(grid->GetNumberOfPoints(), 3);
  EXPECT_EQ(grid->GetNumberOfCells(), 3);
  for (int i = 0; i < 3; ++i) {
    double x[3];
    grid->GetPoint(i, x);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(x[d], s.particles.x(d, i));
  }
  vtkPointData* pd = grid->GetPointData();
  ExpectVectors(pd->GetArray(f::kVelocity), s.particles.v);
  ExpectVectors(pd->GetArray(f::kAngularVelocity), s.particles.w);
  ExpectVectors(pd->GetArray(f::kRotation), s.particles.theta);
  const std::vector<double> expect_contacts = {1, 1, 1}, expect_rolling = {0, 0, 1}, expect_sliding = {1, 1, 0};
  const std::vector<double> expect_class = {1, 1, 0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(pd->GetArray(f::kRadius)->GetComponent(i, 0), s.particles.radius[i]);
    EXPECT_EQ(pd->GetArray(f::kId)->GetComponent(i, 0), static_cast<double>(s.particles.id[i]));
    EXPECT_EQ(pd->GetArray(f::kSizeClass)->GetComponent(i, 0), expect_class[i]);
    EXPECT_EQ(pd->GetArray(f::kContacts)->GetComponent(i, 0), expect_contacts[i]);
    EXPECT_EQ(pd->GetArray(f::kRollingFraction)->GetComponent(i, 0), expect_rolling[i]);
    EXPECT_EQ(pd->GetArray(f::kSlidingFraction)->GetComponent(i, 0), expect_sliding[i]);
  }
  EXPECT_EQ(grid->GetFieldData()->GetArray("TimeValue")->GetComponent(0, 0), s.time);
  EXPECT_EQ(grid->GetFieldData()->GetArray("step")->GetComponent(0, 0), static_cast<double>(s.step));
  fs::remove_all(dir);
}

// The layout of the arrays: inline base64 by default (what Debian 12's ParaView 5.11 reads), the raw
// appended section on request; both zlib-compressed and read back to the same numbers.
TEST(VtkFiles, DataModeInlineBinaryByDefaultAppendedOnRequest) {
  const fs::path dir = TempDir("gouge_vtk_modes");
  const Snapshot s = Sample();
  WriteVtkXml(ParticlesDataSet(s, {0.1e-3, 0.03e-3}), (dir / "binary.vtu").string());
  WriteVtkXml(ParticlesDataSet(s, {0.1e-3, 0.03e-3}), (dir / "appended.vtu").string(), VtkDataMode::kAppended);
  std::ifstream bin(dir / "binary.vtu"), app(dir / "appended.vtu", std::ios::binary);
  const std::string binary((std::istreambuf_iterator<char>(bin)), {}), appended((std::istreambuf_iterator<char>(app)), {});
  EXPECT_EQ(binary.find("<AppendedData"), std::string::npos);
  EXPECT_NE(binary.find("format=\"binary\""), std::string::npos);
  EXPECT_NE(binary.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(appended.find("<AppendedData encoding=\"raw\">"), std::string::npos);
  EXPECT_NE(appended.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  for (const char* name : {"binary.vtu", "appended.vtu"}) {
    auto grid = Read<vtkXMLUnstructuredGridReader>(dir / name);
    ASSERT_EQ(grid->GetNumberOfPoints(), 3) << name;
    ExpectVectors(grid->GetPointData()->GetArray(f::kAngularVelocity), s.particles.w);
  }
  fs::remove_all(dir);
}

TEST(VtkFiles, ContactLinesRoundTripAndDoNotSpanTheBox) {
  const fs::path dir = TempDir("gouge_vtk_contacts");
  const Snapshot s = Sample();
  WriteVtkXml(ContactsDataSet(s), (dir / "c.vtp").string());
  auto poly = Read<vtkXMLPolyDataReader>(dir / "c.vtp");
  ASSERT_EQ(poly->GetNumberOfCells(), 2);
  for (int k = 0; k < 2; ++k) {
    vtkCell* line = poly->GetCell(k);
    ASSERT_EQ(line->GetNumberOfPoints(), 2);
    double a[3], b[3];
    poly->GetPoint(line->GetPointId(0), a);
    poly->GetPoint(line->GetPointId(1), b);
    const Eigen::Vector3d pa(a[0], a[1], a[2]), pb(b[0], b[1], b[2]);
    EXPECT_EQ(pa, Eigen::Vector3d(s.particles.x.col(s.contacts.p[k])));
    EXPECT_NEAR((pb - pa - s.contacts.branch.col(k)).norm(), 0.0, 1e-18);
  }
  // the periodic pair: 0.06 mm long (the sum of the radii), not the 0.94 mm between the wrapped centres
  double a[3], b[3];
  poly->GetPoint(poly->GetCell(0)->GetPointId(0), a);
  poly->GetPoint(poly->GetCell(0)->GetPointId(1), b);
  EXPECT_NEAR(std::abs(b[0] - a[0]), 0.06e-3, 1e-15);
  vtkCellData* cd = poly->GetCellData();
  // contact 0: force (3, 0.5, -0.25) with normal along x -> tangential (0, 0.5, -0.25)
  EXPECT_NEAR(cd->GetArray(f::kTangentialForce)->GetComponent(0, 0), 0.0, 1e-15);
  EXPECT_EQ(cd->GetArray(f::kTangentialForce)->GetComponent(0, 1), 0.5);
  EXPECT_EQ(cd->GetArray(f::kTangentialForce)->GetComponent(0, 2), -0.25);
  EXPECT_EQ(cd->GetArray(f::kTangentialForce)->GetComponent(1, 0), 0.125);
  EXPECT_NEAR(cd->GetArray(f::kTangentialForce)->GetComponent(1, 1), 0.0, 1e-15);
  ExpectVectors(cd->GetArray(f::kRollingMoment), s.contacts.moment);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(cd->GetArray(f::kNormalForce)->GetComponent(k, 0), s.contacts.normal_force[k]);
    EXPECT_EQ(cd->GetArray(f::kSliding)->GetComponent(k, 0), s.contacts.sliding[k]);
    EXPECT_EQ(cd->GetArray(f::kRollingAtCap)->GetComponent(k, 0), s.contacts.rolling_at_cap[k]);
    EXPECT_EQ(cd->GetArray(f::kPartner)->GetComponent(k, 0), static_cast<double>(s.contacts.partner[k]));
  }
  fs::remove_all(dir);
}

TEST(VtkFiles, PlatesFollowTheSawtoothAndCarryTheirForces) {
  const fs::path dir = TempDir("gouge_vtk_plates");
  const double lx = 1e-3, lz = 0.5e-3, width = 0.25e-3, height = 0.2e-3;
  const PlateSurface bottom_surface(Roughness::kSawtooth, lx, width, height, true);
  const PlateSurface top_surface(Roughness::kSawtooth, lx, width, height, false);
  PlateView bottom{&bottom_surface, {}}, top{&top_surface, {}};
  bottom.state.base_y = 0.0;
  bottom.state.x_offset = 0.1e-3;  // shifted by 0.4 of a tooth
  bottom.state.force = Eigen::Vector3d(1.5, -20.0, 0.0);
  top.state.base_y = 2e-3;
  top.state.force = Eigen::Vector3d(-1.5, 20.0, 0.0);
  top.state.velocity = Eigen::Vector3d(0.0, 1e-5, 0.0);
  WriteVtkXml(PlatesDataSet(bottom, top, lx, lz), (dir / "pl.vtp").string());
  auto poly = Read<vtkXMLPolyDataReader>(dir / "pl.vtp");
  ASSERT_GT(poly->GetNumberOfCells(), 0);
  vtkDataArray* plate = poly->GetCellData()->GetArray(f::kPlate);
  vtkDataArray* force = poly->GetCellData()->GetArray(f::kPlateForce);
  vtkDataArray* velocity = poly->GetCellData()->GetArray(f::kPlateVelocity);
  ASSERT_NE(plate, nullptr);
  double bottom_max_y = -1.0, top_min_y = 1.0;
  for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
    const PlateView& view = plate->GetComponent(c, 0) == 0 ? bottom : top;
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(force->GetComponent(c, d), view.state.force[d]);
      EXPECT_EQ(velocity->GetComponent(c, d), view.state.velocity[d]);
    }
    vtkCell* cell = poly->GetCell(c);
    for (vtkIdType k = 0; k < cell->GetNumberOfPoints(); ++k) {
      double x[3];
      poly->GetPoint(cell->GetPointId(k), x);
      EXPECT_GE(x[0], 0.0);
      EXPECT_LE(x[0], lx);
      if (plate->GetComponent(c, 0) == 0) bottom_max_y = std::max(bottom_max_y, x[1]);
      else top_min_y = std::min(top_min_y, x[1]);
    }
  }
  EXPECT_NEAR(bottom_max_y, height, 1e-15);  // tips of the bottom teeth
  EXPECT_NEAR(top_min_y, 2e-3 - height, 1e-15);
  fs::remove_all(dir);
}

TEST(VtkFiles, PvdRoundTripsAndAResumedWriterKeepsOnlyEarlierSnapshots) {
  const fs::path dir = TempDir("gouge_vtk_run");
  const PlateSurface b(Roughness::kFlat, 1e-3, 1e-3, 0.0, true), t(Roughness::kFlat, 1e-3, 1e-3, 0.0, false);
  Snapshot s = Sample();
  {
    VtkRunWriter w(dir.string(), {0.1e-3, 0.03e-3});
    for (double time : {0.5, 1.0, 1.5}) {
      s.time = time;
      w.Write(s, {&b, {}}, {&t, {}});
    }
  }
  const auto entries = ReadPvd((dir / "vtk" / "contacts.pvd").string());
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[1].time, 1.0);
  EXPECT_EQ(entries[2].file, "contacts_000002.vtp");
  std::ofstream(dir / "vtk" / "particles_000003.vtu.tmp") << "cut by a kill";
  {
    VtkRunWriter w(dir.string(), {0.1e-3}, true, 1.0);
    EXPECT_EQ(w.snapshots(), 2);
    s.time = 1.25;
    EXPECT_EQ(w.Write(s, {&b, {}}, {&t, {}}), 2);
  }
  for (const char* kind : {"particles", "contacts", "plates"}) {
    const auto e = ReadPvd((dir / "vtk" / (std::string(kind) + ".pvd")).string());
    ASSERT_EQ(e.size(), 3u) << kind;
    EXPECT_EQ(e[2].time, 1.25);
  }
  EXPECT_FALSE(fs::exists(dir / "vtk" / "particles_000003.vtu.tmp"));
  EXPECT_TRUE(fs::exists(dir / "vtk" / "plates_000002.vtp"));
  std::ofstream(dir / "vtk" / "broken.pvd") << "<VTKFile>\n<DataSet timestep=\"1\" file=\"x.vtu\"/>\n";
  EXPECT_THROW(ReadPvd((dir / "vtk" / "broken.pvd").string()), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gouge::dem
