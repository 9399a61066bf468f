// Reader for the run folder's timeseries.csv (written by dem/timeseries.cpp): one header line of
// column names, then one row of numbers per output step. Columns are looked up by name, so files
// with extra or reordered columns still read.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gouge::dem {

/// The whole table, column-major.
class TimeseriesTable {
 public:
  /// Column names in file order.
  const std::vector<std::string>& names() const { return names_; }
  /// Number of data rows.
  std::size_t rows() const { return rows_; }
  /// Column index of a name, -1 if absent.
  int Find(std::string_view name) const;
  /// Values of a column. Throws gouge::InputError naming the file and the column if it is absent.
  const std::vector<double>& Column(std::string_view name) const;
  bool Has(std::string_view name) const { return Find(name) >= 0; }
  /// The file it came from.
  const std::string& source() const { return source_; }

 private:
  friend TimeseriesTable ReadTimeseries(const std::string& path);
  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
  std::size_t rows_ = 0;
};

/// Reads a timeseries.csv. Throws gouge::InputError naming the file (and line) if it is missing,
/// has no header, a row with the wrong number of fields, or a field that is not a number. A last
/// line without its newline (a run killed while writing) is dropped if it is incomplete.
TimeseriesTable ReadTimeseries(const std::string& path);

}  // namespace gouge::dem
