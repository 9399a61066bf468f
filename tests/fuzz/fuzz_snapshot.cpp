// libFuzzer target for the snapshot reader (dem/writers/run_h5.cpp, what `gouge homogenize` reads from
// a run folder's snapshots/): a snapshot file that HDF5 can open but whose contents are damaged or made
// by hand must either be refused with an InputError or give a snapshot that homogenize can coarse-grain
// (its profile is computed). Anything else (another exception escaping, a crash, an ASan/UBSan report,
// a hang) is a bug.
// The input is not the file's bytes (those would test the HDF5 library, whose own checksums and
// parser are not gouge's): it describes a snapshot, arrays of any lengths and values, some of them
// hostile (NaN, inf, 0, negative, huge, indices out of range), written with gouge's own writer and then
// damaged with HDF5 (a dataset or attribute deleted, a dataset replaced by one of another type or
// shape). Built with clang++ by tests/fuzz/CMakeLists.txt.
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <string>
#include <typeinfo>
#include <vector>

#include "common/input_error.h"
#include "dem/run_identity.h"
#include "dem/writers/run_h5.h"
#include "homogenize/profiles.h"

namespace {

namespace fs = std::filesystem;
std::string base_dir;
int case_number = 0;
// which kinds of damage this input may do (so that a good share of the inputs reach homogenize whole)
bool hostile_values = false, hostile_lengths = false;

double Hostile(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return 0.0;
    case 3: return -1.0;
    case 4: return 1e308;
    case 5: return 5e-324;
    case 6: return -1e-3;
    default: return in.ConsumeFloatingPoint<double>();
  }
}

// a value in [lo, hi], or now and then a hostile one
double Value(FuzzedDataProvider& in, double lo, double hi) {
  if (hostile_values && in.ConsumeIntegralInRange<int>(0, 63) == 0) return Hostile(in);
  return in.ConsumeFloatingPointInRange<double>(lo, hi);
}

// a length: mostly `n`, now and then one off or another count
std::size_t Length(FuzzedDataProvider& in, std::size_t n) {
  if (!hostile_lengths) return n;
  switch (in.ConsumeIntegralInRange<int>(0, 31)) {
    case 0: return n + 1;
    case 1: return n > 0 ? n - 1 : 0;
    case 2: return in.ConsumeIntegralInRange<std::size_t>(0, 80);
    default: return n;
  }
}

void Fill(FuzzedDataProvider& in, Eigen::Matrix3Xd& m, std::size_t cols, double lo, double hi) {
  m.resize(3, static_cast<Eigen::Index>(cols));
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (int k = 0; k < 3; ++k) m(k, j) = Value(in, lo, hi);
  }
}
void Fill(FuzzedDataProvider& in, std::vector<double>& v, std::size_t n, double lo, double hi) {
  v.resize(n);
  for (double& x : v) x = Value(in, lo, hi);
}

gouge::dem::Snapshot MakeSnapshot(FuzzedDataProvider& in) {
  gouge::dem::Snapshot s;
  s.step = in.ConsumeIntegral<std::int64_t>();
  s.stage = in.ConsumeIntegralInRange<int>(-1, 3);
  s.time = Value(in, 0.0, 10.0);
  s.strain = Value(in, 0.0, 5.0);
  s.lx = Value(in, 1e-4, 1e-2);
  s.lz = Value(in, 1e-4, 1e-2);
  s.y_bottom = Value(in, -1e-3, 1e-3);
  s.y_top = Value(in, 1e-3, 1e-2);
  for (Eigen::Vector3d* v : {&s.bottom_plate_velocity, &s.top_plate_velocity, &s.bottom_plate_force, &s.top_plate_force}) {
    for (int k = 0; k < 3; ++k) (*v)[k] = Value(in, -1.0, 1.0);
  }
  const std::size_t n = in.ConsumeIntegralInRange<std::size_t>(0, 48);
  auto& p = s.particles;
  p.id.resize(Length(in, n));
  for (std::size_t i = 0; i < p.id.size(); ++i) p.id[i] = static_cast<std::int64_t>(i);
  Fill(in, p.radius, n, 5e-5, 5e-4);
  Fill(in, p.x, Length(in, n), 0.0, 1e-2);
  Fill(in, p.v, Length(in, n), -1.0, 1.0);
  Fill(in, p.w, Length(in, n), -100.0, 100.0);
  Fill(in, p.theta, Length(in, n), -10.0, 10.0);
  Fill(in, p.unwrapped_x, Length(in, n), -1e-2, 2e-2);
  Fill(in, p.mass, Length(in, n), 1e-9, 1e-3);
  Fill(in, p.inertia, Length(in, n), 1e-18, 1e-9);
  const std::size_t m = n == 0 && !hostile_values ? 0 : in.ConsumeIntegralInRange<std::size_t>(0, 96);
  auto& c = s.contacts;
  c.p.resize(m);
  c.q.resize(Length(in, m));
  c.partner.resize(Length(in, m));
  const int last = static_cast<int>(n) - 1, top = hostile_values ? last + 2 : last;
  const int bottom = hostile_values ? -1 : 0;
  for (auto& i : c.p) i = in.ConsumeIntegralInRange<int>(bottom, top);
  for (std::size_t k = 0; k < c.partner.size(); ++k) {
    const bool bad = hostile_values && in.ConsumeIntegralInRange<int>(0, 31) == 0;
    c.partner[k] = static_cast<gouge::dem::PartnerKind>(bad ? 3 : in.ConsumeIntegralInRange<int>(0, 2));
  }
  for (std::size_t k = 0; k < c.q.size(); ++k) {
    const bool plate = k < c.partner.size() && c.partner[k] != gouge::dem::PartnerKind::kParticle;
    c.q[k] = plate ? (hostile_values && in.ConsumeIntegralInRange<int>(0, 15) == 0 ? 0 : -1)
                   : in.ConsumeIntegralInRange<int>(hostile_values ? -2 : 0, std::max(top, 0));
  }
  Fill(in, c.force, Length(in, m), -10.0, 10.0);
  Fill(in, c.moment, Length(in, m), -1e-3, 1e-3);
  Fill(in, c.point, Length(in, m), 0.0, 1e-2);
  Fill(in, c.branch, Length(in, m), -1e-3, 1e-3);
  Fill(in, c.normal_force, Length(in, m), 0.0, 10.0);
  c.sliding.assign(Length(in, m), 0);
  c.rolling_at_cap.assign(Length(in, m), 1);
  return s;
}

