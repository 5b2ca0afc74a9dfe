// Walton–Braun tangential law after Mindlin–Deresiewicz (thesis 2.2.2, eq. 2-2-2..2-2-5;
// Walton & Braun 1986):
//   K_t = K0·(1 − (T − T*)/(μN − T*))^(1/3)   while the slip keeps its direction,
//   written in the frame of the current slip direction, where the thesis's "μN ± T*" is the sign
//   of T* (T* < 0 after a reversal, giving the μN + |T*| branch);
//   T* = the tangential force component at the last slip reversal (0 initially);
//   f_t(t) = project(f_t(t − dt)) − K_t·ΔS_t, then |f_t| ≤ μN (Coulomb).
// The previous force is projected onto the current tangent plane (figure 2.2). The thesis's
// eq. 2-2-2 also adds K0·ΔS_n, a component of the displacement along the contact normal; that
// would put a tangential force out of the tangent plane, so the increment used here is the
// in-plane part ΔS_t only (the normal part is the normal law's business).
#pragma once
#include "model/particles.hpp"

namespace sievedem {

struct WaltonBraunLaw {
  double k0 = 0.0;  // initial tangential stiffness, N/m
  double mu = 0.0;  // friction coefficient, 1
};

struct TangentialHistory {
  Vec3 force = Vec3::Zero();     // tangential force on particle i, N
  Vec3 slip_dir = Vec3::Zero();  // unit direction of the last slip increment
  double t_star = 0.0;           // N, signed in the frame of slip_dir
};

struct TangentialResult {
  Vec3 force = Vec3::Zero();
  bool sliding = false;  // Coulomb cap active
  double elastic_energy = 0.0;  // J, ½|f|²/K0: the energy an unloading at K0 would return
};

// n: unit contact normal (from i towards j); ds: relative tangential displacement of i's contact
// point with respect to j's over the step (m; only its in-plane part is used); normal_force ≥ 0.
TangentialResult walton_braun(const WaltonBraunLaw& law, double normal_force, const Vec3& n,
                              const Vec3& ds, TangentialHistory& history);

}  // namespace sievedem
