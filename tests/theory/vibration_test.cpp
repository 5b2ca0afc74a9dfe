// Tests of theory/vibration: thesis eqs (3-0-2)..(3-0-10) and Table 3.1.
#include "theory/vibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace sievedem::theory {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A value as printed in the thesis, with its number of decimals: it stands for the interval
// value +- half a unit of its last digit.
struct Printed {
  double value;
  int decimals;
};

double half_unit(const Printed& p) { return 0.5 * std::pow(10.0, -p.decimals); }

// Relative float round-off allowed on top of the printing interval: a handful of operations in
// double precision.
constexpr double kRoundOff = 1e-13;

struct ThesisRow {
  double alpha, vn2;
  Printed cell[6];  // vampx, vampy, vampz [m/s], frqx, frqy, frqz [Hz]
};

// Table 3.1 as printed. The alpha = 1, Vn^2 = 3 vampy cell is blank in the thesis; 0.767 is
// sqrt(6) sqrt(g sigma) (DESIGN.md), printed here to the precision of its column.
const std::vector<ThesisRow>& thesis_table_3_1() {
  static const std::vector<ThesisRow> rows = {
      {0.25, 0, {{0.136, 3}, {0, 0}, {0.136, 3}, {345.2, 1}, {0, 0}, {345.2, 1}}},
      {0.25, 1, {{0.11, 2}, {0.11, 2}, {0.11, 2}, {422.8, 1}, {422.8, 1}, {422.8, 1}}},
      {0.25, 2, {{0.078, 3}, {0.157, 3}, {0.078, 3}, {597.9, 1}, {298.9, 1}, {597.9, 1}}},
      {0.25, 3, {{0, 0}, {0.192, 3}, {0, 0}, {0, 0}, {244.1, 1}, {0, 0}}},
      {0.5, 0, {{0.271, 3}, {0, 0}, {0.271, 3}, {172.6, 1}, {0, 0}, {172.6, 1}}},
      {0.5, 1, {{0.221, 3}, {0.221, 3}, {0.221, 3}, {211.4, 1}, {211.4, 1}, {211.4, 1}}},
      {0.5, 2, {{0.157, 3}, {0.313, 3}, {0.157, 3}, {298.9, 1}, {149.5, 1}, {298.9, 1}}},
      {0.5, 3, {{0, 0}, {0.383, 3}, {0, 0}, {0, 0}, {122, 0}, {0, 0}}},
      {1, 0, {{0.542, 3}, {0, 0}, {0.542, 3}, {86.3, 1}, {0, 0}, {86.3, 1}}},
      {1, 1, {{0.443, 3}, {0.443, 3}, {0.443, 3}, {105.7, 1}, {105.7, 1}, {105.7, 1}}},
      {1, 2, {{0.313, 3}, {0.626, 3}, {0.313, 3}, {149.5, 1}, {74.75, 2}, {149.5, 1}}},
      {1, 3, {{0, 0}, {0.767, 3}, {0, 0}, {0, 0}, {61, 0}, {0, 0}}},
  };
  return rows;
}

double cell_of(const Table31Row& r, int c) {
  return c < 3 ? r.motion.vamp[c] : r.motion.frequency[c - 3];
}

const char* const kCellName[6] = {"vampx", "vampy", "vampz", "frqx", "frqy", "frqz"};

std::string cell_id(const ThesisRow& t, int c) {
  return "alpha=" + std::to_string(t.alpha).substr(0, 4) +
         " Vn2=" + std::to_string(static_cast<int>(t.vn2)) + " " + kCellName[c];
}

// Cells of table_3_1(g) that fall outside the printed interval.
std::set<std::string> cells_off_print(double g) {
  const auto rows = table_3_1(g);
  const auto& thesis = thesis_table_3_1();
  std::set<std::string> off;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int c = 0; c < 6; ++c) {
      const Printed& p = thesis[i].cell[c];
      const double v = cell_of(rows[i], c);
      if (p.value == 0) {
        if (v != 0) off.insert(cell_id(thesis[i], c));  // a still axis is exactly 0
        continue;
      }
      if (std::abs(v - p.value) > half_unit(p) + kRoundOff * std::abs(p.value))
        off.insert(cell_id(thesis[i], c));
    }
  }
  return off;
}

TEST(TheoryTable31, RowsAndOrderMatchTheThesis) {
  const auto rows = table_3_1();
  const auto& thesis = thesis_table_3_1();
  ASSERT_EQ(rows.size(), 12u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].alpha, thesis[i].alpha);
    EXPECT_EQ(rows[i].vn2, thesis[i].vn2);
    // (3-0-10) Vn^2 + 2 Vt^2 = 3. The thesis prints Vt^2 = 3 for Vn^2 = 0; its own vamps there
    // (0.136 = sqrt(2 * 1.5) * 0.25 sqrt(g sigma)) are those of Vt^2 = 1.5: a misprint.
    EXPECT_EQ(rows[i].vt2, (3.0 - rows[i].vn2) / 2.0);
  }
}

