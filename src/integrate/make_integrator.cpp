#include "integrate/make_integrator.hpp"

#include "integrate/fixed_step.hpp"

namespace sievedem {

std::unique_ptr<TimeIntegrator> make_integrator(const Scene& scene, Dynamics& dyn, State& s) {
  (void)dyn;
  (void)s;
  if (scene.integrator.kind == IntegratorKind::fixed)
    return std::make_unique<FixedStep>(scene.integrator.scheme, scene.integrator.dt);
  throw SceneError(scene.path, 0, "integrator.kind", "\"cvode\"", "\"fixed\" (CVODE is not built yet)");
}

}  // namespace sievedem
