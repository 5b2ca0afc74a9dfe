// Mathematical constants shared by every folder (header-only, includes nothing of the project).
#pragma once

namespace sievedem {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace sievedem
