// Tests of theory/sieve_series: thesis Table 1.2 (ISO R 565 R20/3, R40/3; ASTM E 11).
#include "theory/sieve_series.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace sievedem::theory {
namespace {

std::vector<double> apertures_mm(SieveSeries s) {
  std::vector<double> out;
  for (const auto& sv : sieve_series(s)) out.push_back(sv.aperture * 1e3);
  return out;
}

TEST(TheorySieveSeries, IsoSeriesOfTable12) {
  const std::vector<double> r20 = {0.125, 0.18, 0.25, 0.355, 0.5, 0.71, 1,    1.4, 2,  2.8,
                                   4,     5.6,  8,    11.2,  16,  22.4, 31.5, 45,  63, 90};
  const auto got20 = apertures_mm(SieveSeries::iso_r20_3);
  ASSERT_EQ(got20.size(), r20.size());
  for (std::size_t i = 0; i < r20.size(); ++i) EXPECT_NEAR(got20[i], r20[i], 1e-12);
  const auto got40 = apertures_mm(SieveSeries::iso_r40_3);
  ASSERT_EQ(got40.size(), 40u);
  EXPECT_NEAR(got40.front(), 0.125, 1e-12);
  EXPECT_NEAR(got40.back(), 106, 1e-12);
  // R20/3 is every other R40/3 size.
  for (std::size_t i = 0; i < got20.size(); ++i) EXPECT_NEAR(got40[2 * i], got20[i], 1e-12);
}

// Preferred numbers are the exact 10^(k/20), 10^(k/40) rounded, by at most about 1.3 %, so
// neighbour ratios lie within 2 x 1.3 % of 10^(3/20) = 1.413 (~sqrt 2) and 10^(3/40) = 1.189.
TEST(TheorySieveSeries, NeighbourRatios) {
  auto check = [](SieveSeries s, double step) {
    const auto a = apertures_mm(s);
    for (std::size_t i = 1; i < a.size(); ++i)
      EXPECT_NEAR(a[i] / a[i - 1], step, 0.026 * step) << a[i - 1] << " -> " << a[i];
  };
  check(SieveSeries::iso_r20_3, std::pow(10.0, 3.0 / 20.0));
  check(SieveSeries::iso_r40_3, std::pow(10.0, 3.0 / 40.0));
}

// The US openings in inches are approximate equivalents of the metric sizes; Table 1.2 prints them
// to 2-3 significant figures, and the supplementary inch sizes (4, 2, 1, 1/2, 1/4 in) are 1.6 %
// above their metric partners (101.6 / 100 mm). 2 % covers both.
TEST(TheorySieveSeries, UsSeriesInchesAgreeWithMetricSizes) {
  const auto& us = sieve_series(SieveSeries::us);
  ASSERT_EQ(us.size(), 45u);
  int supplementary = 0;
  for (const auto& s : us) {
    EXPECT_NEAR(s.inches * 25.4e-3, s.aperture, 0.02 * s.aperture) << s.designation;
    supplementary += s.supplementary;
  }
  EXPECT_EQ(supplementary, 5);
  EXPECT_EQ(us.front().designation, "No. 120");
  EXPECT_EQ(us.back().designation, "4.24 in");
  // "No. 100 ... the mean aperture of the sieve No. 100 is only 0.0059 inch" (section 1.2.1)
  EXPECT_EQ(sieve_by_name("US:No.100").inches, 0.0059);
}

TEST(TheorySieveSeries, NearestByRatio) {
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r20_3, 1.1e-3).name, "R20/3:1mm");
  // geometric midpoint of 1 and 1.4 mm is 1.183 mm
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r20_3, 1.18e-3).name, "R20/3:1mm");
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r20_3, 1.19e-3).name, "R20/3:1.4mm");
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r40_3, 0.0104).name, "R40/3:11.2mm");
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r40_3, 0.01).name, "R40/3:9.5mm");
  EXPECT_EQ(nearest_sieve(SieveSeries::us, 0.01).name, "US:3/8in");
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r20_3, 0.11e-3).name, "R20/3:125um");
  EXPECT_THROW(nearest_sieve(SieveSeries::iso_r20_3, 0.1e-3), std::out_of_range);
  EXPECT_THROW(nearest_sieve(SieveSeries::iso_r40_3, 1.0), std::out_of_range);
  EXPECT_THROW(nearest_sieve(SieveSeries::us, -1.0), std::invalid_argument);
}

