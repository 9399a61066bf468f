#include "dem/restart.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "common/input_error.h"

namespace gouge::dem {

namespace {

constexpr char kMagic[8] = {'G', 'O', 'U', 'G', 'E', 'R', 'S', 'T'};
constexpr std::uint32_t kVersion = 4;  // 3: inv_inertia_eff (time.rotation = "stable"); 4: inv_mass_eff, mass_scaling_work

class Writer {
 public:
  explicit Writer(std::ofstream& out) : out_(out) {}
  template <class T>
  void Pod(const T& v) { out_.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <class T>
  void Vec(const std::vector<T>& v) {
    Pod<std::uint64_t>(v.size());
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void Mat(const Eigen::Matrix3Xd& m) {
    Pod<std::uint64_t>(static_cast<std::uint64_t>(m.cols()));
    out_.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(m.size() * sizeof(double)));
  }
  void V3(const Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) Pod(v[k]); }

 private:
  std::ofstream& out_;
};

class Reader {
 public:
  Reader(std::ifstream& in, const std::string& path) : in_(in), path_(path) {}
  template <class T>
  void Pod(T& v) {
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    Check();
  }
  template <class T>
  void Vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    Pod(n);
    if (n > (1ULL << 34)) Fail("corrupt length");
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    Check();
  }
  void Mat(Eigen::Matrix3Xd& m) {
    std::uint64_t n = 0;
    Pod(n);
    if (n > (1ULL << 32)) Fail("corrupt length");
    m.resize(3, static_cast<Eigen::Index>(n));
    in_.read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(m.size() * sizeof(double)));
    Check();
  }
  void V3(Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) Pod(v[k]); }
  [[noreturn]] void Fail(const std::string& why) {
    throw InputError(path_, "restart", "", "not a usable restart file: " + why);
  }

 private:
  void Check() {
    if (!in_) Fail("truncated");
  }
  std::ifstream& in_;
  std::string path_;
};

void Plate(Writer& w, const PlateState& p) {
  w.Pod(p.base_y);
  w.Pod(p.x_offset);
  w.V3(p.velocity);
  w.V3(p.force);
}
void Plate(Reader& r, PlateState& p) {
  r.Pod(p.base_y);
  r.Pod(p.x_offset);
  r.V3(p.velocity);
  r.V3(p.force);
}

template <class IO, class P>
void Progress(IO& io, P& p) {
  io.Pod(p.stage);
  io.Pod(p.stage_started);
  io.Pod(p.stage_start_step);
  io.Pod(p.strain);
  io.Pod(p.stage_strain);
  io.Pod(p.next_output);
  io.Pod(p.next_snapshot);
  io.Pod(p.next_vtk);
  io.Pod(p.top_sum);
  io.Pod(p.bottom_sum);
  io.Pod(p.sum_steps);
  io.Pod(p.settle_count);
  io.Pod(p.settle_errors);
  io.Pod(p.settle_heights);
  io.Pod(p.final_rms_velocity);
  io.Pod(p.wall_seconds);
  io.Pod(p.stage_wall_seconds);
  io.Pod(p.scene_hash);
  io.Vec(p.finished);
}

// The fixed part of the file: magic, version, the step (so that the newest restart can be chosen
// without reading the state) and the run progress.
void Header(Reader& r, const std::string& path, std::int64_t& step, RunProgress& progress, std::ifstream& in) {
  char magic[8];
  in.read(magic, sizeof(magic));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) r.Fail("wrong magic");
  std::uint32_t version = 0;
  r.Pod(version);
  if (version != kVersion) r.Fail("version " + std::to_string(version) + ", this gouge reads " + std::to_string(kVersion));
  r.Pod(step);
  Progress(r, progress);
}

// The plate slots are stored per near grain (PlateContactSlots); files of the older layout hold them
// for every grain and are converted here (the same contacts, the same numbers).
void PlateSlotsOfNearGrains(Reader& r, int n, const std::vector<int>& near, PlateContactSlots& slots) {
  constexpr std::size_t k = PlateContactSlots::kSlots;
  const std::size_t stored = slots.key.size() / k;
  if (slots.key.size() % k != 0 || (stored > 0 && slots.history.size() % (stored * k) != 0)) {
    r.Fail("plate contact slots of inconsistent sizes");
  }
  if (stored == near.size()) return;
  if (stored != static_cast<std::size_t>(n)) r.Fail("plate contact slots for neither every grain nor the near ones");
  for (int i : near) {
    if (i < 0 || i >= n) r.Fail("near-plate grain index out of range");
  }
  const int h = stored > 0 ? static_cast<int>(slots.history.size() / (stored * k)) : 0;
  PlateContactSlots per_grain = std::move(slots);
  slots.Resize(static_cast<int>(near.size()), h);
  for (int q = 0; q < static_cast<int>(near.size()); ++q) slots.Take(per_grain, near[q], q, h);
}

}  // namespace

