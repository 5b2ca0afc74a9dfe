// Walton's partially latching spring (thesis 2.2.1, eq. 2-2-1; Walton & Braun 1986).
//   loading    F1 = K1·α
//   unloading  F2 = K2·(α − α0),  α0 = α_max·(1 − K1/K2)
//   F = max(0, min(F1, F2)),  K2 = K1/e².
// The only history is α_max, the largest overlap of the current contact.
// Below α_max the contact runs elastically on the unloading line, so the law dissipates only when
// the overlap passes its previous maximum. With the history cleared at separation (α ≤ 0) a
// two-sphere impact rebounds with e = √(K1/K2) exactly and lasts t_c = (π/2)(1+e)√(m*/K1).
#pragma once
#include "model/material.hpp"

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

// α: current overlap (m); alpha_max: history before this evaluation (m).
NormalResult walton_normal(const WaltonNormalLaw& law, double alpha, double alpha_max);

}  // namespace sievedem
