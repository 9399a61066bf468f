// run.h5 and snapshot files: a snapshot written and read back is the same, and the time series is
// appended with units; external links make the snapshots visible inside run.h5.
#include <gtest/gtest.h>

#include <unistd.h>

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>
#include <fstream>

#include "common/input_error.h"
#include "dem/run_identity.h"
#include "dem/writers/run_h5.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

Snapshot Sample() {
  Snapshot s;
  s.step = 123456789012LL;
  s.time = 1.25;
  s.stage = 2;
  s.strain = 0.375;
  s.lx = 4e-3;
  s.lz = 2.4e-3;
  s.y_bottom = 2.5e-4;
  s.y_top = 3.1e-3;
  s.bottom_plate_velocity = Eigen::Vector3d(1e-4, 0, 0);
  s.top_plate_force = Eigen::Vector3d(-3.5, 96.0, 0.25);
  auto& p = s.particles;
  const int n = 5;
  p.id = {4, 3, 2, 1, 0};
  for (auto* m : {&p.x, &p.v, &p.w, &p.theta, &p.unwrapped_x}) m->setRandom(3, n);
  p.radius = {1e-4, 2e-4, 1.5e-4, 1e-4, 1e-4};
  p.mass = {1, 2, 3, 4, 5};
  p.inertia = {0.1, 0.2, 0.3, 0.4, 0.5};
  auto& c = s.contacts;
  c.p = {0, 1, 2};
  c.q = {1, -1, -1};
  c.partner = {PartnerKind::kParticle, PartnerKind::kBottomPlate, PartnerKind::kTopPlate};
  for (auto* m : {&c.force, &c.moment, &c.point, &c.branch}) m->setRandom(3, 3);
  c.normal_force = {1.0, 2.0, 3.0};
  c.sliding = {0, 1, 0};
  c.rolling_at_cap = {1, 0, 0};
  return s;
}

TEST(RunH5, SnapshotRoundTripIsExact) {
  const fs::path dir = fs::temp_directory_path() / ("gouge_h5_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Snapshot a = Sample();
  {
    RunH5Writer w(dir.string(), "[scene]\nname = \"x\"\n", "gouge run test", false);
    TimeseriesRow row;
    row.step = 10;
    row.mu = 0.5;
    w.AppendTimeseries(row);
    w.AppendTimeseries(row);
    EXPECT_EQ(w.WriteSnapshot(a), 0);
    EXPECT_EQ(w.WriteSnapshot(a), 1);
  }
  EXPECT_EQ(ListSnapshots(dir.string()), (std::vector<std::string>{"000000", "000001"}));
  const Snapshot b = ReadSnapshot(dir.string(), "000001");
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.time, a.time);
  EXPECT_EQ(b.stage, a.stage);
  EXPECT_EQ(b.strain, a.strain);
  EXPECT_EQ(b.y_top, a.y_top);
  EXPECT_EQ(b.top_plate_force, a.top_plate_force);
  EXPECT_EQ(b.bottom_plate_velocity, a.bottom_plate_velocity);
  EXPECT_EQ(b.particles.id, a.particles.id);
  EXPECT_EQ(b.particles.x, a.particles.x);
  EXPECT_EQ(b.particles.theta, a.particles.theta);
  EXPECT_EQ(b.particles.unwrapped_x, a.particles.unwrapped_x);
  EXPECT_EQ(b.particles.inertia, a.particles.inertia);
  EXPECT_EQ(b.contacts.p, a.contacts.p);
  EXPECT_EQ(b.contacts.q, a.contacts.q);
  EXPECT_EQ(b.contacts.partner, a.contacts.partner);
  EXPECT_EQ(b.contacts.force, a.contacts.force);
  EXPECT_EQ(b.contacts.branch, a.contacts.branch);
  EXPECT_EQ(b.contacts.sliding, a.contacts.sliding);
  EXPECT_EQ(b.contacts.rolling_at_cap, a.contacts.rolling_at_cap);
  fs::remove_all(dir);
}

