#include "integrate/cvode.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "integrate/cvode/impl.hpp"

namespace sievedem {

bool cvode_supports(const ContactLaw& law) { return has_rate_form(law); }

CvodeIntegrator::CvodeIntegrator(CvodeSettings settings) : impl_(std::make_unique<Impl>(settings)) {
  if (!(settings.rtol > 0) || !(settings.atol > 0))
    throw std::invalid_argument("CvodeIntegrator: rtol and atol must be positive");
  // The error test admits a local error of √n_y·(rtol·V_s + atol·V) per velocity component and
  // step (n_y ≥ 18 for two spheres, so ≥ 4·rtol·V_s): at rtol > 1e-2 that is a large part of the
  // impact speed itself, no step of a contact is resolved, and the energy balance is noise (the
  // extremes grid found 1–14 % gained at rtol = 0.1, e = 0.5, exit 0). Refused before any step.
  if (settings.rtol > kCvodeMaxRtol)
    throw std::invalid_argument(fmt::format(
        "CvodeIntegrator: rtol = {:.3g} is too loose to resolve a contact (the error test then allows a velocity error of "
        "more than {:.0f} % of the impact speed per step): use rtol <= {:g}",
        settings.rtol, 100 * 4 * settings.rtol, kCvodeMaxRtol));
  if (settings.method == Multistep::erk && settings.rtol > kErkMaxRtol)
    throw std::invalid_argument(fmt::format(
        "CvodeIntegrator: rtol = {:.3g} is too loose for method erk (its long steps leave a contact unresolved and can gain "
        "energy): use rtol <= {:g}, or method adams",
        settings.rtol, kErkMaxRtol));
}
CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::advance(ForceField& dyn, State& s, double& t, double t_stop, EvaluationStats& stats) {
  impl_->advance(dyn, s, t, t_stop, stats);
}
const IntegratorCounters& CvodeIntegrator::counters() const { return impl_->ctr; }
std::string CvodeIntegrator::name() const {
  const Multistep m = impl_->set.method;
  std::string s = m == Multistep::bdf ? "cvode_bdf" : m == Multistep::erk ? "arkode_erk" : "cvode_adams";
  if (!impl_->set.events) s += "_noevents";
  return s;
}
void CvodeIntegrator::on_particle_removed(std::size_t) { impl_->stale = true; }
void CvodeIntegrator::on_particle_added(const Vec3&) {
  throw std::logic_error("CVODE with a growing particle count: the scene reader refuses [feed] with integrator.kind = \"cvode\"");
}
double CvodeIntegrator::step_size() const { return impl_->h_last > 0 ? impl_->h_last : impl_->set.nominal_step; }
const CvodeSettings& CvodeIntegrator::settings() const { return impl_->set; }
const CvodeCounters& CvodeIntegrator::cvode_counters() const { return impl_->cc; }
void CvodeIntegrator::log_events(bool on) { impl_->logging = on; }
void CvodeIntegrator::stall_budget(long steps) { impl_->stall_steps = steps; }
void CvodeIntegrator::event_budget(long steps) { impl_->event_steps = steps; }
const std::vector<CvodeEvent>& CvodeIntegrator::events() const { return impl_->log; }
CvodeIntegrator::Saved CvodeIntegrator::save() const { return impl_->save(); }
void CvodeIntegrator::resume(Saved saved) {
  impl_->resume_from = std::move(saved);
  impl_->resume_pending = true;
}

}  // namespace sievedem
