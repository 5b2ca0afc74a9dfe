// Walton–Braun tangential law after Mindlin–Deresiewicz (thesis 2.2.2, eq. 2-2-2..2-2-5;
// Walton & Braun 1986):
//   K_t = K0·(1 − (T − T*)/(μN − T*))^(1/3)   while the slip keeps its direction,
//   written in the frame of the current slip direction, where the thesis's "μN ± T*" is the sign
//   of T* (T* < 0 after a reversal, giving the μN + |T*| branch);
//   T* = the tangential force component at the last slip reversal (0 initially), scaled with the
//   normal force while the contact lasts: T* := T*·N_new/N_old, kept within ±μN (Walton & Braun
//   1986; Walton 1993, Mech. Mater. 16:239 — the treatment of a changing normal force the thesis's
//   2.2.2 does not spell out). Stored as the ratio τ* = T*/(μN), |τ*| ≤ 1, which is that scaling
//   exactly (T* = τ*·μN at every N) and needs no record of the previous N;
//   f_t(t) = project(f_t(t − dt)) − K_t·ΔS_t, then |f_t| ≤ μN (Coulomb).
// The previous force is projected onto the current tangent plane (figure 2.2). The thesis's
// eq. 2-2-2 also adds K0·ΔS_n, a component of the displacement along the contact normal; that
// would put a tangential force out of the tangent plane, so the increment used here is the
// in-plane part ΔS_t only (the normal part is the normal law's business).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>

#include "contact/contact.hpp"
#include "contact/material.hpp"

namespace sievedem {

struct WaltonBraunLaw {
  double k0 = 0.0;  // initial tangential stiffness, N/m
  double mu = 0.0;  // friction coefficient, 1
};

namespace detail {
// ∛x for 0 < x ≤ 1, within 4 ulp of std::cbrt and without a division (glibc's goes through
// frexp/ldexp calls): y ≈ x^(−1/3) from the exponent-thirds bit trick (y bits = K − x bits/3, K
// chosen for the least relative error, 3.4 %), three Newton steps y ← y(4 − x·y³)/3, which need no
// division and square the relative error each time (3.4e-2 → 2.3e-3 → 1.1e-5 → 2.3e-10), then
// c = x·y² and one Newton step of c³ = x with 1/(3c²) = y²/3 (→ rounding). Its dependent chain is
// shorter than the Halley steps' with their divisions: ∛ sits on the critical path of every
// touching contact (the latency of one Walton–Braun contact, not the divider's throughput, bounds
// the force loop).
SIEVEDEM_INLINE double cbrt_unit(double x) {
  if (!(x > 1e-150)) return std::cbrt(x);  // the bit trick needs a normal number well above 0
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = 0x553ef0ff289dd796ULL - bits / 3;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int k = 0; k < 3; ++k) y = y * (4.0 / 3.0) - (y * (1.0 / 3.0)) * ((x * y) * (y * y));
  const double y2 = y * y;
  const double c = x * y2;
  return c - (c * c * c - x) * (y2 * (1.0 / 3.0));
}
}  // namespace detail

// The slip ratio of eq. 2-2-4, (T − T*)/(μN − T*) within [0, 1]: mu_n = μN, g = T = −F·ŝ the
// resistance along the slip direction ŝ, t_star = T* (N). μN − T* = 0 (τ* = 1, or μN = 0): the
// τ* → 1⁻ limit, 0 below T* and 1 at or above it.
SIEVEDEM_INLINE double walton_braun_slip_ratio(double mu_n, double g, double t_star) {
  const double span = mu_n - t_star;
  return span > 0.0 ? std::clamp((g - t_star) / span, 0.0, 1.0) : (g < t_star ? 0.0 : 1.0);
}

// n: unit contact normal (from i towards j); ds: relative tangential displacement of i's contact
// point with respect to j's over the step (m; only its in-plane part is used); normal_force ≥ 0.
// Inline: it is the innermost call of the force loop.
SIEVEDEM_INLINE TangentialResult walton_braun(const WaltonBraunLaw& law, double normal_force, const Vec3& n,
                                     const Vec3& ds, TangentialHistory& h) {
  TangentialResult r;
  const double mu_n = law.mu * normal_force;
  // Figure 2.2: the previous force projected onto the current tangent plane.
  Vec3 f = h.force - h.force.dot(n) * n;
  const Vec3 ds_t = ds - ds.dot(n) * n;
  const double step2 = ds_t.squaredNorm();
  if (step2 > 0.0) {
    // With len = |ΔS_t| and p = −f·ΔS_t = T·len (T = −f·ŝ the resistance along the slip, > 0 when f
    // opposes the motion), the slip ratio (T − T*)/(μN − T*) is (p − T*·len)/((μN − T*)·len): one
    // division on the way to the force (the latency of this chain bounds the force loop), and
    // ŝ = ΔS_t/len only for the history.
    const double len = std::sqrt(step2);
    const double p = -f.dot(ds_t);
    // Slip reversal, eq. 2-2-5 (ŝ_prev·ŝ < 0, the sign of ŝ_prev·ΔS_t): T* := T, as τ* = T/(μN)
    // kept within ±1 (the previous force was capped at the previous μN, which may exceed the
    // present one); μN = 0 leaves T = 0.
    if (h.slip_dir.dot(ds_t) < 0.0) h.t_star = mu_n > 0.0 ? std::clamp(p / (len * mu_n), -1.0, 1.0) : 0.0;
    // T* scaled with N (Walton & Braun 1986): T* = τ*·μN ≤ μN, so a falling N can no longer leave
    // T* above μN and the stiffness at exactly 0 below the cap. μN − T* = 0 (τ* = 1, or μN = 0):
    // the τ* → 1⁻ limit, 0 below T* and 1 at or above it (walton_braun_slip_ratio).
    const double t_star = h.t_star * mu_n;
    const double span = mu_n - t_star;
    const double excess = p - t_star * len;
    const double ratio = span > 0.0 ? std::clamp(excess / (span * len), 0.0, 1.0) : (excess < 0.0 ? 0.0 : 1.0);
    // eq. 2-2-4, 2-2-5. The cube root is skipped where it is exact: ratio 0 (first increment,
    // right after a reversal) and 1 (at the Coulomb limit).
    const double kt = ratio == 0.0 ? law.k0 : ratio == 1.0 ? 0.0 : law.k0 * detail::cbrt_unit(1.0 - ratio);
    f -= kt * ds_t;
    h.slip_dir = ds_t * (1.0 / len);
  }
  const double mag2 = f.squaredNorm();
  if (mag2 > mu_n * mu_n) {
    f *= mu_n / std::sqrt(mag2);
    r.sliding = true;
  }
  h.force = f;
  r.force = f;
  r.elastic_energy = law.k0 > 0.0 ? 0.5 * f.squaredNorm() / law.k0 : 0.0;
  return r;
}

