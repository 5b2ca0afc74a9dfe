#include "io/text_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace sievedem {

std::string read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void write_final_csv(const std::string& path, const Particles& p, const State& s) {
  std::string out = std::string(kFinalCsvHeader) + "\n";
  const auto x = s.pos(), v = s.vel(), w = s.omega();
  for (std::size_t i = 0; i < s.size(); ++i)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", p.id[i], 2 * p.radius[i], x(0, i), x(1, i), x(2, i), v(0, i),
                       v(1, i), v(2, i), w(0, i), w(1, i), w(2, i));
  write_file_atomically(path, out);
}

}  // namespace sievedem