const char* const kObjects[] = {"particles/x", "particles/radius", "particles/id", "particles/mass",
                                "contacts/p", "contacts/q", "contacts/partner", "contacts/force",
                                "plates/top_force", "plates", "contacts"};
const char* const kAttributes[] = {"step", "time", "stage", "strain", "lx", "lz", "y_bottom", "y_top",
                                   "index", "run_id", "scene_hash"};

// Damage done to the file as a careless hand (or h5py) would do it.
void Damage(FuzzedDataProvider& in, const std::string& path) {
  const int edits = in.ConsumeIntegralInRange<int>(0, 7) < 5 ? 0 : in.ConsumeIntegralInRange<int>(1, 2);
  if (edits == 0) return;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) return;
  for (int e = 0; e < edits; ++e) {
    switch (in.ConsumeIntegralInRange<int>(0, 2)) {
      case 0:
        H5Ldelete(f, in.PickValueInArray(kObjects), H5P_DEFAULT);
        break;
      case 1:
        H5Adelete(f, in.PickValueInArray(kAttributes));
        break;
      default: {
        // a dataset replaced by one of another type and shape
        const char* name = in.PickValueInArray(kObjects);
        if (H5Lexists(f, name, H5P_DEFAULT) <= 0) break;
        H5Ldelete(f, name, H5P_DEFAULT);
        const hsize_t dims[2] = {in.ConsumeIntegralInRange<hsize_t>(0, 40), in.ConsumeIntegralInRange<hsize_t>(1, 4)};
        const hid_t space = H5Screate_simple(in.ConsumeBool() ? 2 : 1, dims, nullptr);
        const hid_t type = in.ConsumeBool() ? H5T_NATIVE_INT8 : H5T_NATIVE_FLOAT;
        const hid_t ds = H5Dcreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (ds >= 0) {
          std::vector<std::uint8_t> bytes(dims[0] * dims[1] * 4);
          for (auto& b : bytes) b = in.ConsumeIntegral<std::uint8_t>();
          H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
          H5Dclose(ds);
        }
        H5Sclose(space);
      }
    }
  }
  H5Fclose(f);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  std::string dir = (fs::temp_directory_path() / "gouge-fuzz-snapshot-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror("fuzz_snapshot: mkdtemp");
    std::abort();
  }
  base_dir = dir;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const int mode = in.ConsumeIntegralInRange<int>(0, 3);
  hostile_values = (mode & 1) != 0;
  hostile_lengths = (mode & 2) != 0;
  const std::uint64_t run_id = in.ConsumeBool() ? 0x1234 : in.ConsumeIntegral<std::uint64_t>();
  const std::string dir = (fs::path(base_dir) / ("run" + std::to_string(case_number++ % 2))).string();
  std::error_code ec;
  fs::remove_all(dir, ec);
  const gouge::dem::Snapshot written = MakeSnapshot(in);
  {
    gouge::dem::RunH5Writer writer(dir, "[scene]\n", "fuzz", false, run_id);
    writer.WriteSnapshot(written);
  }
  Damage(in, (fs::path(dir) / "snapshots" / "000000.h5").string());
  try {
    const gouge::dem::Snapshot s = gouge::dem::ReadSnapshot(dir, "000000");
    gouge::dem::CheckSnapshotIdentity(dir, "000000", s, 0x1234, gouge::dem::HashText("[scene]\n"));
    // what homogenize does with every snapshot: its default grid and profile (a grid of many points,
    // from grains far smaller than the gap, is homogenize's cost, not a fault of the reader)
    if (s.particles.size() > 0) {
      const gouge::homogenize::CgOptions options;
      const double width = gouge::homogenize::ResolveWidth(s, options);
      if ((s.y_top - s.y_bottom) / width < 2000.0) {
        const auto grid = gouge::homogenize::GridFor(s, options);
        (void)gouge::homogenize::ComputeProfile(s, options, grid);
      }
    }
  } catch (const gouge::InputError&) {
    // refused with the one-line message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_snapshot: the reader let through a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
