#include "run/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "integrate/make_integrator.hpp"

namespace sievedem {

Simulation::Simulation(const SimulationSetup& setup) : setup_(setup), state_(setup.state), watchdog_(setup.watchdog) {
  dyn_ = std::make_unique<ForceField>(setup_.model, setup_.particles, setup_.neighbor);
  integrator_ = make_integrator(setup_.integrator, setup_.model, setup_.path);
  // The spatial sort (neighbor/rebuild_rule.hpp): a fixed step's arrays only; CVODE and ARKODE
  // keep their history in the arrays' order.
  const auto* fixed = dynamic_cast<const FixedStep*>(integrator_.get());
  int every = setup_.neighbor.sort_every;
  if (every < 0) every = fixed && static_cast<int>(state_.size()) >= kSortParticles ? kDefaultSortEvery : 0;
  if (every > 0 && !fixed)
    throw std::invalid_argument("neighbor.sort_every = " + std::to_string(every) + " with the adaptive integrator " +
                                integrator_->name() + ": a sort is for a fixed step only (0, or leave it out)");
  if (every > 0) dyn_->set_sort_interval(every * fixed->dt());
  dyn_->rebuild_neighbors(state_, t_);
  const Model& m = setup_.model;
  for (int k = 0; k < 3; ++k)
    if (!m.box.periodic[k] && m.box.hi[k] > m.box.lo[k] && !(m.sieve && k == 1)) bounded_axes_.push_back(k);
  work_free_ = true;  // both integrators: CVODE's error test does not see a mislocated switch (issue 14)
  for (const auto& w : m.walls) work_free_ = work_free_ && !w.motion.moving();
  if (m.sieve) work_free_ = work_free_ && !m.sieve->motion.moving();
  for (const auto& mat : m.materials) work_free_ = work_free_ && mat.normal_model != NormalModel::walton_thesis_reset;
  if (m.gravity)
    for (int k = 0; k < 3; ++k) work_free_ = work_free_ && !(m.box.periodic[k] && (*m.gravity)[k] != 0);
}

Simulation::~Simulation() = default;

const char* contact_kind_name(int kind) {
  return kind == ContactEvent::pair ? "sphere-sphere" : kind == ContactEvent::bump ? "sphere-bump" : "sphere-wall";
}

uint64_t OverlapSummary::samples() const {
  uint64_t n = 0;
  for (uint64_t c : histogram) n += c;
  return n;
}

double OverlapSummary::quantile(double q) const {
  const uint64_t n = samples();
  if (n == 0) return 0.0;
  // The smallest bin whose cumulative count reaches ⌈q·n⌉ contact-steps.
  const double need = std::ceil(q * static_cast<double>(n));
  uint64_t run = 0;
  for (int b = 0; b < OverlapKindStats::kBins; ++b) {
    run += histogram[b];
    if (static_cast<double>(run) >= need) return std::min(OverlapKindStats::upper_edge(b), max_ratio);
  }
  return max_ratio;
}

void OverlapSummary::add(const OverlapKindStats& s, double dt) {
  for (int b = 0; b < OverlapKindStats::kBins; ++b) histogram[b] += s.histogram[b];
  max_ratio = std::max(max_ratio, s.max_ratio);
  if (s.max_ratio > kReportRatio) time_above += dt;
}

// What an overlap of alpha (m) between particle i and partner j of this kind compares with.
// The impact overlap: a head-on impact at closing speed v on the loading spring K1 reaches
// α_max = v·√(m*/K1) (a quarter period of ω1 = √(K1/m*)); v is the fastest approach the bed has
// now (two times its fastest sphere for a pair, the fastest sphere plus the boundary's speed
// amplitude for a bump or wall), a scale, not the speed of this contact's impact. The step:
// n = t_c/dt with the pair's own t_c, against the accuracy bound the scene reader applies
// (walton_restitution_error, fixed_step.hpp): within it, the step is not the cause.
std::string Simulation::overlap_cause(int kind, int i, int j, double alpha) const {
  const Particles& p = dyn_->particles();
  const Model& m = setup_.model;
  const bool pair = kind == ContactEvent::pair && j >= 0;
  const int mat_j = pair ? p.material[j] : kind == ContactEvent::bump && m.sieve ? m.sieve->material
                    : kind == ContactEvent::wall && j >= 0 && j < static_cast<int>(m.walls.size()) ? m.walls[j].material
                                                                                                  : p.material[i];
  const ContactLaw& law = m.law(p.material[i], mat_j);
  const double mstar = pair ? p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]) : p.mass[i];
  double vmax = 0;
  for (std::size_t k = 0; k < state_.size(); ++k) vmax = std::max(vmax, state_.vel().col(k).norm());
  double vb = 0;
  if (kind == ContactEvent::bump && m.sieve) {
    for (double a : m.sieve->motion.velocity_amplitude) vb += a * a;
  } else if (kind == ContactEvent::wall && j >= 0 && j < static_cast<int>(m.walls.size())) {
    for (double a : m.walls[j].motion.velocity_amplitude) vb += a * a;
  }
  const double v = pair ? 2 * vmax : vmax + std::sqrt(vb);
  const double k1 = loading_stiffness(law);
  std::string out;
  if (k1 > 0 && v > 0) {
    const double a_imp = v * std::sqrt(mstar / k1);
    out += fmt::format("alpha is {:.3g} x the impact overlap v*sqrt(m*/K1) = {:.3g} m of the fastest approach in the bed now (v = {:.3g} m/s); ",
                       alpha / a_imp, a_imp, v);
  }
  bool step_ok = true;
  if (const auto* fs = dynamic_cast<const FixedStep*>(integrator_.get())) {
    const double tc = contact_duration(law, mstar), n = tc / fs->dt();
    if (law.normal_model == NormalModel::walton && tc > 0) {
      const double err = walton_restitution_error(std::sqrt(law.normal.k1 / law.normal.k2), n);
      step_ok = err <= kMaxRestitutionError;
      out += fmt::format("dt = {:g} s resolves this contact in n = {:.3g} steps (predicted restitution error {:.2g} %, {} its {:g} % accuracy bound)",
                         fs->dt(), n, 100 * err, step_ok ? "within" : "beyond", 100 * kMaxRestitutionError);
    } else if (tc > 0) {
      out += fmt::format("dt = {:g} s resolves this contact in n = {:.3g} steps", fs->dt(), n);
    } else {
      out += fmt::format("dt = {:g} s", fs->dt());
    }
  } else {
    out += fmt::format("the step is adaptive ({}, rtol = {:g})", integrator_->name(), setup_.integrator.rtol);
  }
  if (!step_ok) return out + ": the time step is too large for this contact";
  return out + ": not the time step; the spheres are too soft for this impact or load (raise the stiffness, or watchdog.max_overlap)";
}

