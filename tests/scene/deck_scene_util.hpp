// The inclined deck of the [deck] and [feed] tests: one acrylic material (1200 kg/m³, K1 = 1.55e5 N/m,
// e = 0.9, μ = 0.8) and a mesh of pitch 0.01 m, 3 apertures across, S2 = 10.8 mm.
#pragma once
#include <string>

namespace sievedem {

// motion: the [sieve] table's motion line; deck: the [deck] table's body; rest: the tables after it.
inline std::string inclined_deck_scene(const std::string& motion, const std::string& deck, const std::string& rest) {
  return R"([[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
friction = 0.8

[sieve]
pitch = 0.01
apertures = 3
aperture = 0.0108
material = "a"
)" + motion + "\n\n[deck]\n" + deck + "\n\n" + rest;
}

}  // namespace sievedem
