// Walton's partially latching spring (thesis 2.2.1, eq. 2-2-1; Walton & Braun 1986).
//   loading    F1 = K1·α
//   unloading  F2 = K2·(α − α0),  α0 = α_max·(1 − K1/K2)
//   F = max(0, min(F1, F2)),  K2 = K1/e².
// The only history is α_max, the largest overlap of the current contact.
// Below α_max the contact runs elastically on the unloading line, so the law dissipates only when
// the overlap passes its previous maximum. With the history cleared at separation (α ≤ 0) a
// two-sphere impact rebounds with e = √(K1/K2) exactly and lasts t_c = (π/2)(1+e)√(m*/K1).
#pragma once
#include <cstdint>

#include "contact/contact.hpp"
#include "contact/material.hpp"
#include "contact/time_step.hpp"

namespace sievedem {

struct WaltonNormalLaw {
  double k1 = 0.0;  // N/m
  double k2 = 0.0;  // N/m, ≥ k1
  NormalModel model = NormalModel::walton;
};

struct NormalResult {
  double force = 0.0;      // N, ≥ 0 (repulsive)
  double alpha_max = 0.0;  // m, history after this evaluation
  bool on_loading_line = false;
  double elastic_energy = 0.0;  // J, recoverable energy stored in the spring now
};

// α: current overlap (m); alpha_max: history before this evaluation (m). Inline: the force loop's
// innermost call.
SIEVEDEM_INLINE NormalResult walton_normal(const WaltonNormalLaw& law, double alpha, double alpha_max) {
  NormalResult r;
  if (alpha <= 0.0) return r;  // separated: history cleared
  if (alpha >= alpha_max) {
    // Loading past the previous maximum: F1 = K1 α ≤ F2 (eq. 2-2-1, case a).
    r.alpha_max = alpha;
    r.force = law.k1 * alpha;
    r.on_loading_line = true;
    r.elastic_energy = 0.5 * law.k1 * alpha * alpha * (law.k1 / law.k2);
    return r;
  }
  r.alpha_max = alpha_max;
  const double alpha0 = alpha_max * (1.0 - law.k1 / law.k2);
  const double f2 = law.k2 * (alpha - alpha0);
  if (f2 > 0.0) {
    r.force = f2;  // restoration or recompression below α_max (cases b, c)
    r.elastic_energy = 0.5 * f2 * f2 / law.k2;
    return r;
  }
  // The unloading force has reached zero while the spheres still overlap (α0 ≥ α > 0).
  if (law.model == NormalModel::walton_thesis_reset) {
    // Thesis 2.2.1: "α0 is initialized to zero automatically when F2 goes to zero". Taken
    // literally the contact restarts on the loading line from the current overlap, which pushes
    // the spheres apart again and returns energy that the default law keeps dissipated.
    r.alpha_max = 0.0;
  }
  return r;
}

// The registry row (contact/registry.hpp). walton_thesis_reset is a name of this row, not a row
// of its own: the same parameters, duration, stiffness bound and CVODE rate form, and the only
// difference, the α0 reset above, is one branch on `model` where F2 reaches zero.
struct WaltonNormal : LawRow<WaltonNormalLaw, NormalModel, kNeedsOverlapOnly | kHasRateForm> {
  static constexpr Named<NormalModel> kNames[] = {{"walton", NormalModel::walton},
                                                  {"walton_thesis_reset", NormalModel::walton_thesis_reset}};
  static constexpr const char* kDescription = "walton (partially latching spring)";

  // K1 the mean stiffness; the thesis's K2 = K1/e² with the mean restitution (exact when a == b,
  // every case of the thesis).
  static Params mix(const Material& a, const Material& b) {
    const double mean_k = 0.5 * (a.stiffness + b.stiffness);
    const double e = 0.5 * (a.restitution + b.restitution);
    return {mean_k, mean_k / (e * e), a.normal_model};
  }
  static double loading_stiffness(const Params& p) { return p.k1; }
  static constexpr const char* kStiffnessSpring = "normal unloading spring K2";
  static double stiffness_bound(const Params& p) { return p.k2; }
  static double duration(const Params& p, double m_eff) { return walton_contact_time(p.k1, p.k2, m_eff); }
  SIEVEDEM_INLINE static NormalContact evaluate(const Params& p, const ContactGeometry& g, ContactHistory& h) {
    const NormalResult nr = walton_normal(p, g.overlap, h.alpha_max);
    h.alpha_max = nr.alpha_max;
    NormalContact c;
    c.force = nr.force;
    c.elastic_energy = nr.elastic_energy;
    return c;
  }
};

// ---- The law on frozen branches, for CVODE (integrate/cvode/) ----
// Each branch as a smooth function of α, so that the right-hand side is smooth between two
// switching events (CVODE roots):
//   loading    N = K1·α                    (α ≥ α_max; α_max rises with α)
//   unloading  N = K2·(α − α0)             (α0 < α < α_max), α0 = α_max·(1 − K1/K2)
//   released   N = 0                       (0 < α ≤ α0: still overlapping, no force)
//   separated  N = 0, history cleared      (α ≤ 0)
// On a frozen branch the formula is continued beyond its domain (K1·α stays linear for α < 0),
// so CVODE's trial points near a switch see a smooth function; the switch itself is a root.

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

}  // namespace sievedem