std::uint64_t HashText(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

void WriteRestart(const std::string& path, const EngineState& s, const RunProgress& progress) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    Writer w(out);
    out.write(kMagic, sizeof(kMagic));
    w.Pod(kVersion);
    w.Pod(s.step);
    Progress(w, progress);
    const Particles& p = s.particles;
    for (const auto* m : {&p.x, &p.v, &p.w, &p.f, &p.t, &p.theta}) w.Mat(*m);
    w.Vec(p.image_x);
    w.Vec(p.image_z);
    w.Vec(p.r);
    w.Vec(p.m);
    w.Vec(p.inv_m);
    w.Vec(p.inertia);
    w.Vec(p.inv_inertia);
    w.Vec(p.id);
    w.Vec(p.size_class);
    w.Pod(s.box.lx);
    w.Pod(s.box.lz);
    Plate(w, s.bottom);
    Plate(w, s.top);
    w.Vec(s.list.offsets());
    w.Vec(s.list.partners());
    w.Vec(s.list.history());
    w.Pod(s.list.history_size());
    w.Pod(s.list.skin());
    w.Mat(s.list.x_at_build());
    w.Pod(s.list.builds());
    w.Vec(s.near_plates);
    w.Vec(s.plate_slots.key);
    w.Vec(s.plate_slots.history);
    w.Pod(s.top_base_at_build);
    w.Pod(s.step);
    w.Pod(s.time);
    w.Pod(s.dissipation);
    w.Pod(s.plate_work);
    w.Pod(s.servo_integral);
    w.Vec(s.inv_inertia_eff);
    w.Vec(s.inv_mass_eff);
    w.Pod(s.mass_scaling_work);
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

void ReadRestart(const std::string& path, std::uint64_t expected_scene_hash, EngineState& s,
                 RunProgress& progress) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "restart", "", "cannot be read");
  Reader r(in, path);
  std::int64_t header_step = 0;
  Header(r, path, header_step, progress, in);
  if (progress.scene_hash != expected_scene_hash) {
    throw InputError(path, "restart", "", "written for another scene (the resolved scene differs); "
                                          "resume only with the scene.toml of the same run folder");
  }
  Particles& p = s.particles;
  for (auto* m : {&p.x, &p.v, &p.w, &p.f, &p.t, &p.theta}) r.Mat(*m);
  r.Vec(p.image_x);
  r.Vec(p.image_z);
  r.Vec(p.r);
  r.Vec(p.m);
  r.Vec(p.inv_m);
  r.Vec(p.inertia);
  r.Vec(p.inv_inertia);
  r.Vec(p.id);
  r.Vec(p.size_class);
  r.Pod(s.box.lx);
  r.Pod(s.box.lz);
  Plate(r, s.bottom);
  Plate(r, s.top);
  std::vector<int> offsets, partners;
  std::vector<double> history;
  int history_size = 0;
  double skin = 0.0;
  Eigen::Matrix3Xd x_at_build;
  std::int64_t builds = 0;
  r.Vec(offsets);
  r.Vec(partners);
  r.Vec(history);
  r.Pod(history_size);
  r.Pod(skin);
  r.Mat(x_at_build);
  r.Pod(builds);
  s.list.Restore(std::move(offsets), std::move(partners), std::move(history), history_size, skin, x_at_build, builds);
  r.Vec(s.near_plates);
  r.Vec(s.plate_slots.key);
  r.Vec(s.plate_slots.history);
  PlateSlotsOfNearGrains(r, p.size(), s.near_plates, s.plate_slots);
  r.Pod(s.top_base_at_build);
  r.Pod(s.step);
  r.Pod(s.time);
  r.Pod(s.dissipation);
  r.Pod(s.plate_work);
  r.Pod(s.servo_integral);
  r.Vec(s.inv_inertia_eff);
  r.Vec(s.inv_mass_eff);
  r.Pod(s.mass_scaling_work);
  if (s.step != header_step) r.Fail("step in the header and in the state differ");
  char end = 0;
  if (in.read(&end, 1)) r.Fail("trailing bytes");
}

void ReadRestartHeader(const std::string& path, std::int64_t& step, RunProgress& progress) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "restart", "", "cannot be read");
  Reader r(in, path);
  Header(r, path, step, progress, in);
}

}  // namespace gouge::dem
