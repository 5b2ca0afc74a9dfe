#include "procedure/packing.hpp"

#include <fstream>
#include <sstream>

#include "io/text_output.hpp"

namespace sievedem {

Packing read_packing(const std::string& path, const Scene& scene, int material) {
  std::ifstream in(path);
  if (!in) throw SceneError(path, 0, "(packing)", "cannot be opened", "a packing CSV written by `sievedem pour`");
  Packing pk;
  std::string line;
  int lineno = 0;
  std::vector<std::array<double, 11>> rows;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line.rfind("id,diameter,x,y,z", 0) != 0)
        throw SceneError(path, lineno, "(header)", line, "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz");
      header = true;
      continue;
    }
    std::array<double, 11> r{};
    std::stringstream ss(line);
    std::string cell;
    int c = 0;
    while (std::getline(ss, cell, ',') && c < 11) {
      char* end = nullptr;
      r[c] = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || !std::isfinite(r[c]))
        throw SceneError(path, lineno, "column " + std::to_string(c + 1), "\"" + cell + "\"", "a finite number");
      ++c;
    }
    if (c != 11) throw SceneError(path, lineno, "(row)", std::to_string(c) + " columns", "11 columns");
    if (!(r[1] > 0)) throw SceneError(path, lineno, "diameter", std::to_string(r[1]), "> 0 (m)");
    rows.push_back(r);
  }
  if (!header || rows.empty()) throw SceneError(path, lineno, "(packing)", "no particles", "a header and at least one row");
  pk.state = State(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    pk.particles.add(static_cast<int64_t>(r[0]), material, r[1], scene.model.materials[material].density);
    for (int k = 0; k < 3; ++k) {
      pk.state.pos()(k, i) = r[2 + k];
      pk.state.vel()(k, i) = r[5 + k];
      pk.state.omega()(k, i) = r[8 + k];
    }
  }
  return pk;
}

void write_packing(const std::string& path, const Particles& p, const State& s) { write_final_csv(path, p, s); }

void install_packing(Scene& scene, const Packing& packing) {
  scene.particles = packing.particles;
  scene.state = packing.state;
  resolve_time_step(scene);
}

}  // namespace sievedem
