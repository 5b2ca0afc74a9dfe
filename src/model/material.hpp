// Material parameters (immutable once a scene is built). SI units.
// Walton's partially latching spring (thesis 2.2.1): K1 loading, K2 = K1/e² unloading;
// Walton–Braun tangential law (thesis 2.2.2): K0 = ratk·K1 (eq. 2-2-3), Coulomb limit μN.
#pragma once
#include <string>

namespace sievedem {

enum class NormalModel {
  walton,               // history cleared when the spheres separate (α ≤ 0): e = √(K1/K2) exactly
  walton_thesis_reset,  // the thesis's literal rule: α0 reset as soon as F2 reaches zero (adds energy)
};

const char* to_string(NormalModel m);

struct Material {
  std::string name;
  double density = 0.0;                    // kg/m³
  double stiffness = 0.0;                  // K1, N/m
  double restitution = 1.0;                // e, 1
  double friction = 0.0;                   // μ, 1
  double tangential_stiffness_ratio = 0.0; // ratk = K0/K1, 1
  NormalModel normal_model = NormalModel::walton;

  double unloading_stiffness() const { return stiffness / (restitution * restitution); }  // K2, N/m
  double tangential_stiffness() const { return tangential_stiffness_ratio * stiffness; }  // K0, N/m
};

// Mindlin's ratio 2(1−ν)/(2−ν) for acrylic (ν ≈ 0.37): the default ratk (the thesis gives none).
constexpr double kDefaultTangentialStiffnessRatio = 2.0 * (1.0 - 0.37) / (2.0 - 0.37);

}  // namespace sievedem
