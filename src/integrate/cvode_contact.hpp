// Frozen-mode pieces of the contact laws, for the CVODE integrator: each branch of the piecewise
// law as a smooth function of the state, so that the right-hand side of the ODE is smooth between
// two switching events (CVODE roots).
//
// Normal law, Walton's partially latching spring (thesis 2.2.1, eq. 2-2-1):
//   loading    N = K1·α                    (α ≥ α_max; α_max rises with α)
//   unloading  N = K2·(α − α0)             (α0 < α < α_max), α0 = α_max·(1 − K1/K2)
//   released   N = 0                       (0 < α ≤ α0: still overlapping, no force)
//   separated  N = 0, history cleared      (α ≤ 0)
// On a frozen branch the formula is continued beyond its domain (K1·α stays linear for α < 0),
// so CVODE's trial points near a switch see a smooth function; the switch itself is a root.
//
// Tangential law, Walton–Braun after Mindlin–Deresiewicz (thesis 2.2.2, eq. 2-2-2..2-2-5) as a
// rate: the discrete increment f ← project(f) − K_t·ΔS_t of walton_braun() becomes
//   dF/dt = −K_t·v_t − (F·dn/dt)·n                        (stick: |F| < μN)
// where v_t is the relative tangential velocity of the contact points and the second term is the
// continuous form of the projection onto the current tangent plane (it keeps F·n = 0 and leaves
// |F| unchanged). K_t = K0·(1 − (T − T*)/(μN − T*))^(1/3) exactly as in walton_braun(), with
// T = −F·ŝ the resistance along the slip direction ŝ = v_t/|v_t|. While the Coulomb cap binds the
// force is μN along F's direction, whose magnitude follows μN and whose direction turns with the
// in-plane part of the stick rate:
//   force = μN·F̂,  dF/dt = μ·dN/dt·F̂ + (1 − F̂F̂ᵀ)(−K_t·v_t) − (F·dn/dt)·n   (slide)
// Sliding ends when the stick rate at the cap would move |F| slower than the cap moves:
//   m = F̂·(−K_t·v_t) − μ·dN/dt < 0.
// Regularisation. At the cap K_t → 0 like a cube root, so while μN grows under a steady slip the
// exact stick solution hugs the cap from below, |F| = μN − u, K0·(u/(μN − T*))^(1/3)·|v_t| = μ dN/dt,
// with stiffness (K0|v_t|)³/(3(μN − T*)(μ dN/dt)²), unbounded at the start of a contact (N → 0)
// and wherever dN/dt → 0; its right-hand side is not Lipschitz at u = 0, and error estimates of
// multistep methods fail there (BDF was found to drift by 1e-2 at rtol = 1e-6 on an oblique
// impact). The integrator therefore uses K_t = K0·max(1 − (T − T*)/(μN − T*), δ)^(1/3) with δ
// its rtol: where the hugging lag would be below δ·(μN − T*) the force reaches the cap in finite
// time and slides (what walton_braun() does at any finite step), elsewhere the law is exact. The
// change is a force difference below δ·(μN − T*), i.e. within the requested relative accuracy.
#pragma once
#include <cstdint>

#include "contact/contact_law.hpp"
#include "boundary/motion.hpp"

namespace sievedem {

enum class NormalBranch : uint8_t { separated, loading, unloading, released };
const char* to_string(NormalBranch b);

// α0 = α_max·(1 − K1/K2), the overlap at which the unloading line reaches zero force (m).
inline double residual_overlap(const WaltonNormalLaw& law, double alpha_max) {
  return alpha_max * (1.0 - law.k1 / law.k2);
}

// Normal force on a frozen branch (N, repulsive > 0), continued linearly beyond its domain.
// alpha_max is ignored on the loading branch (there α_max = α).
double branch_force(const WaltonNormalLaw& law, NormalBranch b, double alpha, double alpha_max);

// dN/dα on a frozen branch (N/m).
double branch_stiffness(const WaltonNormalLaw& law, NormalBranch b);

// The branch a contact is on, decided from its overlap α, overlap rate α̇ and α_max (history):
// the normal-law part of walton_normal() with "loading" split by the sign of α̇. A contact at
// α ≥ α_max that is not approaching (α̇ ≤ 0) has finished loading: it is put on the unloading line
// from α_max = α, which gives the same force. Updates alpha_max (cleared when separated, set to α
// when loading). The thesis's reset variant restarts on the loading line where it would be released.
NormalBranch decide_branch(const WaltonNormalLaw& law, double alpha, double alpha_dot, double& alpha_max);

// Walton–Braun tangential stiffness K_t (N/m), eq. 2-2-4/2-2-5, the formula of walton_braun():
// mu_n = μN, g = −F·ŝ the resistance along the current slip direction, t_star = T*. `floor` bounds
// 1 − (T − T*)/(μN − T*) from below (0: walton_braun() exactly).
double walton_braun_stiffness(const WaltonBraunLaw& law, double mu_n, double g, double t_star, double floor = 0.0);

struct TangentialRate {
  Vec3 force = Vec3::Zero();  // tangential force on body i now (N)
  Vec3 rate = Vec3::Zero();   // dF/dt of the stored force (N/s)
  // m = F̂·(−K_t v_t) − μ dN/dt at the cap μN·F̂ (N/s): how fast the stick law would push the force
  // out through the cap, relative to the cap's own motion. While sliding, m < 0 ends sliding.
  double slide_margin = 0.0;
  double stored_norm = 0.0;   // |F| of the stored force in the tangent plane (N)
};

// The tangential force and its rate on a frozen stick/slide mode. n: unit normal (i → j),
// ndot: dn/dt, vrel: relative velocity of i's contact point with respect to j's, stored: the
// stored force (its normal component is ignored), N and N_dot: normal force and its rate,
// floor: the regularisation δ of K_t (above), t_star: τ* = T*/(μN) as in TangentialHistory (T* is
// scaled with N). On the stick branch a stored force beyond μN acts as μN (it can overshoot by the
// integration error).
TangentialRate tangential_rate(const WaltonBraunLaw& law, double normal_force, double normal_rate,
                               const Vec3& n, const Vec3& ndot, const Vec3& vrel, const Vec3& stored,
                               double t_star, bool sliding, double floor);

// The stick/slide mode decided from the state (integration without events, and initialisation):
// sliding when the stored force is at or beyond the cap μN and m ≥ 0.
bool decide_sliding(const WaltonBraunLaw& law, double normal_force, double normal_rate, const Vec3& n,
                    const Vec3& ndot, const Vec3& vrel, const Vec3& stored, double t_star, double floor);

// Prescribed boundary acceleration d/dt of BoundaryMotion::velocity (m/s²).
Vec3 boundary_acceleration(const BoundaryMotion& m, double t);

}  // namespace sievedem
