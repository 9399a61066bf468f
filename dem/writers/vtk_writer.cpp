#include "dem/writers/vtk_writer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/input_error.h"

namespace gouge::dem {

namespace {
namespace fs = std::filesystem;
constexpr const char* kExtensions[3] = {".vtu", ".vtp", ".vtp"};

// The value of attribute `name` in an XML line, if present (gouge writes one element per line).
bool Attribute(const std::string& line, const std::string& name, std::string& value) {
  const std::string key = " " + name + "=\"";
  const auto start = line.find(key);
  if (start == std::string::npos) return false;
  const auto end = line.find('"', start + key.size());
  if (end == std::string::npos) return false;
  value = line.substr(start + key.size(), end - start - key.size());
  return true;
}

// The number NNNNNN of a file named kind_NNNNNN.vtu/.vtp (or with .tmp after it), or -1.
int FileIndex(const std::string& name, bool& temporary) {
  for (const char* kind : VtkRunWriter::kKinds) {
    const std::string prefix = std::string(kind) + "_";
    if (name.rfind(prefix, 0) != 0 || name.size() < prefix.size() + 10) continue;
    const std::string digits = name.substr(prefix.size(), 6);
    if (digits.find_first_not_of("0123456789") != std::string::npos) return -1;
    const std::string rest = name.substr(prefix.size() + 6);
    temporary = rest == ".vtu.tmp" || rest == ".vtp.tmp";
    if (!temporary && rest != ".vtu" && rest != ".vtp") return -1;
    return std::stoi(digits);
  }
  return -1;
}
}  // namespace

std::vector<PvdEntry> ReadPvd(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "", "cannot be read (a .pvd collection of the run's vtk/ folder)");
  std::vector<PvdEntry> out;
  std::string line, time, file;
  bool closed = false;
  while (std::getline(in, line)) {
    if (line.find("<DataSet") != std::string::npos) {
      if (!Attribute(line, "timestep", time) || !Attribute(line, "file", file)) {
        throw InputError(path, "DataSet", line, "needs timestep=\"...\" and file=\"...\"");
      }
      PvdEntry e;
      try {
        e.time = std::stod(time);
      } catch (const std::exception&) {
        throw InputError(path, "timestep", time, "not a number");
      }
      e.file = file;
      out.push_back(e);
    }
    if (line.find("</VTKFile>") != std::string::npos) closed = true;
  }
  if (!closed) throw InputError(path, "", "", "incomplete .pvd (no </VTKFile>)");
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
                           double keep_until_time, VtkDataMode mode)
    : dir_((fs::path(run_dir) / "vtk").string()), class_radii_(std::move(class_radii)), mode_(mode) {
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
    for (const auto& e : fs::directory_iterator(dir_, ec)) {
      bool temporary = false;
      const int index = FileIndex(e.path().filename().string(), temporary);
      if (index >= 0 && (temporary || index >= snapshots())) fs::remove(e.path(), ec);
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
  WriteVtkXml(ParticlesDataSet(s, class_radii_), (dir / FileName(0, index)).string(), mode_);
  WriteVtkXml(ContactsDataSet(s), (dir / FileName(1, index)).string(), mode_);
  WriteVtkXml(PlatesDataSet(bottom, top, s.lx, s.lz), (dir / FileName(2, index)).string(), mode_);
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
