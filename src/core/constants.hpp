// Mathematical and physical constants shared by the simulator.
#pragma once

namespace sievedem {

inline constexpr double kPi = 3.14159265358979323846;
// m/s², the thesis's g: a scene's default where it gives no value (not the standard 9.80665, which
// would change every thesis figure).
inline constexpr double kDefaultGravity = 9.81;

}  // namespace sievedem
