#include "dem/writers/vtk_writer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "dem/scene_error.h"

namespace gouge::dem {

namespace {
namespace fs = std::filesystem;
constexpr const char* kExtensions[3] = {".vtu", ".vtp", ".vtp"};
}  // namespace

std::vector<PvdEntry> ReadPvd(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError(path, "", "", "cannot be read (a .pvd collection of the run's vtk/ folder)");
  static const std::regex kDataSet(R"re(<DataSet\s[^>]*timestep="([^"]*)"[^>]*file="([^"]*)")re");
  std::vector<PvdEntry> out;
  std::string line;
  bool closed = false;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, kDataSet)) {
      PvdEntry e;
      try {
        e.time = std::stod(m[1].str());
      } catch (const std::exception&) {
        throw SceneError(path, "timestep", m[1].str(), "not a number");
      }
      e.file = m[2].str();
      out.push_back(e);
    }
    if (line.find("</VTKFile>") != std::string::npos) closed = true;
  }
  if (!closed) throw SceneError(path, "", "", "incomplete .pvd (no </VTKFile>)");
  return out;
}

void WritePvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
       "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  char buf[64];
  for (const PvdEntry& e : entries) {
    std::snprintf(buf, sizeof buf, "%.17g", e.time);  // exact, so that resume can compare times
    o << "    <DataSet timestep=\"" << buf << "\" group=\"\" part=\"0\" file=\"" << e.file << "\"/>\n";
  }
  o << "  </Collection>\n</VTKFile>\n";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << o.str();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

VtkRunWriter::VtkRunWriter(const std::string& run_dir, std::vector<double> class_radii, bool resume,
                           double keep_until_time)
    : dir_((fs::path(run_dir) / "vtk").string()), class_radii_(std::move(class_radii)) {
  fs::create_directories(dir_);
  if (resume) {
    // the particles collection decides; a snapshot counts only if all three of its files are listed
    const fs::path pvd = fs::path(dir_) / "particles.pvd";
    std::vector<std::vector<PvdEntry>> lists;
    if (fs::exists(pvd)) {
      for (const char* kind : kKinds) lists.push_back(ReadPvd((fs::path(dir_) / (std::string(kind) + ".pvd")).string()));
      for (std::size_t k = 0; k < lists[0].size(); ++k) {
        bool complete = lists[0][k].time <= keep_until_time;
        for (int kind = 0; kind < 3 && complete; ++kind) {
          complete = k < lists[kind].size() && lists[kind][k].file == FileName(kind, static_cast<int>(k)) &&
                     fs::exists(fs::path(dir_) / lists[kind][k].file);
        }
        if (!complete) break;
        times_.push_back(lists[0][k].time);
      }
    }
    // delete what is not kept: later snapshots, files written after the last collection update, .tmp
    std::error_code ec;
    static const std::regex kName(R"re((particles|contacts|plates)_(\d{6})\.(vtu|vtp)(\.tmp)?)re");
    for (const auto& e : fs::directory_iterator(dir_, ec)) {
      std::smatch m;
      const std::string name = e.path().filename().string();
      if (std::regex_match(name, m, kName) && (m[4].matched || std::stoi(m[2].str()) >= snapshots())) {
        fs::remove(e.path(), ec);
      }
    }
  }
  WriteCollections();
}

std::string VtkRunWriter::FileName(int kind, int index) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06d%s", kKinds[kind], index, kExtensions[kind]);
  return buf;
}

int VtkRunWriter::Write(const Snapshot& s, const PlateView& bottom, const PlateView& top) {
  const int index = snapshots();
  const fs::path dir(dir_);
  WriteVtkXml(ParticlesDataSet(s, class_radii_), (dir / FileName(0, index)).string());
  WriteVtkXml(ContactsDataSet(s), (dir / FileName(1, index)).string());
  WriteVtkXml(PlatesDataSet(bottom, top, s.lx, s.lz), (dir / FileName(2, index)).string());
  times_.push_back(s.time);
  WriteCollections();
  return index;
}

void VtkRunWriter::WriteCollections() const {
  for (int kind = 0; kind < 3; ++kind) {
    std::vector<PvdEntry> entries;
    for (std::size_t k = 0; k < times_.size(); ++k) entries.push_back({times_[k], FileName(kind, static_cast<int>(k))});
    WritePvd((fs::path(dir_) / (std::string(kKinds[kind]) + ".pvd")).string(), entries);
  }
}

}  // namespace gouge::dem
