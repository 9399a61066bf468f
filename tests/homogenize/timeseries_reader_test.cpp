// dem/writers/timeseries_reader.h: what the homogenize command reads from timeseries.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/input_error.h"
#include "dem/timeseries.h"
#include "dem/writers/timeseries_reader.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(TimeseriesReader, ReadsWhatTheWriterWritesByColumnName) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(::getpid()) + "_ts.csv");
  {
    TimeseriesWriter w(p.string(), false);
    TimeseriesRow r;
    r.step = 7;
    r.stage = 1;
    r.strain = 0.125;
    r.plate_work = 1.5e-3;
    w.Write(r);
    r.step = 8;
    r.strain = 0.25;
    w.Write(r);
  }
  const TimeseriesTable t = ReadTimeseries(p.string());
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.names().size(), kTimeseriesColumnCount);
  EXPECT_EQ(t.Column("step"), (std::vector<double>{7, 8}));
  EXPECT_EQ(t.Column("strain"), (std::vector<double>{0.125, 0.25}));
  EXPECT_DOUBLE_EQ(t.Column("plate_work")[1], 1.5e-3);
  EXPECT_FALSE(t.Has("no_such_column"));
  try {
    t.Column("no_such_column");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), p.string());
    EXPECT_EQ(e.key(), "no_such_column");
  }
}

TEST(TimeseriesReader, RejectsBadRowsNamingTheLineAndDropsATruncatedLastLine) {
  // A run killed while writing leaves a last line without newline: dropped.
  const TimeseriesTable t = ReadTimeseries(Write("trunc.csv", "a,b\n1,2\n3,4\n5,").string());
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.Column("b"), (std::vector<double>{2, 4}));
  try {
    ReadTimeseries(Write("bad.csv", "a,b\n1,2\n3,x\n4,5\n").string());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.source().find(":3"), std::string::npos) << e.what();
    EXPECT_EQ(e.key(), "b");
    EXPECT_EQ(e.value(), "x");
  }
  EXPECT_THROW(ReadTimeseries(Write("short.csv", "a,b\n1\n2,3\n").string()), InputError);
  EXPECT_THROW(ReadTimeseries(Write("empty.csv", "").string()), InputError);
  EXPECT_THROW(ReadTimeseries("/nonexistent/timeseries.csv"), InputError);
}

}  // namespace
}  // namespace gouge::dem
