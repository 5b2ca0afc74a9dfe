// analysis/compare_report: the printed report names the overall ratio; compare.csv has its
// parameter lines, a header with units and one row per output.
#include "analysis/compare_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "synthetic_run.hpp"

namespace sievedem {
namespace {

namespace fs = std::filesystem;
namespace th = sievedem::theory;
using namespace testing_analysis;

TEST_F(CompareTest, ReportAndCsvNameTheRatio) {
  write_run(2.0);
  const Comparison c = compare_run(read_run_measurements(path_));
  // The report and the table name the ratio; the CSV has one row per output, with units.
  EXPECT_NE(format_comparison(read_run_measurements(path_), c).find("overall ratio measured/predicted = 2"),
            std::string::npos);
  const std::string csv = (dir_ / "compare.csv").string();
  write_comparison_csv(csv, read_run_measurements(path_), c);
  std::ifstream in(csv);
  std::string line, header;
  int data = 0;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) continue;
    if (header.empty()) header = line;
    else ++data;
  }
  EXPECT_EQ(header.rfind("time [s],tstar [1],m_t_measured [1],m_t_predicted [1]", 0), 0u) << header;
  EXPECT_NE(header.find("flux_Q [kg/(m^2 s)]"), std::string::npos);
  EXPECT_EQ(data, kOutputs);
}

}  // namespace
}  // namespace sievedem