TEST(TheorySieveSeries, NamesToSizes) {
  EXPECT_DOUBLE_EQ(sieve_aperture("R20/3:1.00mm"), 1e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("R20/3:1mm"), 1e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("r20/3 : 1 mm"), 1e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("R20/3:710um"), 0.71e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("R40/3:850um"), 0.85e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("R40/3:0.85mm"), 0.85e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("R40/3:850\xc2\xb5m"), 0.85e-3);  // micro sign
  EXPECT_DOUBLE_EQ(sieve_aperture("R40/3:850\xce\xbcm"), 0.85e-3);  // Greek mu
  EXPECT_DOUBLE_EQ(sieve_aperture("US:No.18"), 1e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:No. 18"), 1e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("us:no 120"), 0.125e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:No. 3 1/2"), 5.6e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:No.3-1/2"), 5.6e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:7/16in"), 11.2e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:0.438in"), 11.2e-3);  // as printed for 7/16
  EXPECT_DOUBLE_EQ(sieve_aperture("US:3 1/2 in"), 90e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:1/4in"), 6.3e-3);
  EXPECT_DOUBLE_EQ(sieve_aperture("US:1mm"), 1e-3);
  EXPECT_EQ(sieve_by_name("US:1mm").designation, "No. 18");
}

TEST(TheorySieveSeries, CanonicalNamesRoundTrip) {
  for (auto s : {SieveSeries::iso_r20_3, SieveSeries::iso_r40_3, SieveSeries::us})
    for (const auto& sv : sieve_series(s)) EXPECT_EQ(&sieve_by_name(sv.name), &sv) << sv.name;
  EXPECT_EQ(nearest_sieve(SieveSeries::iso_r40_3, 1.18e-3).name, "R40/3:1.18mm");
  EXPECT_EQ(nearest_sieve(SieveSeries::us, 38e-3).name, "US:1-1/2in");
  EXPECT_EQ(nearest_sieve(SieveSeries::us, 5.6e-3).name, "US:No.3-1/2");
}

TEST(TheorySieveSeries, BadNames) {
  auto message = [](const std::string& name) {
    try {
      sieve_by_name(name);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("R20/3:1.18mm"),
            "sieve name 'R20/3:1.18mm': 0.00118 m is not in the R20/3 series; the nearest is "
            "R20/3:1mm");
  EXPECT_EQ(message("R20/3:2m"), "sieve name 'R20/3:2m': '2m' is not a size such as 1mm or 850um");
  EXPECT_EQ(message("R20/3:1km"),
            "sieve name 'R20/3:1km': '1km' is not a size such as 1mm or 850um");
  EXPECT_EQ(message("R40/3:900mm"),
            "sieve name 'R40/3:900mm': 0.9 m is not in the R40/3 series (outside the range of "
            "Table 1.2)");
  EXPECT_EQ(message("1mm"),
            "sieve name '1mm' has no series prefix (expected e.g. R20/3:1mm, R40/3:850um, "
            "US:No.18, US:7/16in)");
  EXPECT_EQ(message("R10:1mm"), "unknown sieve series 'R10' (expected R20/3, R40/3 or US)");
  EXPECT_EQ(message("US:No.19"),
            "sieve name 'US:No.19': no US sieve No. 19 in Table 1.2 (No. 3 1/2 .. No. 120)");
  EXPECT_EQ(message("US:9/16in"), "sieve name 'US:9/16in': no US sieve of 0.5625 in in Table 1.2");
}

}  // namespace
}  // namespace sievedem::theory