void Simulation::fault(NumericalFault::Kind kind, const std::string& what, std::vector<int64_t> ids) const {
  auto snapshot = std::make_shared<FaultSnapshot>(FaultSnapshot{dyn_->particles(), state_});
  throw NumericalFault(kind, what, t_, integrator_->counters().steps, std::move(ids), std::move(snapshot));
}

// Total energy (J) for the watchdog: kinetic, rotational, elastic (the springs of the last force
// evaluation) and gravitational potential; *scale gets E_kin + E_rot + E_elastic + Σ m |g| d.
double Simulation::energy(const EvaluationStats& stats, double* scale) const {
  const Particles& p = dyn_->particles();
  const Vec3 g = setup_.model.gravity ? *setup_.model.gravity : Vec3::Zero();
  const double gn = g.norm();
  double motion = stats.elastic_energy, potential = 0, lift = 0;
  const auto x = state_.pos(), v = state_.vel(), w = state_.omega();
  for (std::size_t i = 0; i < state_.size(); ++i) {
    motion += 0.5 * p.mass[i] * v.col(i).squaredNorm() + 0.5 / p.inv_inertia[i] * w.col(i).squaredNorm();
    potential -= p.mass[i] * g.dot(x.col(i));
    lift += p.mass[i] * gn * 2 * p.radius[i];
  }
  *scale = motion + lift;
  return motion + potential;
}

namespace {

// Whether all m values are finite: a non-finite double has all exponent bits set (IEEE 754), and
// adding one exponent step to its exponent field then carries into bit 63; an integer OR over
// the array, which the compiler vectorises (the per-element std::isfinite with its branch was
// 4 % of the thesis bed's step, issue 15).
bool all_finite(const double* y, std::size_t m) {
  constexpr uint64_t kExp = 0x7ff0000000000000ull, kOne = 0x0010000000000000ull;
  // Four accumulators: with one, each element's OR waits on the previous one's (a dependency
  // chain through the whole array, run every step).
  uint64_t any[4] = {0, 0, 0, 0};
  std::size_t k = 0;
  for (; k + 4 <= m; k += 4)
    for (int q = 0; q < 4; ++q) {
      uint64_t b;
      std::memcpy(&b, y + k + q, sizeof b);
      any[q] |= (b & kExp) + kOne;
    }
  for (; k < m; ++k) {
    uint64_t b;
    std::memcpy(&b, y + k, sizeof b);
    any[0] |= (b & kExp) + kOne;
  }
  return ((any[0] | any[1] | any[2] | any[3]) >> 63) == 0;
}

}  // namespace

