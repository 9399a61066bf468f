#include "dem/restart.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/input_error.h"

namespace gouge::dem {

namespace {

constexpr char kMagic[8] = {'G', 'O', 'U', 'G', 'E', 'R', 'S', 'T'};
// 3: inv_inertia_eff (time.rotation = "stable"); 4: inv_mass_eff, mass_scaling_work; 5: sections with a
// checksum each, the run's identity (run_id) in the progress
constexpr std::uint32_t kVersion = 5;

// The file is the magic, the version and then these sections in this order, each as tag, payload
// length (u64), FNV-1a hash of the payload (u64) and the payload: a flipped bit anywhere is found
// before a number of the state is used.
enum Section : std::uint32_t { kHead = 1, kGrains, kPlates, kList, kNear, kTail };
const char* SectionName(std::uint32_t tag) {
  switch (tag) {
    case kHead: return "header (step and run progress)";
    case kGrains: return "grains";
    case kPlates: return "box and plates";
    case kList: return "neighbour list";
    case kNear: return "plate contacts";
    case kTail: return "time, energy budget and servo";
    default: return "unknown";
  }
}

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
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
  std::ostream& out_;
};

class Reader {
 public:
  Reader(std::istream& in, const std::string& path) : in_(in), path_(path) {}
  template <class T>
  void Pod(T& v) {
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    Check();
  }
  template <class T>
  void Vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    Pod(n);
    if (n > (1ULL << 34) || n * sizeof(T) > Available()) Fail("corrupt length");
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    Check();
  }
  void Mat(Eigen::Matrix3Xd& m) {
    std::uint64_t n = 0;
    Pod(n);
    if (n > (1ULL << 32) || n * 3 * sizeof(double) > Available()) Fail("corrupt length");
    m.resize(3, static_cast<Eigen::Index>(n));
    in_.read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(m.size() * sizeof(double)));
    Check();
  }
  void V3(Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) Pod(v[k]); }
  [[noreturn]] void Fail(const std::string& why) {
    throw InputError(path_, "restart", "", "not a usable restart file: " + why +
                                               " (move it out of restart/ to resume from an earlier one, or start "
                                               "the run afresh)");
  }

 private:
  void Check() {
    if (!in_) Fail("truncated");
  }
  // bytes left to read (the payload of a section is in memory, so the count is exact)
  std::uint64_t Available() const {
    const std::streamsize n = in_.rdbuf()->in_avail();
    return n > 0 ? static_cast<std::uint64_t>(n) : 0;
  }
  std::istream& in_;
  std::string path_;
};

// One section read from the file with its hash checked; the payload's reader fails as the file's does.
class SectionIn {
 public:
  SectionIn(std::istream& file, Reader& file_reader, std::uint64_t file_left, std::uint32_t tag, const std::string& path)
      : reader_(payload_, path) {
    std::uint32_t got = 0;
    std::uint64_t length = 0, hash = 0;
    file_reader.Pod(got);
    if (got != tag) file_reader.Fail(std::string("expected the ") + SectionName(tag) + " section, found tag " + std::to_string(got));
    file_reader.Pod(length);
    file_reader.Pod(hash);
    if (length > file_left) file_reader.Fail(std::string(SectionName(tag)) + " section longer than the file");
    std::string bytes(length, '\0');
    file.read(bytes.data(), static_cast<std::streamsize>(length));
    if (!file) file_reader.Fail("truncated");
    if (HashText(bytes) != hash) {
      file_reader.Fail(std::string("the ") + SectionName(tag) + " section does not match its checksum (the file is damaged)");
    }
    payload_.str(std::move(bytes));
  }
  Reader& reader() { return reader_; }
  /// The payload must have been read to its end.
  void End() {
    if (payload_.peek() != std::char_traits<char>::eof()) reader_.Fail("bytes past the end of a section");
  }

 private:
  std::istringstream payload_;
  Reader reader_;
};

