// Standard test-sieve aperture series, as a small lookup: ISO 565 R20/3 and R40/3 and the US sieve
// series (ASTM E 11), over the range of thesis Table 1.2 (125 um .. 106 mm).
//
// Source: Yung (1996) thesis, section 1.2.1 and Table 1.2 (US series A.S.T.M. E 11a with ISO R 565
// (1967) R 20/3 and R 40/3 alongside). Apertures are nominal, in metres.
//
// Series:
//   R20/3  every third number of the R20 preferred series: neighbours differ by about sqrt(2)
//          (10^(3/20) = 1.413), so each opening has twice the area of the next finer one (the rule
//          the thesis states for the Tyler and US series).
//   R40/3  every third number of R40: neighbours differ by about 2^(1/4) (10^(3/40) = 1.189);
//          R20/3 is every other R40/3 size.
//   US     the ASTM E 11 sieves of Table 1.2, designated by mesh number ("No. 18") or by opening in
//          inches ("7/16 in"). Their aperture here is the metric size on the same row of Table 1.2
//          (the R40/3 size, or for the five sieves marked as supplementary the "e" size 100, 50,
//          25, 12.5, 6.3 mm), which is how E 11 defines them. The fixed-ratio US sieves step by
//          2^(1/4); alternate ones by sqrt(2) ("the size of the apertures of a screen is sqrt(2)
//          times the size of the adjacent screen" holds for every other sieve of Table 1.2).
//
// Names ("<series>:<size>"), parsed case-insensitively, blanks ignored:
//   R20/3:<number><unit>, R40/3:<number><unit>   unit mm, um, µm or μm; e.g. "R20/3:1.00mm",
//                                                "R20/3:1mm", "R40/3:850um", "R40/3:0.85mm"
//   US:No.<mesh>                                 e.g. "US:No.18", "US:No.3-1/2", "US:No 120"
//   US:<inches>in                                e.g. "US:7/16in", "US:3-1/2in", "US:0.53in"
//   US:<number><unit>                            by the metric size, e.g. "US:1mm" (= No. 18)
// A size must equal a member of the series (to 1e-6 relative; inches to 0.2 %, which admits the
// printed decimals 0.438 for 7/16 and 0.312 for 5/16 and is far below the 6 % between neighbours).
// Canonical names, as returned in StandardSieve::name: mm from 1 mm up ("R40/3:1.18mm",
// "R20/3:22.4mm"), um below ("R20/3:710um"); "US:No.<mesh>" for mesh sieves, "US:<inches>in" for
// the others, mixed fractions with a hyphen ("US:No.3-1/2", "US:1-1/2in").
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sievedem::theory {

enum class SieveSeries { iso_r20_3, iso_r40_3, us };

struct StandardSieve {
  SieveSeries series = SieveSeries::iso_r20_3;
  std::string name;            // canonical name, see above
  double aperture = 0;         // nominal aperture [m]
  std::string designation;     // US only: as printed in Table 1.2, e.g. "No. 18", "7/16 in"
  double inches = 0;           // US only: opening in inches, as printed in Table 1.2 [in]
  bool supplementary = false;  // US only: outside the fixed-ratio series (Table 1.2 notes c, e)
};

// "R20/3", "R40/3" or "US".
std::string_view series_prefix(SieveSeries series);
// Inverse of series_prefix (case-insensitive); throws std::invalid_argument.
SieveSeries parse_sieve_series(std::string_view prefix);

// The whole series, finest first.
const std::vector<StandardSieve>& sieve_series(SieveSeries series);

// The member nearest to `size` [m] in ratio (|ln(aperture/size)| smallest; ties go to the finer).
// Throws std::out_of_range when size lies more than half a step outside the tabulated range.
const StandardSieve& nearest_sieve(SieveSeries series, double size);

// Name -> sieve; throws std::invalid_argument naming what is wrong.
const StandardSieve& sieve_by_name(std::string_view name);
// Name -> aperture [m].
double sieve_aperture(std::string_view name);

}  // namespace sievedem::theory
