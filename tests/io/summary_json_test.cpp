// summary.json is valid JSON whatever its strings hold, counts are integers, a non-finite value is
// null, and every double reads back to the same bits.
#include "io/summary_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sievedem::io {
namespace {

TEST(SummaryJson, ReadsBackExactlyWithEscapedStringsIntegersAndNull) {
  const std::string path = ::testing::TempDir() + "/summary_json_test.json";
  const std::string odd = "tab\there \"quoted\" back\\slash \x01 newline\n é";
  const double third = 1.0 / 3.0, tiny = 5e-324;
  nlohmann::ordered_json f = {{"name", odd},
                              {"steps", summary_number(223)},
                              {"third", summary_number(third)},
                              {"tiny", summary_number(tiny)},
                              {"nan", summary_number(std::nan(""))},
                              {"inf", summary_number(HUGE_VAL)}};
  write_summary_json(path, f);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const auto back = nlohmann::json::parse(text.str());  // throws on invalid JSON
  EXPECT_EQ(back["name"].get<std::string>(), odd);
  EXPECT_TRUE(back["steps"].is_number_integer()) << text.str();
  EXPECT_EQ(back["steps"].get<int>(), 223);
  EXPECT_EQ(back["third"].get<double>(), third);
  EXPECT_EQ(back["tiny"].get<double>(), tiny);
  EXPECT_TRUE(back["nan"].is_null());
  EXPECT_TRUE(back["inf"].is_null());
  EXPECT_EQ(text.str().find("\"name\""), 4u) << "the order given, two-space indent";
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace sievedem::io
