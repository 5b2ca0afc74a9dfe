// Constants of the closed-form models. theory/ is built below src/ (sievedem_theory, with only the
// project root on its include path), so it keeps its own π rather than src/core/constants.hpp.
#pragma once

namespace sievedem::theory {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace sievedem::theory
