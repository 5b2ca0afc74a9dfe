#include "contact/walton_normal.hpp"

#include <algorithm>

namespace sievedem {

NormalResult walton_normal(const WaltonNormalLaw& law, double alpha, double alpha_max) {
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

}  // namespace sievedem
