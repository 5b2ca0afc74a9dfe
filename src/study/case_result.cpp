#include "study/case_result.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/text_output.hpp"

namespace sievedem::sweep {

namespace {

using nlohmann::json;

// dir/summary.json parsed; a discarded value when it is absent or not JSON (the run writes it whole,
// atomically: a file that does not parse is not the run's).
json read_summary(const std::string& dir) {
  const std::string text = read_file_text(dir + "/summary.json");
  if (text.empty()) return json(json::value_t::discarded);
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

bool is_summary(const json& j) { return j.is_object(); }

bool interrupted(const json& j) {
  const auto it = j.find("interrupted");
  return it != j.end() && it->is_string() && it->get<std::string>() == "yes";
}

// A number field; NaN when absent or not a number (the run writes null for a non-finite value).
double number(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// The columns of series.csv the headline numbers need (NaN where a row lacks one).
struct Series {
  std::vector<double> time, holdup, remaining, mass;
};

Series read_series(const std::string& path) {
  Series s;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return s;
  std::vector<std::string> head;
  {
    std::stringstream hs(line);
    std::string c;
    while (std::getline(hs, c, ',')) head.push_back(c);
  }
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name || head[i].rfind(name + " [", 0) == 0) return static_cast<int>(i);
    return -1;
  };
  const int ct = col("time"), ch = col("mass_holdup"), cr = col("mass_holdup_remaining"), cm = col("mass_on_sieve");
  if (ct < 0 || cr < 0) return s;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) {
      try {
        v.push_back(std::stod(c));
      } catch (...) {
        v.push_back(std::numeric_limits<double>::quiet_NaN());
      }
    }
    auto at = [&](int k) { return k >= 0 && k < static_cast<int>(v.size()) ? v[k] : std::numeric_limits<double>::quiet_NaN(); };
    s.time.push_back(at(ct));
    s.holdup.push_back(at(ch));
    s.remaining.push_back(at(cr));
    s.mass.push_back(at(cm));
  }
  return s;
}


}  // namespace

bool case_complete(const std::string& dir) {
  const json j = read_summary(dir);
  return is_summary(j) && !interrupted(j);
}

CaseResult analyse_case(const std::string& dir) {
  CaseResult r;
  const std::string code = read_file_text(dir + "/sweep-exit");
  if (!code.empty()) {
    try {
      r.exit_code = std::stoi(code);
    } catch (...) {
    }
  }
  const json j = read_summary(dir);
  if (!is_summary(j)) {
    r.status = r.exit_code >= 0 ? "failed" : "missing";
    return r;
  }
  r.status = interrupted(j) ? "interrupted" : "complete";
  if (r.status == "complete" && r.exit_code < 0) r.exit_code = 0;
  r.holdup_start = number(j, "mass_holdup_start");
  r.holdup_end = number(j, "mass_holdup_end");
  r.wall_seconds = number(j, "wall_seconds");
  r.simulated_seconds = number(j, "simulated_seconds");
  r.steps = number(j, "steps");
  r.dt = number(j, "dt");
  const Series s = read_series(dir + "/series.csv");
  if (!s.time.empty()) {
    r.flow = linear_region_rate(s.time, s.remaining);
    r.flow_half_drop = half_drop_rate(s.time, s.remaining).rate;
    r.t_half = time_to_fraction(s.time, s.remaining, 0.5);
    // kg per unit of m_t, from the first row (mass_on_sieve / mass_holdup).
    if (!s.mass.empty() && s.holdup.front() > 0 && std::isfinite(s.mass.front()))
      r.flow_kg_s = r.flow.rate * s.mass.front() / s.holdup.front();
  }
  return r;
}

}  // namespace sievedem::sweep