// With g = 9.8 m/s^2 every printed cell is reproduced to its printed precision: the thesis computed
// Table 3.1 with g = 9.8. One cell needs a word: frqy for alpha = 1, Vn^2 = 2 is printed 74.75, two
// decimals where the column has one. It is the printed 149.5 halved (f_y = f_x/2 there, since
// vampy = 2 vampx); the unrounded value is 74.735 (74.74 at two decimals). Its second decimal is
// therefore not significant, and the cell is read at the column's one decimal (+-0.05 Hz).
TEST(TheoryTable31, ThesisValuesAreThoseOfG98) {
  EXPECT_EQ(cells_off_print(9.8), (std::set<std::string>{"alpha=1.00 Vn2=2 frqy"}));
  const auto rows = table_3_1(9.8);
  EXPECT_NEAR(rows[10].motion.frequency[1], 74.75, 0.05);
  EXPECT_NEAR(rows[10].motion.frequency[1], 149.5 / 2.0, 0.05);
}

// With g = 9.81 (the default, DESIGN.md) vamp and frequency both scale by sqrt(9.81/9.8) =
// 1.00051 (vamp ~ sqrt(g sigma), f ~ Gamma sqrt(g/sigma)), which moves these cells out of their
// printed interval: all frequencies of alpha = 0.25 and of alpha = 0.5 except the ones near
// 149.5 and 122, one amplitude (0.5, 3: 0.3836 against 0.383), and the 74.75 cell as above.
// The alpha = 1 rows stay within print.
TEST(TheoryTable31, CellsWhereG981DiffersFromTheThesisRounding) {
  const std::set<std::string> expected = {
      "alpha=0.25 Vn2=0 frqx", "alpha=0.25 Vn2=0 frqz",  "alpha=0.25 Vn2=1 frqx",
      "alpha=0.25 Vn2=1 frqy", "alpha=0.25 Vn2=1 frqz",  "alpha=0.25 Vn2=2 frqx",
      "alpha=0.25 Vn2=2 frqy", "alpha=0.25 Vn2=2 frqz",  "alpha=0.25 Vn2=3 frqy",
      "alpha=0.50 Vn2=0 frqx", "alpha=0.50 Vn2=0 frqz",  "alpha=0.50 Vn2=1 frqx",
      "alpha=0.50 Vn2=1 frqy", "alpha=0.50 Vn2=1 frqz",  "alpha=0.50 Vn2=2 frqx",
      "alpha=0.50 Vn2=2 frqz", "alpha=0.50 Vn2=3 vampy", "alpha=1.00 Vn2=2 frqy"};
  EXPECT_EQ(cells_off_print(9.81), expected);
}

// Every cell of table_3_1(9.81) is that of g = 9.8 times sqrt(9.81/9.8), and so within the printed
// interval widened by that factor.
TEST(TheoryTable31, G981IsG98ScaledBySqrtOfRatio) {
  const auto a = table_3_1(9.81);
  const auto b = table_3_1(9.8);
  const double scale = std::sqrt(9.81 / 9.8);
  const auto& thesis = thesis_table_3_1();
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int c = 0; c < 6; ++c) {
      EXPECT_NEAR(cell_of(a[i], c), scale * cell_of(b[i], c), kRoundOff * cell_of(a[i], c))
          << cell_id(thesis[i], c);
      const Printed& p = thesis[i].cell[c];
      const double widened = half_unit(p) * scale + (scale - 1.0) * p.value +
                             (c == 4 && i == 10 ? 0.05 : 0.0);  // the 74.75 cell, see above
      EXPECT_NEAR(cell_of(a[i], c), p.value, widened + kRoundOff * p.value)
          << cell_id(thesis[i], c);
    }
  }
}

// The blank cell: vampy = sqrt(2 * 3) * 1 * sqrt(g sigma) = 0.7672 m/s for g = 9.81.
TEST(TheoryTable31, BlankCellIs0767) {
  const auto rows = table_3_1();
  EXPECT_NEAR(rows[11].motion.vamp[1], 0.767, 0.0005);
  EXPECT_NEAR(rows[11].motion.vamp[1], std::sqrt(6.0 * 9.81 * 0.01), kRoundOff);
}

// The thesis's worked example after (3-0-10): alpha = 1, Vn^2 = 3, Gamma = 30 gives
// w_2 = 30 sqrt(g/(6 sigma)).
TEST(TheoryVibration, WorkedExampleOfTheText) {
  const auto m = boundary_motion(1.0, 3.0, 30.0, 0.01, 9.81);
  const double w2 = 30.0 * std::sqrt(9.81 / (6.0 * 0.01));
  EXPECT_NEAR(2.0 * kPi * m.frequency[1], w2, kRoundOff * w2);
  EXPECT_EQ(m.vamp[0], 0.0);
  EXPECT_EQ(m.vamp[2], 0.0);
  EXPECT_EQ(m.frequency[0], 0.0);
  EXPECT_EQ(m.frequency[2], 0.0);
}

