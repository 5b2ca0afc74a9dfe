#include "contact/normal_walton.hpp"

namespace sievedem {

const char* to_string(NormalBranch b) {
  switch (b) {
    case NormalBranch::separated: return "separated";
    case NormalBranch::loading: return "loading";
    case NormalBranch::unloading: return "unloading";
    case NormalBranch::released: return "released";
  }
  return "?";
}

double branch_force(const WaltonNormalLaw& law, NormalBranch b, double alpha, double alpha_max) {
  switch (b) {
    case NormalBranch::loading: return law.k1 * alpha;                                        // F1
    case NormalBranch::unloading: return law.k2 * (alpha - residual_overlap(law, alpha_max));  // F2
    default: return 0.0;
  }
}

double branch_stiffness(const WaltonNormalLaw& law, NormalBranch b) {
  switch (b) {
    case NormalBranch::loading: return law.k1;
    case NormalBranch::unloading: return law.k2;
    default: return 0.0;
  }
}

NormalBranch decide_branch(const WaltonNormalLaw& law, double alpha, double alpha_dot, double& alpha_max) {
  const NormalResult r = walton_normal(law, alpha, alpha_max);
  alpha_max = r.alpha_max;
  if (alpha <= 0.0) return NormalBranch::separated;
  if (r.on_loading_line) {
    if (alpha_dot > 0.0) return NormalBranch::loading;
    return NormalBranch::unloading;  // α_max = α: the end of loading
  }
  if (r.force > 0.0) return NormalBranch::unloading;
  // F2 ≤ 0 while overlapping. walton_normal has already cleared α_max for the thesis's variant,
  // which then restarts on the loading line.
  if (law.model == NormalModel::walton_thesis_reset) return alpha_dot > 0.0 ? NormalBranch::loading : NormalBranch::unloading;
  return NormalBranch::released;
}

}  // namespace sievedem
