#include "integrate/fixed_step.hpp"

#include <algorithm>
#include <cmath>

namespace sievedem {

const char* to_string(Scheme s) {
  return s == Scheme::symplectic_euler ? "symplectic_euler" : "velocity_verlet";
}

// Element by element, so threads (large N only) change nothing in the result.
constexpr long kParallelParticles = 20000;

namespace {

// x_i += (h·c_i)·f_i for the 3-vectors of n particles (a kick: v += h F/m, or ω += h T/I).
// The arrays never alias (__restrict): the compiler then keeps c_i in a register and pairs the
// components in SSE2 registers (the same operations, the same bits).
// Below the threshold the loop is plain C++, not an OpenMP region with a false if clause: such a
// region still builds and frees a one-thread team (malloc, futex) at every call, ~1 µs, which was
// most of a two-sphere step.
void kick_block(double* __restrict x, const double* __restrict f, const double* __restrict c, long n, double h) {
  auto body = [=](long i) {
    const double a = h * c[i];
    x[3 * i] += a * f[3 * i];
    x[3 * i + 1] += a * f[3 * i + 1];
    x[3 * i + 2] += a * f[3 * i + 2];
  };
#if defined(SIEVEDEM_HAVE_OPENMP)
  if (n > kParallelParticles) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) body(i);
    return;
  }
#endif
  for (long i = 0; i < n; ++i) body(i);
}

}  // namespace

void FixedStep::kick(const ForceField& dyn, State& s, double h) const {
  const Particles& p = dyn.particles();
  const long n = static_cast<long>(s.size());
  kick_block(s.vel_ptr(), forces_.force.data(), p.inv_mass.data(), n, h);
  if (dyn.rotation()) kick_block(s.omega_ptr(), forces_.torque.data(), p.inv_inertia.data(), n, h);
}

namespace {
void drift(State& s, double dt) {
  double* x = s.pos_ptr();
  const double* v = s.vel_ptr();
  const long m = 3 * static_cast<long>(s.size());
#if defined(SIEVEDEM_HAVE_OPENMP)
  if (m > 3 * kParallelParticles) {  // (as kick_block: no OpenMP region for small beds)
#pragma omp parallel for schedule(static)
    for (long k = 0; k < m; ++k) x[k] += v[k] * dt;
    return;
  }
#endif
  for (long k = 0; k < m; ++k) x[k] += v[k] * dt;
}
}  // namespace

void FixedStep::step(ForceField& dyn, State& s, double& t, EvaluationStats& stats) {
  const double dt = dt_;
  if (scheme_ == Scheme::symplectic_euler) {
    // Forces at (x_n, v_n); the springs advance by v_n·dt, the drift that brought x_{n−1} to x_n.
    dyn.evaluate(t, t - 0.5 * dt, primed_ ? dt : 0.0, s, forces_, &stats);
    primed_ = true;
    kick(dyn, s, dt);
    drift(s, dt);
    t += dt;
    ++counters_.force_evaluations;
    const long sorts = dyn.sorts();
    if (dyn.maintain_neighbors(s, t, dt)) ++counters_.neighbor_rebuilds;
    if (dyn.sorts() != sorts) {  // this step's forces and stats name particles by their old indices
      dyn.reorder(forces_);
      dyn.renumber(stats);
    }
  } else {
    if (!primed_) {
      dyn.evaluate(t, t, 0.0, s, forces_, &stats);
      ++counters_.force_evaluations;
      primed_ = true;
    }
    kick(dyn, s, 0.5 * dt);
    drift(s, dt);
    t += dt;
    if (dyn.maintain_neighbors(s, t, dt)) ++counters_.neighbor_rebuilds;  // (a sort: forces and stats are made below)
    // The springs advance by v_{n+½}·dt, exactly the drift just made.
    dyn.evaluate(t, t - 0.5 * dt, dt, s, forces_, &stats);
    ++counters_.force_evaluations;
    kick(dyn, s, 0.5 * dt);
  }
  ++counters_.steps;
}

void FixedStep::on_particle_removed(std::size_t k) {
  for (auto* v : {&forces_.force, &forces_.torque})
    if (v->size() >= 3 * (k + 1)) v->erase(v->begin() + 3 * k, v->begin() + 3 * (k + 1));
}

void FixedStep::on_particle_added(const Vec3& force) {
  if (!primed_) return;  // the first step evaluates all forces anyway
  for (int c = 0; c < 3; ++c) forces_.force.push_back(force[c]);
  if (forces_.torque.size() + 3 == forces_.force.size())
    for (int c = 0; c < 3; ++c) forces_.torque.push_back(0.0);
}

StabilityBound stability_bound(const Model& m, const Particles& p) {
  StabilityBound b;
  if (p.size() == 0) return b;
  // The lightest particle against its partners: sphere–sphere (m* = m/2) and sphere–boundary
  // (m* = m). The tangential spring acts on the contact-point motion, whose effective inverse
  // mass for a solid sphere is (1 + R²m/I)/m = 3.5/m per body.
  double omega2 = 0;
  auto consider = [&](double w2, const std::string& what) {
    if (w2 > omega2) omega2 = w2, b.which = what;
  };
  std::size_t lightest = std::min_element(p.mass.begin(), p.mass.end()) - p.mass.begin();
  const double mass = p.mass[lightest];
  const int ma = p.material[lightest];
  auto visit = [&](const ContactLaw& law, double inv_m_normal, double inv_m_tangential,
                   const std::string& what) {
    // Hertz and Mindlin springs stiffen with the overlap: no bound without an impact speed.
    const StiffnessBound kn = normal_stiffness_bound(law), kt = tangential_stiffness_bound(law);
    consider(kn.k * inv_m_normal, what + " " + kn.spring);
    consider(kt.k * inv_m_tangential, what + " " + kt.spring);
  };
  for (std::size_t b2 = 0; b2 < m.materials.size(); ++b2)
    visit(m.law(ma, b2), 2.0 / mass, 7.0 / mass, "sphere-sphere");
  for (const auto& w : m.walls) visit(m.law(ma, w.material), 1.0 / mass, 3.5 / mass, "sphere-wall");
  if (m.sieve) visit(m.law(ma, m.sieve->material), 1.0 / mass, 3.5 / mass, "sphere-bump");
  b.omega = std::sqrt(omega2);
  b.dt_max = b.omega > 0 ? 2.0 / b.omega : HUGE_VAL;
  return b;
}

}  // namespace sievedem
