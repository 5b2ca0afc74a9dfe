// Material parameters (immutable once a scene is built). SI units.
// Walton's partially latching spring (thesis 2.2.1): K1 loading, K2 = K1/e² unloading;
// Walton–Braun tangential law (thesis 2.2.2): K0 = ratk·K1 (eq. 2-2-3), Coulomb limit μN.
#pragma once
#include <string>

namespace sievedem {

enum class NormalModel {
  walton,               // history cleared when the spheres separate (α ≤ 0): e = √(K1/K2) exactly
  walton_thesis_reset,  // the thesis's literal rule: α0 reset as soon as F2 reaches zero (adds energy)
  hooke,                // linear spring–dashpot, LAMMPS gran/hooke/history (contact/normal_hooke.hpp)
  hertz,                // Hertz with Tsuji's dashpot, LAMMPS granular hertz/material + tsuji
};

enum class TangentialModel {
  none,          // no tangential force, no rotation
  walton_braun,  // Walton–Braun (thesis 2.2.2), K0 = ratk·K1
  history,       // linear shear history, LAMMPS gran/hooke/history (k_t, γ_t, μ, dampflag)
  mindlin,       // shear history with Mindlin's k_t = 8G*·a, LAMMPS granular tangential mindlin
};

// A law's name in a scene (`normal_model = "..."`, `tangential_model = "..."`); the laws list
// theirs in contact/registry.hpp, which defines these.
template <class E>
struct Named {
  const char* name;
  E model;
};
const char* to_string(NormalModel m);
const char* to_string(TangentialModel m);

struct Material {
  std::string name;
  double density = 0.0;                    // kg/m³
  double stiffness = 0.0;                  // K1, N/m
  double restitution = 1.0;                // e, 1
  double friction = 0.0;                   // μ, 1
  double tangential_stiffness_ratio = 0.0; // ratk = K0/K1, 1
  NormalModel normal_model = NormalModel::walton;
  // The peer-compatible laws (LAMMPS names in brackets). For hooke, `stiffness` is k_n [kn] and
  // `tangential_stiffness_ratio` k_t/k_n [kt = ratio·kn; LAMMPS's default 2/7].
  TangentialModel tangential_model = TangentialModel::walton_braun;  // acts when friction > 0
  double gamma_n = 0.0;                 // 1/s, hooke: F_n = k_n δ + m_eff γ_n δ̇ [gamman]
  double gamma_t = 0.0;                 // 1/s, history: η_t = m_eff γ_t [gammat]
  bool tangential_damping = true;       // history: false sets γ_t = 0 [dampflag]
  double youngs_modulus = 0.0;          // Pa, hertz / mindlin (HUGE_VAL: rigid)
  double poisson_ratio = 0.0;           // 1, hertz / mindlin
  double tangential_damping_ratio = 0.0;  // 1, mindlin: η_t = ratio·η_n [pair granular gammat]
  bool limit_damping = false;           // hooke / hertz: F_n clipped at 0 [limit_damping]

  double unloading_stiffness() const { return stiffness / (restitution * restitution); }  // K2, N/m
  double tangential_stiffness() const { return tangential_stiffness_ratio * stiffness; }  // K0, N/m
};

// Mindlin's ratio 2(1−ν)/(2−ν) for acrylic (ν ≈ 0.37): the default ratk (the thesis gives none).
constexpr double kDefaultTangentialStiffnessRatio = 2.0 * (1.0 - 0.37) / (2.0 - 0.37);

}  // namespace sievedem