TEST(RunH5, UnreadableSnapshotIsASceneError) {
  const fs::path dir = fs::temp_directory_path() / ("gouge_h5_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir / "snapshots");
  std::ofstream(dir / "snapshots" / "000000.h5") << "not hdf5";
  EXPECT_THROW(ReadSnapshot(dir.string(), "000000"), InputError);
  fs::remove_all(dir);
}

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gouge_h5_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(RunH5, SnapshotsCarryTheRunIdentityAndTheirPlace) {
  const fs::path dir = Fresh("identity");
  const std::string scene = "[scene]\nname = \"x\"\n";
  {
    RunH5Writer w(dir.string(), scene, "gouge run test", false, 0xabcdef);
    w.WriteSnapshot(Sample());
    w.WriteSnapshot(Sample());
  }
  const Snapshot b = ReadSnapshot(dir.string(), "000001");
  EXPECT_EQ(b.index, 1);
  EXPECT_EQ(b.run_id, 0xabcdefu);
  EXPECT_EQ(b.scene_hash, HashText(scene));
  EXPECT_NO_THROW(CheckSnapshotIdentity(dir.string(), "000001", b, 0xabcdef, HashText(scene)));
  EXPECT_NE(ErrorOf([&] { CheckSnapshotIdentity(dir.string(), "000001", b, 0x123, HashText(scene)); })
                .find("000001.h5: run_id = 0000000000abcdef: a snapshot of this folder's run 0000000000000123"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { CheckSnapshotIdentity(dir.string(), "000001", b, 0xabcdef, HashText(scene + "#")); })
                .find("scene_hash"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { CheckSnapshotIdentity(dir.string(), "000002", b, 0xabcdef, HashText(scene)); })
                .find("index = 1: 2 here (the run wrote this snapshot as 000001.h5"),
            std::string::npos);
  // a snapshot of an older gouge records no identity: nothing to compare
  Snapshot old = b;
  old.run_id = old.scene_hash = 0;
  old.index = -1;
  EXPECT_NO_THROW(CheckSnapshotIdentity(dir.string(), "000007", old, 0x123, HashText(scene)));
  fs::remove_all(dir);
}

TEST(RunH5, ResumeRefusesARunH5OrSnapshotOfAnotherRun) {
  const fs::path a = Fresh("run_a"), b = Fresh("run_b");
  {
    RunH5Writer wa(a.string(), "[scene]\n", "a", false, 1);
    wa.WriteSnapshot(Sample());
    wa.WriteSnapshot(Sample());
    RunH5Writer wb(b.string(), "[scene]\n", "b", false, 2);
    wb.WriteSnapshot(Sample());
  }
  fs::copy_file(a / "snapshots" / "000001.h5", b / "snapshots" / "000001.h5");
  {
    RunH5Writer wb(b.string(), "[scene]\n", "b", true, 2);
    EXPECT_NE(ErrorOf([&] { wb.TruncateAfterStep(Sample().step); }).find("copied in from another run folder"),
              std::string::npos);
  }
  fs::copy_file(a / "run.h5", b / "run.h5", fs::copy_options::overwrite_existing);
  EXPECT_NE(ErrorOf([&] { RunH5Writer wb(b.string(), "[scene]\n", "b", true, 2); }).find("copied from another run folder"),
            std::string::npos);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(RunH5, SnapshotWhoseContentsDoNotFitIsRefused) {
  struct Case {
    const char* says;
    std::function<void(Snapshot&)> damage;
  };
  const std::vector<Case> cases = {
      {"contacts/p = 7: a grain of the snapshot (an index below 5)", [](Snapshot& s) { s.contacts.p[0] = 7; }},
      {"contacts/q = -1: a grain of the snapshot", [](Snapshot& s) { s.contacts.q[0] = -1; }},
      {"contacts/q = 3: -1 for a plate contact", [](Snapshot& s) { s.contacts.q[1] = 3; }},
      {"particles/mass = 4 entries: one per grain (5)", [](Snapshot& s) { s.particles.mass.pop_back(); }},
      {"contacts/force = 2 entries: one per contact (3)", [](Snapshot& s) { s.contacts.force.conservativeResize(3, 2); }},
      {"particles/radius = nan", [](Snapshot& s) { s.particles.radius[2] = std::nan(""); }},
      {"particles/radius = 0: finite and > 0", [](Snapshot& s) { s.particles.radius[2] = 0.0; }},
      {"x: finite values only", [](Snapshot& s) { s.particles.x(1, 3) = INFINITY; }},
      {"lx = -0.004", [](Snapshot& s) { s.lx = -4e-3; }},
      {"y_top = 0.0001: above y_bottom", [](Snapshot& s) { s.y_top = 1e-4; }},
  };
  for (const Case& c : cases) {
    const fs::path dir = Fresh("contents");
    Snapshot s = Sample();
    c.damage(s);
    {
      RunH5Writer w(dir.string(), "", "", false);
      w.WriteSnapshot(s);
    }
    const std::string error = ErrorOf([&] { ReadSnapshot(dir.string(), "000000"); });
    EXPECT_NE(error.find(c.says), std::string::npos) << c.says << ": " << error;
    fs::remove_all(dir);
  }
}

TEST(RunH5, DatasetOrAttributeOfAnotherShapeIsRefused) {
  // a 1-D dataset replaced by a 2-D one, a (n, 3) one by (n, 2), an attribute by an array: each would
  // be read past the buffer of its size (found by tests/fuzz/fuzz_snapshot)
  const std::vector<std::pair<const char*, std::vector<hsize_t>>> cases = {
      {"particles/id", {5, 2}}, {"particles/x", {5, 2}}, {"contacts/p", {3, 3}}};
  for (const auto& [name, dims] : cases) {
    const fs::path dir = Fresh("shape");
    {
      RunH5Writer w(dir.string(), "", "", false);
      w.WriteSnapshot(Sample());
    }
    const std::string file = (dir / "snapshots" / "000000.h5").string();
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, name, H5P_DEFAULT), 0);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const std::vector<std::int64_t> data(dims[0] * dims[1], 1);
    const hid_t ds = H5Dcreate2(f, name, H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
    const std::string leaf = fs::path(name).filename().string();  // the reader names it in its group
    const std::string error = ErrorOf([&] { ReadSnapshot(dir.string(), "000000"); });
    EXPECT_NE(error.find("HDF5: " + leaf + " is not of shape (n"), std::string::npos) << name << ": " << error;
    fs::remove_all(dir);
  }
  const fs::path dir = Fresh("attribute");
  {
    RunH5Writer w(dir.string(), "", "", false);
    w.WriteSnapshot(Sample());
  }
  const std::string file = (dir / "snapshots" / "000000.h5").string();
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(H5Adelete(f, "step"), 0);
  const hsize_t n = 4;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const std::int64_t steps[4] = {1, 2, 3, 4};
  const hid_t a = H5Acreate2(f, "step", H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, steps);
  H5Aclose(a);
  H5Sclose(space);
  H5Fclose(f);
  EXPECT_NE(ErrorOf([&] { ReadSnapshot(dir.string(), "000000"); }).find("attribute step is not a single value"),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gouge::dem