void Simulation::check(const EvaluationStats& stats) {
  const Particles& p = dyn_->particles();
  const long step = integrator_->counters().steps;
  const auto& y = state_.data();
  const bool finite = all_finite(y.data(), 9 * state_.size());
  for (std::size_t k = 0; !finite && k < 9 * state_.size(); ++k)
    if (!std::isfinite(y[k])) {
      const std::size_t i = (k % (3 * state_.size())) / 3;
      const char* what[] = {"position", "velocity", "angular velocity"};
      fault(NumericalFault::Kind::non_finite,
            fmt::format("non-finite {} of particle id {} ({}) at t = {:.9g} s, step {}", what[k / (3 * state_.size())],
                        p.id[i], y[k], t_, step),
            {p.id[i]});
    }
  for (int kind = 0; kind < 3; ++kind) {
    const OverlapKindStats& o = stats.overlap[kind];
    if (!(o.max_ratio > watchdog_.max_overlap_ratio)) continue;
    const int i = o.particle, j = o.partner;
    const int64_t id = i >= 0 ? p.id[i] : -1;
    std::vector<int64_t> ids{id};
    std::string partner;
    if (kind == ContactEvent::pair) {
      partner = fmt::format("particle id {}", j >= 0 ? p.id[j] : -1);
      if (j >= 0) ids.push_back(p.id[j]);
    } else {
      partner = fmt::format("{} {}", kind == ContactEvent::bump ? "sieve bump" : "wall", j);
    }
    const double d = i < 0 ? 0.0 : kind == ContactEvent::pair && j >= 0 ? 2 * std::min(p.radius[i], p.radius[j]) : 2 * p.radius[i];
    fault(NumericalFault::Kind::overlap,
          fmt::format("overlap of particle id {} with {} ({} contact) reached {:.3g} of {} (alpha = {:.3g} m, limit {:.3g}) at t = {:.9g} s, step {}{}",
                      id, partner, contact_kind_name(kind), o.max_ratio,
                      kind == ContactEvent::pair ? "the smaller sphere diameter" : "the sphere's diameter", o.max_ratio * d,
                      watchdog_.max_overlap_ratio, t_, step, i >= 0 ? ": " + overlap_cause(kind, i, j, o.max_ratio * d) : ""),
          std::move(ids));
  }
  if (watchdog_.check_bounds)
    for (int k : bounded_axes_) {
      const double lo = setup_.model.box.lo[k], hi = setup_.model.box.hi[k];
      for (std::size_t i = 0; i < state_.size(); ++i) {
        const double xk = state_.pos()(k, i);
        if (!(xk >= lo && xk <= hi))
          fault(NumericalFault::Kind::left_box,
                fmt::format("particle id {} left the box: {} = {:.9g} m outside [{:.9g}, {:.9g}] m (velocity {:.6g} m/s) at t = {:.9g} s, step {}",
                            p.id[i], char('x' + k), xk, lo, hi, state_.vel()(k, i), t_, step),
                {p.id[i]});
      }
    }
  if (work_free_ && watchdog_.max_energy_rise > 0) {
    double scale = 0;
    const double e = energy(stats, &scale);
    if (energy_fresh_) {
      energy_fresh_ = false;
      energy_min_ = e;
      energy_scale_ = scale;
    }
    energy_min_ = std::min(energy_min_, e);
    if (e - energy_min_ > watchdog_.max_energy_rise * energy_scale_) {
      // The particle that gained most kinetic energy is the likeliest culprit.
      std::size_t worst = 0;
      double ke = -1;
      for (std::size_t i = 0; i < state_.size(); ++i) {
        const double k = 0.5 * p.mass[i] * state_.vel().col(i).squaredNorm();
        if (k > ke) ke = k, worst = i;
      }
      fault(NumericalFault::Kind::energy_growth,
            fmt::format("total energy grew by {:.6g} J above its lowest value {:.9g} J with no work done on the particles, more than {:.3g} × the energy scale {:.6g} J, at t = {:.9g} s, step {}; the fastest particle is id {} ({:.6g} J kinetic): an unstable time step or contact law",
                        e - energy_min_, energy_min_, watchdog_.max_energy_rise, energy_scale_, t_, step,
                        state_.size() ? p.id[worst] : -1, ke),
            {state_.size() ? p.id[worst] : -1});
    }
  }
}

