// What a contact law sees of a contact (ContactGeometry), what it keeps of it between evaluations
// (ContactHistory) and what it returns (ContactResult), alike for sphere–sphere, sphere–bump and
// sphere–wall contacts; a wall or bump is an infinite mass.
#pragma once
#include "core/state.hpp"

namespace sievedem {

// What a law reads of ContactGeometry beyond n and overlap (the force loop computes only that),
// and whether CVODE has its rate form (integrate/cvode_contact.hpp).
enum LawFlags : unsigned {
  kNeedsOverlapOnly = 0,
  kNeedsVelocity = 1,  // v (and dt)
  kNeedsMass = 2,      // m_eff
  kNeedsRadius = 4,    // r_eff
  kHasRateForm = 8,
};

// The base of a registry row (contact/registry.hpp): its parameters, its enum and its flags.
template <class P, class M, unsigned flags>
struct LawRow {
  using Params = P;
  using Model = M;
  static constexpr bool kVelocity = flags & kNeedsVelocity, kMass = flags & kNeedsMass, kRadius = flags & kNeedsRadius;
  static constexpr bool kRateForm = flags & kHasRateForm;
  static constexpr bool kActive = true;  // tangential rows: false for `none` (no force, no rotation)
};

struct ContactGeometry {
  Vec3 n = Vec3::Zero();     // unit normal from i towards the other body
  double overlap = 0.0;      // δ = α, m (> 0 in contact)
  Vec3 v = Vec3::Zero();     // velocity of i's contact point relative to the other body's, m/s
  double dt = 0.0;           // the tangential history advances by v·dt (0: evaluate only), s
  double m_eff = 0.0;        // m_i m_j/(m_i + m_j), or m_i against a wall or bump, kg
  double r_eff = 0.0;        // R_i R_j/(R_i + R_j), or R_i against a plane, m
};

// A normal law's answer, and what a tangential law may take of it.
struct NormalContact {
  double force = 0.0;           // N, > 0 repulsive (a dashpot can make it < 0)
  double damping = 0.0;         // η_n = the dashpot coefficient, kg/s (0 without one)
  double elastic_energy = 0.0;  // J
  double contact_radius = 0.0;  // m (Hertz only)
};

struct TangentialHistory {
  Vec3 force = Vec3::Zero();     // tangential force on particle i, N
  Vec3 slip_dir = Vec3::Zero();  // unit direction of the last slip increment (walton_braun)
  // One slot, read by the law that wrote it (a checkpoint stores it as one number):
  union {
    // walton_braun: τ* = T*/(μN) (1, |τ*| ≤ 1), signed in the frame of slip_dir, so that
    // T* = τ*·μN follows the normal force.
    double t_star = 0.0;
    // mindlin: the k_t = 8G*·a the force was made with (N/m), so that ξ = −force/kt.
    double kt;
  };
};

struct TangentialResult {
  Vec3 force = Vec3::Zero();
  bool sliding = false;         // Coulomb cap active
  double elastic_energy = 0.0;  // J, ½|f|²/k: the energy an unloading at the initial stiffness returns
};

// Everything a contact remembers between evaluations; cleared when the bodies separate.
struct ContactHistory {
  double alpha_max = 0.0;  // m
  TangentialHistory tangential;
  bool touching = false;
  // The same contact seen from the other body (a sort that swaps a pair's i and j): the force on
  // the other body is −f, its slip direction −ŝ, and τ*, signed in the frame of ŝ, and k_t stay.
  void swap_bodies() {
    tangential.force = -tangential.force;
    tangential.slip_dir = -tangential.slip_dir;
  }
};

struct ContactResult {
  Vec3 force = Vec3::Zero();    // on body i, N
  Vec3 tangential = Vec3::Zero();
  double normal_force = 0.0;    // N
  double elastic_energy = 0.0;  // J
  bool started = false;         // the contact began at this evaluation
};

}  // namespace sievedem
