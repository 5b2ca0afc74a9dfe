#include "io/text_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

namespace sievedem {

void write_final_csv(const std::string& path, const Particles& p, const State& s) {
  std::string out = "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n";
  out += "# units: id 1, diameter m, x y z m, vx vy vz m/s, wx wy wz rad/s\n";
  const auto x = s.pos(), v = s.vel(), w = s.omega();
  for (std::size_t i = 0; i < s.size(); ++i)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", p.id[i], 2 * p.radius[i], x(0, i), x(1, i), x(2, i), v(0, i),
                       v(1, i), v(2, i), w(0, i), w(1, i), w(2, i));
  write_file_atomically(path, out);
}

JsonValue json_number(double v) { return JsonValue{false, v, {}}; }
JsonValue json_string(std::string s) { return JsonValue{true, 0, std::move(s)}; }

void write_summary_json(const std::string& path, const std::vector<std::pair<std::string, JsonValue>>& fields) {
  std::string out = "{\n";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto& [k, v] = fields[i];
    std::string val;
    if (v.is_string) {
      val = "\"";
      for (char c : v.text) {
        if (c == '"' || c == '\\') val += '\\';
        if (c == '\n') { val += "\\n"; continue; }
        val += c;
      }
      val += "\"";
    } else {
      val = std::isfinite(v.number) ? fmt::format("{}", v.number) : "null";
    }
    out += fmt::format("  \"{}\": {}{}\n", k, val, i + 1 < fields.size() ? "," : "");
  }
  out += "}\n";
  write_file_atomically(path, out);
}

}  // namespace sievedem
