// Standard sieve series of thesis Table 1.2 (ISO R 565 R20/3, R40/3; ASTM E 11). See
// sieve_series.hpp.
#include "theory/sieve_series.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <optional>
#include <stdexcept>

namespace sievedem::theory {

namespace {

constexpr double kMillimetre = 1e-3;  // m
constexpr double kMicrometre = 1e-6;  // m

// One row of Table 1.2: the US sieve, its opening in inches, the metric size on that row, and in
// which ISO column that size stands.
struct Row {
  const char* designation;  // as printed (OCR repaired)
  const char* canonical;    // the part of the canonical name after "US:"
  double inches;
  double mm;
  bool r20_3;
  bool r40_3;
  bool supplementary;  // Table 1.2 notes c/e: common usage, not in the fixed-ratio series
};

// Coarsest first, as in Table 1.2. OCR repairs: the rows 2.12 in, 1 3/4 in and 3/4 in lost their
// ISO cells (53; 45 and 45; 19 mm, the R40/3 and R20/3 numbers between their neighbours); "No. 50"
// at 0.157 in is No. 5; the continued table's "N0, 40", "NO 120" are No. 40, No. 120.
constexpr Row kRows[] = {
    {"4.24 in", "4.24in", 4.24, 106, false, true, false},
    {"4 in", "4in", 4.00, 100, false, false, true},
    {"3 1/2 in", "3-1/2in", 3.50, 90, true, true, false},
    {"3 in", "3in", 3.00, 75, false, true, false},
    {"2 1/2 in", "2-1/2in", 2.50, 63, true, true, false},
    {"2.12 in", "2.12in", 2.12, 53, false, true, false},
    {"2 in", "2in", 2.00, 50, false, false, true},
    {"1 3/4 in", "1-3/4in", 1.75, 45, true, true, false},
    {"1 1/2 in", "1-1/2in", 1.50, 37.5, false, true, false},
    {"1 1/4 in", "1-1/4in", 1.25, 31.5, true, true, false},
    {"1.06 in", "1.06in", 1.06, 26.5, false, true, false},
    {"1 in", "1in", 1.00, 25, false, false, true},
    {"7/8 in", "7/8in", 0.875, 22.4, true, true, false},
    {"3/4 in", "3/4in", 0.75, 19, false, true, false},
    {"5/8 in", "5/8in", 0.625, 16, true, true, false},
    {"0.530 in", "0.530in", 0.53, 13.2, false, true, false},
    {"1/2 in", "1/2in", 0.5, 12.5, false, false, true},
    {"7/16 in", "7/16in", 0.4375, 11.2, true, true, false},
    {"3/8 in", "3/8in", 0.375, 9.5, false, true, false},
    {"5/16 in", "5/16in", 0.3125, 8, true, true, false},
    {"0.265 in", "0.265in", 0.265, 6.7, false, true, false},
    {"1/4 in", "1/4in", 0.25, 6.3, false, false, true},
    {"No. 3 1/2", "No.3-1/2", 0.223, 5.6, true, true, false},
    {"No. 4", "No.4", 0.187, 4.75, false, true, false},
    {"No. 5", "No.5", 0.157, 4, true, true, false},
    {"No. 6", "No.6", 0.132, 3.35, false, true, false},
    {"No. 7", "No.7", 0.111, 2.8, true, true, false},
    {"No. 8", "No.8", 0.0937, 2.36, false, true, false},
    {"No. 10", "No.10", 0.0787, 2, true, true, false},
    {"No. 12", "No.12", 0.0661, 1.7, false, true, false},
    {"No. 14", "No.14", 0.0555, 1.4, true, true, false},
    {"No. 16", "No.16", 0.0469, 1.18, false, true, false},
    {"No. 18", "No.18", 0.0394, 1, true, true, false},
    {"No. 20", "No.20", 0.0331, 0.85, false, true, false},
    {"No. 25", "No.25", 0.0278, 0.71, true, true, false},
    {"No. 30", "No.30", 0.0234, 0.6, false, true, false},
    {"No. 35", "No.35", 0.0197, 0.5, true, true, false},
    {"No. 40", "No.40", 0.0165, 0.425, false, true, false},
    {"No. 45", "No.45", 0.0139, 0.355, true, true, false},
    {"No. 50", "No.50", 0.0117, 0.3, false, true, false},
    {"No. 60", "No.60", 0.0098, 0.25, true, true, false},
    {"No. 70", "No.70", 0.0083, 0.212, false, true, false},
    {"No. 80", "No.80", 0.0070, 0.18, true, true, false},
    {"No. 100", "No.100", 0.0059, 0.15, false, true, false},
    {"No. 120", "No.120", 0.0049, 0.125, true, true, false},
};

// Ratio between neighbours of each series, for the range check of nearest_sieve.
double series_step(SieveSeries s) {
  return s == SieveSeries::iso_r20_3 ? std::pow(10.0, 3.0 / 20.0) : std::pow(10.0, 3.0 / 40.0);
}

std::string iso_name(SieveSeries s, double mm) {
  // mm from 1 mm up, um below (ISO 565's own practice)
  return mm >= 1.0 ? fmt::format("{}:{:g}mm", series_prefix(s), mm)
                   : fmt::format("{}:{:g}um", series_prefix(s), mm * 1000.0);
}

std::vector<StandardSieve> build(SieveSeries s) {
  std::vector<StandardSieve> out;
  constexpr std::size_t n = sizeof(kRows) / sizeof(kRows[0]);
  for (std::size_t i = n; i-- > 0;) {  // finest first
    const Row& r = kRows[i];
    StandardSieve sv;
    sv.series = s;
    sv.aperture = r.mm * kMillimetre;
    if (s == SieveSeries::us) {
      sv.name = fmt::format("US:{}", r.canonical);
      sv.designation = r.designation;
      sv.inches = r.inches;
      sv.supplementary = r.supplementary;
    } else {
      if (!(s == SieveSeries::iso_r20_3 ? r.r20_3 : r.r40_3)) continue;
      sv.name = iso_name(s, r.mm);
    }
    out.push_back(sv);
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Blanks between two digits become '-' (a mixed fraction "3 1/2"); other blanks are dropped.
std::string normalise(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::isspace(static_cast<unsigned char>(s[i]))) {
      out += s[i];
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (!out.empty() && std::isdigit(static_cast<unsigned char>(out.back())) && j < s.size() &&
        std::isdigit(static_cast<unsigned char>(s[j])))
      out += '-';
    i = j - 1;
  }
  return out;
}

std::optional<double> parse_decimal(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// "12", "0.53", "7/16", "3-1/2"
std::optional<double> parse_amount(const std::string& s) {
  const std::size_t slash = s.find('/');
  if (slash == std::string::npos) return parse_decimal(s);
  const std::size_t dash = s.find('-');
  double whole = 0;
  std::size_t num_begin = 0;
  if (dash != std::string::npos && dash < slash) {
    const auto w = parse_decimal(s.substr(0, dash));
    if (!w) return std::nullopt;
    whole = *w;
    num_begin = dash + 1;
  }
  const auto num = parse_decimal(s.substr(num_begin, slash - num_begin));
  const auto den = parse_decimal(s.substr(slash + 1));
  if (!num || !den || *den == 0) return std::nullopt;
  return whole + *num / *den;
}

// "<number><unit>" in metres, unit mm or um (also the micro sign and Greek mu in UTF-8).
std::optional<double> parse_length(const std::string& s) {
  struct Unit {
    const char* suffix;
    double scale;
  };
  static const Unit kUnits[] = {{"mm", kMillimetre},
                                {"um", kMicrometre},
                                {"\xc2\xb5m", kMicrometre},   // U+00B5 MICRO SIGN
                                {"\xce\xbcm", kMicrometre}};  // U+03BC GREEK SMALL LETTER MU
  for (const auto& u : kUnits) {
    const std::string suffix = u.suffix;
    if (s.size() > suffix.size() &&
        s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const auto v = parse_amount(s.substr(0, s.size() - suffix.size()));
      if (v) return *v * u.scale;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * std::abs(b); }

}  // namespace

std::string_view series_prefix(SieveSeries series) {
  // In the enum's order (iso_r20_3, iso_r40_3, us).
  static constexpr std::string_view kPrefix[] = {"R20/3", "R40/3", "US"};
  const auto k = static_cast<std::size_t>(series);
  return k < std::size(kPrefix) ? kPrefix[k] : "?";
}

SieveSeries parse_sieve_series(std::string_view prefix) {
  const std::string p = lower(normalise(prefix));
  if (p == "r20/3") return SieveSeries::iso_r20_3;
  if (p == "r40/3") return SieveSeries::iso_r40_3;
  if (p == "us") return SieveSeries::us;
  throw std::invalid_argument(
      fmt::format("unknown sieve series '{}' (expected R20/3, R40/3 or US)", prefix));
}

const std::vector<StandardSieve>& sieve_series(SieveSeries series) {
  static const std::vector<StandardSieve> r20 = build(SieveSeries::iso_r20_3);
  static const std::vector<StandardSieve> r40 = build(SieveSeries::iso_r40_3);
  static const std::vector<StandardSieve> us = build(SieveSeries::us);
  switch (series) {
    case SieveSeries::iso_r20_3:
      return r20;
    case SieveSeries::iso_r40_3:
      return r40;
    case SieveSeries::us:
      return us;
  }
  throw std::invalid_argument("unknown sieve series");
}

const StandardSieve& nearest_sieve(SieveSeries series, double size) {
  if (!(std::isfinite(size) && size > 0))
    throw std::invalid_argument(fmt::format("sieve size must be > 0 m, got {}", size));
  const auto& all = sieve_series(series);
  const double half_step = std::sqrt(series_step(series));
  const double lo = all.front().aperture / half_step;
  const double hi = all.back().aperture * half_step;
  if (size < lo || size > hi)
    throw std::out_of_range(
        fmt::format("size {} m is outside the {} series tabulated here ({} m .. {} m, Table 1.2)",
                    size, series_prefix(series), all.front().aperture, all.back().aperture));
  const StandardSieve* best = &all.front();
  double best_d = INFINITY;
  for (const auto& s : all) {
    const double d = std::abs(std::log(s.aperture / size));  // geometric series: compare ratios
    if (d < best_d) best_d = d, best = &s;
  }
  return *best;
}

const StandardSieve& sieve_by_name(std::string_view name) {
  const std::string norm = normalise(name);
  const std::size_t colon = norm.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument(fmt::format(
        "sieve name '{}' has no series prefix (expected e.g. R20/3:1mm, R40/3:850um, US:No.18, "
        "US:7/16in)",
        name));
  const SieveSeries series = parse_sieve_series(norm.substr(0, colon));
  const std::string size = lower(norm.substr(colon + 1));
  const auto& all = sieve_series(series);
  auto not_found = [&](const std::string& why) {
    return std::invalid_argument(fmt::format("sieve name '{}': {}", name, why));
  };

  if (series == SieveSeries::us && size.rfind("no", 0) == 0) {
    std::string mesh = size.substr(2);
    if (!mesh.empty() && mesh[0] == '.') mesh.erase(0, 1);
    const auto m = parse_amount(mesh);
    if (!m) throw not_found(fmt::format("'{}' is not a mesh number", mesh));
    for (const auto& s : all) {
      if (s.designation.rfind("No. ", 0) != 0) continue;
      const auto sm = parse_amount(normalise(s.designation.substr(4)));
      if (sm && *sm == *m) return s;
    }
    throw not_found(fmt::format("no US sieve No. {:g} in Table 1.2 (No. 3 1/2 .. No. 120)", *m));
  }
  if (series == SieveSeries::us && size.size() > 2 && size.compare(size.size() - 2, 2, "in") == 0) {
    const auto in = parse_amount(size.substr(0, size.size() - 2));
    if (!in) throw not_found(fmt::format("'{}' is not a size in inches", size));
    for (const auto& s : all)
      if (s.designation.rfind("No. ", 0) != 0 && close(*in, s.inches, 2e-3)) return s;
    throw not_found(fmt::format("no US sieve of {:g} in in Table 1.2", *in));
  }
  const auto len = parse_length(size);
  if (!len)
    throw not_found(fmt::format("'{}' is not a size such as 1mm or 850um{}", size,
                                series == SieveSeries::us ? ", No.18 or 7/16in" : ""));
  for (const auto& s : all)
    if (close(*len, s.aperture, 1e-6)) return s;
  std::string hint;
  try {
    hint = fmt::format("; the nearest is {}", nearest_sieve(series, *len).name);
  } catch (const std::out_of_range&) {
    hint = " (outside the range of Table 1.2)";
  }
  throw not_found(
      fmt::format("{:g} m is not in the {} series{}", *len, series_prefix(series), hint));
}

double sieve_aperture(std::string_view name) { return sieve_by_name(name).aperture; }

}  // namespace sievedem::theory