// The registry row (contact/registry.hpp); ds = v·dt.
struct WaltonBraunTangential : LawRow<WaltonBraunLaw, TangentialModel, kNeedsVelocity | kHasRateForm> {
  static constexpr Named<TangentialModel> kNames[] = {{"walton_braun", TangentialModel::walton_braun}};

  // K0 = ratk·K1 (eq. 2-2-3) with the mean ratk and K1, the mean μ; none without a spring.
  static std::optional<Params> mix(const Material& a, const Material& b) {
    const double mean_k = 0.5 * (a.stiffness + b.stiffness);
    const double ratk = 0.5 * (a.tangential_stiffness_ratio + b.tangential_stiffness_ratio);
    if (!(ratk > 0.0)) return std::nullopt;
    return Params{ratk * mean_k, 0.5 * (a.friction + b.friction)};
  }
  static constexpr const char* kStiffnessSpring = "tangential spring K0";
  static double stiffness_bound(const Params& p) { return p.k0; }
  SIEVEDEM_INLINE static TangentialResult evaluate(const Params& p, const NormalContact& nc, const ContactGeometry& g,
                                                   TangentialHistory& h) {
    return walton_braun(p, std::abs(nc.force), g.n, g.v * g.dt, h);
  }
};


// ---- The law as a rate, for CVODE (integrate/cvode/) ----
// The discrete increment f ← project(f) − K_t·ΔS_t of walton_braun() becomes
//   dF/dt = −K_t·v_t − (F·dn/dt)·n                        (stick: |F| < μN)
// where v_t is the relative tangential velocity of the contact points and the second term is the
// continuous form of the projection onto the current tangent plane (it keeps F·n = 0 and leaves
// |F| unchanged). K_t = K0·(1 − (T − T*)/(μN − T*))^(1/3) as in walton_braun(), with T = −F·ŝ the
// resistance along the slip direction ŝ = v_t/|v_t|. While the Coulomb cap binds the force is
// μN along F's direction, whose magnitude follows μN and whose direction turns with the in-plane
// part of the stick rate:
//   force = μN·F̂,  dF/dt = μ·dN/dt·F̂ + (1 − F̂F̂ᵀ)(−K_t·v_t) − (F·dn/dt)·n   (slide)
// Sliding ends when the stick rate at the cap would move |F| slower than the cap moves:
//   m = F̂·(−K_t·v_t) − μ·dN/dt < 0.
// Regularisation. At the cap K_t → 0 like a cube root, so while μN grows under a steady slip the
// exact stick solution hugs the cap from below, |F| = μN − u, K0·(u/(μN − T*))^(1/3)·|v_t| = μ dN/dt,
// with stiffness (K0|v_t|)³/(3(μN − T*)(μ dN/dt)²), unbounded at the start of a contact (N → 0)
// and wherever dN/dt → 0; its right-hand side is not Lipschitz at u = 0, and error estimates of
// multistep methods fail there (BDF was seen to drift by 1e-2 at rtol = 1e-6 on an oblique
// impact). The rate form therefore uses K_t = K0·max(1 − (T − T*)/(μN − T*), δ)^(1/3) with δ the
// integrator's rtol: where the hugging lag would be below δ·(μN − T*) the force reaches the cap in
// finite time and slides (what walton_braun() does at any finite step), elsewhere the law is
// exact. The change is a force difference below δ·(μN − T*), within the requested accuracy.

// K_t (N/m), eq. 2-2-4/2-2-5, of the slip ratio walton_braun() uses: mu_n = μN, g = −F·ŝ,
// t_star = T*; `floor` bounds 1 − ratio from below (δ above). The root is std::cbrt (walton_braun()
// takes detail::cbrt_unit and skips it at ratio 0 and 1: the same K_t within 3 ulp).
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

}  // namespace sievedem
