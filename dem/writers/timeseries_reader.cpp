#include "dem/writers/timeseries_reader.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/input_error.h"

namespace gouge::dem {

namespace {

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string StripCr(std::string s) {
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

}  // namespace

int TimeseriesTable::Find(std::string_view name) const {
  for (std::size_t k = 0; k < names_.size(); ++k) {
    if (names_[k] == name) return static_cast<int>(k);
  }
  return -1;
}

const std::vector<double>& TimeseriesTable::Column(std::string_view name) const {
  const int k = Find(name);
  if (k < 0) throw InputError(source_, std::string(name), "", "a column of timeseries.csv (not in its header)");
  return columns_[static_cast<std::size_t>(k)];
}

TimeseriesTable ReadTimeseries(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "a readable timeseries.csv (file missing or unreadable)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  TimeseriesTable t;
  t.source_ = path;
  std::size_t pos = 0, line_no = 0;
  bool header = true;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    const bool complete = end != std::string::npos;
    std::string line = StripCr(text.substr(pos, complete ? end - pos : std::string::npos));
    pos = complete ? end + 1 : text.size();
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> fields = SplitCommas(line);
    if (header) {
      t.names_ = fields;
      t.columns_.assign(fields.size(), {});
      header = false;
      continue;
    }
    if (fields.size() != t.names_.size()) {
      if (!complete) break;  // the run was killed while writing this line
      throw InputError(path + ":" + std::to_string(line_no), "row", std::to_string(fields.size()) + " fields",
                       std::to_string(t.names_.size()) + " fields, as in the header");
    }
    std::vector<double> row(fields.size());
    bool ok = true;
    for (std::size_t k = 0; k < fields.size() && ok; ++k) {
      const char* s = fields[k].c_str();
      char* stop = nullptr;
      errno = 0;
      row[k] = std::strtod(s, &stop);
      ok = stop != s && *stop == '\0';
      if (!ok && complete) {
        throw InputError(path + ":" + std::to_string(line_no), t.names_[k], fields[k], "a number");
      }
    }
    if (!ok) break;
    for (std::size_t k = 0; k < row.size(); ++k) t.columns_[k].push_back(row[k]);
    ++t.rows_;
  }
  if (header) throw InputError(path, "", "", "a timeseries.csv with a header line (file is empty)");
  return t;
}

}  // namespace gouge::dem
