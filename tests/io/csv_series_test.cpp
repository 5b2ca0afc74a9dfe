// CsvSeries on a full disk (issue 12 item 3): a row the disk cannot take whole is an error, and the
// file ends with the rows before it.
#include <gtest/gtest.h>

#include "../cli/cli_test_util.hpp"
#include "io/csv_series.hpp"

namespace sievedem::io {
namespace {

using namespace testing_cli;

TEST(CsvSeriesDiskFull, AShortWriteThrowsAndTheFileEndsWithTheLastCompleteRow) {
  TempDir tmp("csvfull");
  SmallDisk disk(tmp.path / "disk", "16k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string path = (disk.path / "series.csv").string();
  CsvSeries csv(path, {{"time", "s"}, {"a", "1"}, {"b", "1"}});
  std::size_t rows = 0;
  bool threw = false;
  for (int k = 0; k < 100000 && !threw; ++k) {
    try {
      csv.append({0.1 * k + 1e-17, 1.0 / 3.0 + k, 2.0 / 7.0 - k});
      ++rows;
    } catch (const IoError& e) {
      threw = true;
      EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
    }
  }
  ASSERT_TRUE(threw) << "the disk never filled";
  EXPECT_EQ(csv.rows(), rows);
  const std::string text = slurp(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a torn last row: ..." << text.substr(text.size() - std::min<std::size_t>(60, text.size()));
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), rows + 1);
  EXPECT_THROW(csv.append({1.0, 2.0, 3.0}), IoError);  // no row after a lost one
}

}  // namespace
}  // namespace sievedem::io