void WriteSection(std::ostream& out, std::uint32_t tag, const std::string& payload) {
  const std::uint64_t length = payload.size(), hash = HashText(payload);
  out.write(reinterpret_cast<const char*>(&tag), sizeof tag);
  out.write(reinterpret_cast<const char*>(&length), sizeof length);
  out.write(reinterpret_cast<const char*>(&hash), sizeof hash);
  out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
}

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
  io.Pod(p.run_id);
  io.Vec(p.finished);
}

// The fixed part of the file: magic, version, the step (so that the newest restart can be chosen
// without reading the state) and the run progress.
void Header(Reader& r, const std::string& path, std::int64_t& step, RunProgress& progress, std::istream& in,
            std::uint64_t file_size) {
  char magic[8];
  in.read(magic, sizeof(magic));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) r.Fail("wrong magic");
  std::uint32_t version = 0;
  r.Pod(version);
  if (version != kVersion) r.Fail("version " + std::to_string(version) + ", this gouge reads " + std::to_string(kVersion));
  SectionIn head(in, r, file_size, kHead, path);
  head.reader().Pod(step);
  Progress(head.reader(), progress);
  head.End();
}

std::uint64_t FileSize(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, "restart", "", "cannot be read");
  return n;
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

void WriteRestart(const std::string& path, const EngineState& s, const RunProgress& progress) {
  const std::string tmp = path + ".tmp";
  std::ostringstream sec[6];
  {
    Writer w(sec[0]);
    w.Pod(s.step);
    Progress(w, progress);
  }
  {
    Writer w(sec[1]);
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
  }
  {
    Writer w(sec[2]);
    w.Pod(s.box.lx);
    w.Pod(s.box.lz);
    Plate(w, s.bottom);
    Plate(w, s.top);
  }
  {
    Writer w(sec[3]);
    w.Vec(s.list.offsets());
    w.Vec(s.list.partners());
    w.Vec(s.list.history());
    w.Pod(s.list.history_size());
    w.Pod(s.list.skin());
    w.Mat(s.list.x_at_build());
    w.Pod(s.list.builds());
  }
  {
    Writer w(sec[4]);
    w.Vec(s.near_plates);
    w.Vec(s.plate_slots.key);
    w.Vec(s.plate_slots.history);
  }
  {
    Writer w(sec[5]);
    w.Pod(s.top_base_at_build);
    w.Pod(s.step);
    w.Pod(s.time);
    w.Pod(s.dissipation);
    w.Pod(s.plate_work);
    w.Pod(s.servo_integral);
    w.Vec(s.inv_inertia_eff);
    w.Vec(s.inv_mass_eff);
    w.Pod(s.mass_scaling_work);
  }
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out.write(kMagic, sizeof(kMagic));
    out.write(reinterpret_cast<const char*>(&kVersion), sizeof kVersion);
    const std::uint32_t tags[6] = {kHead, kGrains, kPlates, kList, kNear, kTail};
    for (int k = 0; k < 6; ++k) WriteSection(out, tags[k], sec[k].str());
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

void ReadRestart(const std::string& path, std::uint64_t expected_scene_hash, EngineState& s,
                 RunProgress& progress) {
  const std::uint64_t size = FileSize(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "restart", "", "cannot be read");
  Reader file(in, path);
  std::int64_t header_step = 0;
  Header(file, path, header_step, progress, in, size);
  if (progress.scene_hash != expected_scene_hash) {
    throw InputError(path, "restart", "", "written for another scene (the resolved scene differs); "
                                          "resume only with the scene.toml of the same run folder");
  }
  SectionIn grains(in, file, size, kGrains, path);
  Reader& r = grains.reader();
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
  {
    // every per-grain array has one entry per grain: the engine indexes them all by grain
    const auto n = static_cast<std::size_t>(p.x.cols());
    bool same = true;
    for (const auto* m : {&p.v, &p.w, &p.f, &p.t, &p.theta}) same = same && static_cast<std::size_t>(m->cols()) == n;
    for (std::size_t k : {p.image_x.size(), p.image_z.size(), p.r.size(), p.m.size(), p.inv_m.size(),
                          p.inertia.size(), p.inv_inertia.size(), p.id.size(), p.size_class.size()}) {
      same = same && k == n;
    }
    if (!same) r.Fail("per-grain arrays of different lengths");
  }
  grains.End();
  SectionIn plates(in, file, size, kPlates, path);
  plates.reader().Pod(s.box.lx);
  plates.reader().Pod(s.box.lz);
  Plate(plates.reader(), s.bottom);
  Plate(plates.reader(), s.top);
  plates.End();
  // the numbers the engine divides by and bins with: a box and grains of finite, positive size, the
  // grains inside the box
  if (!(s.box.lx > 0.0 && std::isfinite(s.box.lx) && s.box.lz > 0.0 && std::isfinite(s.box.lz))) {
    r.Fail("a box that is not of finite, positive size");
  }
  for (int i = 0; i < p.size(); ++i) {
    if (!(p.x(0, i) >= 0.0 && p.x(0, i) <= s.box.lx && p.x(2, i) >= 0.0 && p.x(2, i) <= s.box.lz &&
          std::isfinite(p.x(1, i)))) {
      r.Fail("grain " + std::to_string(i) + " outside the periodic box or not finite");
    }
    if (!(p.r[i] > 0.0 && std::isfinite(p.r[i]) && p.m[i] > 0.0 && std::isfinite(p.m[i]))) {
      r.Fail("grain " + std::to_string(i) + " of a radius or mass that is not finite and positive");
    }
  }
  std::vector<int> offsets, partners;
  std::vector<double> history;
  int history_size = 0;
  double skin = 0.0;
  Eigen::Matrix3Xd x_at_build;
  std::int64_t builds = 0;
  SectionIn list(in, file, size, kList, path);
  list.reader().Vec(offsets);
  list.reader().Vec(partners);
  list.reader().Vec(history);
  list.reader().Pod(history_size);
  list.reader().Pod(skin);
  list.reader().Mat(x_at_build);
  list.reader().Pod(builds);
  list.End();
  if (x_at_build.cols() != p.x.cols()) r.Fail("neighbour list for another number of grains");
  try {
    s.list.Restore(std::move(offsets), std::move(partners), std::move(history), history_size, skin, x_at_build,
                   builds);
  } catch (const std::invalid_argument& e) {
    r.Fail(e.what());
  }
  SectionIn near(in, file, size, kNear, path);
  near.reader().Vec(s.near_plates);
  near.reader().Vec(s.plate_slots.key);
  near.reader().Vec(s.plate_slots.history);
  near.End();
  for (int i : s.near_plates) {
    if (i < 0 || i >= p.size()) r.Fail("near-plate grain index out of range");
  }
  PlateSlotsOfNearGrains(r, p.size(), s.near_plates, s.plate_slots);
  SectionIn tail(in, file, size, kTail, path);
  Reader& t = tail.reader();
  t.Pod(s.top_base_at_build);
  t.Pod(s.step);
  t.Pod(s.time);
  t.Pod(s.dissipation);
  t.Pod(s.plate_work);
  t.Pod(s.servo_integral);
  t.Vec(s.inv_inertia_eff);
  t.Vec(s.inv_mass_eff);
  t.Pod(s.mass_scaling_work);
  tail.End();
  for (const auto* v : {&s.inv_inertia_eff, &s.inv_mass_eff}) {
    if (!v->empty() && v->size() != static_cast<std::size_t>(p.size())) r.Fail("per-grain arrays of different lengths");
  }
  if (s.step != header_step) r.Fail("step in the header and in the state differ");
  char end = 0;
  if (in.read(&end, 1)) r.Fail("trailing bytes");
}

void ReadRestartHeader(const std::string& path, std::int64_t& step, RunProgress& progress) {
  const std::uint64_t size = FileSize(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "restart", "", "cannot be read");
  Reader r(in, path);
  Header(r, path, step, progress, in, size);
}

}  // namespace gouge::dem
