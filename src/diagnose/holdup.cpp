#include "diagnose/holdup.hpp"

#include <cmath>

namespace sievedem {

double floor_height(const Model& m, double t) {
  if (m.sieve) return m.sieve->floor_y + m.sieve->motion.displacement(t).y();
  if (!m.walls.empty()) return m.walls[0].point.y() + m.walls[0].motion.displacement(t).y();
  return 0.0;
}

Holdup count_holdup(const State& s, const Particles& p, double floor_y) {
  Holdup h;
  const auto x = s.pos();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double v = 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
    h.volume_all += v;
    if (x(1, i) - floor_y > p.radius[i]) {
      h.on_sieve += 1;
      h.mass_on += p.mass[i];
      h.volume_on += v;
    }
  }
  return h;
}

}  // namespace sievedem