void Simulation::run_until(double t_end, double interval, Observer* obs,
                           const std::function<void(double)>& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_report = wall0;
  const double t_start = t_;
  // A fixed step lands on output times by counting steps; an adaptive one is stopped at them.
  // Output times are multiples of `interval` from t = 0, whatever t_end is, so that a run cut
  // into pieces (checkpoints, restarts) outputs at the same times as one that never stopped.
  // A time within half a step of an output time counts as that output time (already done).
  // The step size is read at each call: an adaptive integrator's changes from step to step.
  auto next_output = [&](double t) {
    const double half = 0.5 * integrator_->step_size();
    return interval > 0 ? interval * (std::floor((t + half) / interval) + 1) : HUGE_VAL;
  };
  double t_out = next_output(t_);
  energy_fresh_ = true;  // forces, radii or particles may have changed since the last call
  EvaluationStats stats;
  long k = 0;
  while (t_ < t_end - 0.5 * integrator_->step_size()) {
    if (stop_ && stop_->load()) break;
    const double t_before = t_;
    integrator_->advance(*dyn_, state_, t_, std::min(t_out, t_end), stats);
    for (int kind = 0; kind < 3; ++kind) overlap_[kind].add(stats.overlap[kind], t_ - t_before);
    check(stats);
    if (obs) obs->on_step(*this, stats);  // before removals: stats hold this step's indices
    if (setup_.model.sieve) {
      auto gone = remove_passed();
      if (!gone.empty()) energy_fresh_ = true;  // a removed sphere takes its energy with it
      passages_.insert(passages_.end(), gone.begin(), gone.end());
    }
    if (setup_.model.discharge_x) {
      auto out = remove_discharged();
      if (!out.empty()) energy_fresh_ = true;
      discharges_.insert(discharges_.end(), out.begin(), out.end());
    }
    if (feed_) feed_(*this);
    if (interval > 0 && t_ >= t_out - 0.5 * integrator_->step_size()) {
      if (obs) obs->on_output(*this);
      t_out = next_output(t_out);
    }
    if (progress && (++k & 255) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_report).count() > 0.1) {
        last_report = now;
        progress((t_ - t_start) / (t_end - t_start));
      }
    }
  }
  if (progress) progress(1.0);
  wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

std::vector<Simulation::Passed> Simulation::remove_passed() {
  std::vector<Passed> out;
  if (!setup_.model.sieve) return out;
  const double floor_y = setup_.model.sieve->floor_y + setup_.model.sieve->motion.displacement(t_).y();
  for (std::size_t i = state_.size(); i-- > 0;) {
    const double r = dyn_->particles().radius[i];
    if (state_.pos()(1, i) < floor_y - 2 * r) {
      out.push_back({dyn_->particles().id[i], t_, state_.vel().col(i), state_.pos().col(i)});
      dyn_->remove_particle(state_, i);
      integrator_->on_particle_removed(i);
    }
  }
  return out;
}

std::vector<Simulation::Passed> Simulation::remove_discharged() {
  std::vector<Passed> out;
  if (!setup_.model.discharge_x) return out;
  // Past the end and not already dropping through the mesh plane (those leave as passed, below it).
  const double end = *setup_.model.discharge_x;
  const double floor_y = setup_.model.sieve ? setup_.model.sieve->floor_y + setup_.model.sieve->motion.displacement(t_).y() : -HUGE_VAL;
  for (std::size_t i = state_.size(); i-- > 0;)
    if (state_.pos()(0, i) > end && state_.pos()(1, i) > floor_y - dyn_->particles().radius[i]) {
      out.push_back({dyn_->particles().id[i], t_, state_.vel().col(i), state_.pos().col(i)});
      dyn_->remove_particle(state_, i);
      integrator_->on_particle_removed(i);
    }
  return out;
}

void Simulation::add_particle(int64_t id, int material, double diameter, const Vec3& x, const Vec3& v) {
  dyn_->add_particle(state_, id, material, diameter, x, v);
  const Particles& p = dyn_->particles();
  const Vec3 g = setup_.model.gravity ? *setup_.model.gravity : Vec3::Zero();
  integrator_->on_particle_added(p.mass.back() * g);
  energy_fresh_ = true;  // the new sphere brings its energy
}

}  // namespace sievedem
