#include "integrate/make_integrator.hpp"

#include "core/errors.hpp"
#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"

namespace sievedem {

std::unique_ptr<TimeIntegrator> make_integrator(const IntegratorSettings& ig, const Model& model,
                                                const std::string& source) {
  if (ig.kind == IntegratorKind::fixed) return std::make_unique<FixedStep>(ig.scheme, ig.dt);
  // CVODE needs each law's rate form and switching functions (cvode_supports: the registry's).
  for (const ContactLaw& law : model.laws)
    if (!cvode_supports(law))
      throw SceneError(source, 0, "integrator.kind", "\"cvode\" with a hooke/hertz normal or history/mindlin tangential law",
                       "normal_model walton or walton_thesis_reset, tangential walton_braun or none, or kind = \"fixed\"");
  CvodeSettings cs;
  cs.method = ig.method == CvodeMethod::bdf ? Multistep::bdf : ig.method == CvodeMethod::erk ? Multistep::erk : Multistep::adams;
  cs.rtol = ig.rtol;
  cs.atol = ig.atol;
  cs.max_step = ig.max_step;
  cs.events = ig.events;
  // step_size() before the first step: the run loop's output arithmetic needs it positive (it
  // rounds output times by half a step) and below any output interval.
  cs.nominal_step = 1e-6 * ig.contact_time;
  return std::make_unique<CvodeIntegrator>(cs);
}

}  // namespace sievedem