TEST(TheoryVibration, ForwardSatisfiesTheDefinitions) {
  const double sigma = 0.012, g = 9.81;
  const auto m = boundary_motion(0.7, 1.3, 12.0, sigma, g);
  const double v2 = (m.vamp[0] * m.vamp[0] + m.vamp[1] * m.vamp[1] + m.vamp[2] * m.vamp[2]) / 6.0;
  EXPECT_NEAR(std::sqrt(v2 / (g * sigma)), 0.7, kRoundOff);                    // (3-0-3), (3-0-4)
  EXPECT_NEAR(0.5 * m.vamp[1] * m.vamp[1] / v2, 1.3, kRoundOff);               // (3-0-9)
  EXPECT_EQ(m.vamp[0], m.vamp[2]);                                             // v_1 = v_3
  for (double gk : axis_gamma(m, g)) EXPECT_NEAR(gk, 12.0, 12.0 * kRoundOff);  // (3-0-2)
}

TEST(TheoryVibration, RoundTripOverTable31AndMore) {
  for (const auto& row : table_3_1()) {
    const auto back = vibration_intensity(row.motion, 0.01, 9.81);
    EXPECT_NEAR(back.alpha, row.alpha, kRoundOff);
    EXPECT_NEAR(back.vn2, row.vn2, 10 * kRoundOff);
    EXPECT_NEAR(back.vt2, row.vt2, 10 * kRoundOff);
    EXPECT_NEAR(back.gamma, 30.0, 30.0 * kRoundOff);
  }
  for (double alpha : {0.05, 0.3, 2.0, 7.5})
    for (double vn2 : {0.0, 0.4, 1.7, 2.99, 3.0})
      for (double gamma : {1.5, 30.0, 56.5}) {
        const auto m = boundary_motion(alpha, vn2, gamma, 0.003, 9.7);
        const auto back = vibration_intensity(m, 0.003, 9.7);
        EXPECT_NEAR(back.alpha, alpha, kRoundOff * alpha);
        EXPECT_NEAR(back.vn2, vn2, 10 * kRoundOff);
        EXPECT_NEAR(back.gamma, gamma, kRoundOff * gamma);
        EXPECT_NEAR(back.vn2 + 2.0 * back.vt2, 3.0, 10 * kRoundOff);
      }
}

// Back from the printed row alpha = 0.25, Vn^2 = 0 (g = 9.8): alpha is known to the relative
// printing error of vamp (0.0005/0.136), Gamma to that plus the frequency's (0.05/345.2).
TEST(TheoryVibration, BackFromPrintedThesisRow) {
  BoundaryMotion m;
  m.vamp = {0.136, 0, 0.136};
  m.frequency = {345.2, 0, 345.2};
  const auto back = vibration_intensity(m, 0.01, 9.8);
  const double rel_vamp = 0.0005 / 0.136, rel_f = 0.05 / 345.2;
  EXPECT_NEAR(back.alpha, 0.25, 0.25 * rel_vamp);
  EXPECT_EQ(back.vn2, 0.0);
  EXPECT_NEAR(back.vt2, 1.5, 1e-12);
  EXPECT_NEAR(back.gamma, 30.0, 30.0 * (rel_vamp + rel_f));
}

TEST(TheoryVibration, RejectsBadInput) {
  EXPECT_THROW(boundary_motion(0.0, 1.0, 30.0), std::invalid_argument);
  EXPECT_THROW(boundary_motion(1.0, -0.1, 30.0), std::invalid_argument);
  EXPECT_THROW(boundary_motion(1.0, 3.1, 30.0), std::invalid_argument);
  EXPECT_THROW(boundary_motion(1.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(boundary_motion(1.0, 1.0, 30.0, -0.01), std::invalid_argument);
  EXPECT_THROW(boundary_motion(1.0, 1.0, 30.0, 0.01, 0.0), std::invalid_argument);
  EXPECT_THROW(boundary_motion(NAN, 1.0, 30.0), std::invalid_argument);

  EXPECT_THROW(vibration_intensity(BoundaryMotion{}), std::invalid_argument);  // nothing moves
  BoundaryMotion no_freq;
  no_freq.vamp = {0.1, 0, 0};
  EXPECT_THROW(vibration_intensity(no_freq), std::invalid_argument);
  auto m = boundary_motion(1.0, 1.0, 30.0);
  m.frequency[1] *= 1.01;  // y no longer shares Gamma
  EXPECT_THROW(vibration_intensity(m), std::invalid_argument);
}

}  // namespace
}  // namespace sievedem::theory
