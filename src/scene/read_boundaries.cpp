#include "scene/read_boundaries.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "scene/keys.hpp"
#include "theory/vibration.hpp"

namespace sievedem::reading {

namespace {

// Boundary motion. Explicit amplitudes and frequencies, and the thesis's alpha and Gamma (whose
// amplitudes and frequencies must lie within the same bounds).
constexpr double kMaxVelocityAmplitude = 100;  // m/s
constexpr double kMaxFrequency = 1e6;          // Hz
constexpr double kMaxAlpha = 100;
constexpr double kMaxGamma = 1000;

BoundaryMotion read_motion(Table t, const std::string& kind_of, double sigma,
                           std::map<std::string, double>* given = nullptr) {
  BoundaryMotion m;
  if (t.has("alpha") || t.has("vn2") || t.has("gamma")) {
    t.refuse_unknown(keys::motion_thesis);
    // The thesis's parameters (section 3.0): velocity intensity α, normal share Vn², Γ = aω²/g.
    // Bounded like the explicit amplitudes (below): the thesis ran alpha = 0.25 .. 1 and Gamma = 30,
    // Richman and Wang's theory held for Gamma = 2.84 .. 56.5. Whether the integrator resolves the
    // motion (the floor's step and period against dt) is checked once dt is known (scene/build.cpp).
    const double alpha = t.number("alpha", between(0, kMaxAlpha, "1", true));
    const double vn2 = t.number("vn2", between(0, 3, "1"));
    const double gamma = t.number("gamma", between(0, kMaxGamma, "1", true));
    if (given) (*given)[t.key("alpha")] = alpha, (*given)[t.key("gamma")] = gamma;
    const double g = t.number("g", between(0, 1e3, "m/s^2", true), kDefaultGravity);
    const theory::BoundaryMotion a = theory::boundary_motion(alpha, vn2, gamma, sigma, g);
    const double vmax = *std::max_element(a.vamp.begin(), a.vamp.end());
    if (vmax > kMaxVelocityAmplitude)
      t.fail("alpha", fmt::format("{} gives a velocity amplitude of {:.4g} m/s (sigma = {:g} m)", show(t.raw("alpha")), vmax, sigma),
             fmt::format("0 < alpha <= {:.4g}: velocity amplitudes <= {:g} m/s, as sieve.motion.velocity_amplitude",
                         alpha * kMaxVelocityAmplitude / vmax, kMaxVelocityAmplitude));
    const double fmax = *std::max_element(a.frequency.begin(), a.frequency.end());
    if (fmax > kMaxFrequency)
      t.fail("gamma", fmt::format("{} gives a frequency of {:.4g} Hz", show(t.raw("gamma")), fmax),
             fmt::format("0 < gamma <= {:.4g} at this alpha: frequencies <= {:g} Hz, as sieve.motion.frequency",
                         gamma * kMaxFrequency / fmax, kMaxFrequency));
    for (int k = 0; k < 3; ++k) {
      m.velocity_amplitude[k] = a.vamp[k];
      m.frequency[k] = a.frequency[k];
    }
    const Vec3 ph = t.vec3("phase", between(-2 * kPi, 2 * kPi, "rad"), Vec3::Zero());
    for (int k = 0; k < 3; ++k) m.phase[k] = ph[k];
    t.finish(keys::motion_thesis);
    (void)kind_of;
    return m;
  }
  std::vector<std::string> valid = keys::motion;  // and the thesis's names, for suggestions
  valid.insert(valid.end(), {"alpha", "vn2", "gamma"});
  if (t.has("g")) t.fail("g", "given without alpha, vn2 and gamma", "g only with the thesis's alpha, vn2, gamma");
  t.refuse_unknown(valid);
  const Vec3 a = t.vec3("velocity_amplitude", between(-kMaxVelocityAmplitude, kMaxVelocityAmplitude, "m/s"), Vec3::Zero());
  const Vec3 f = t.vec3("frequency", between(0, kMaxFrequency, "Hz"), Vec3::Zero());
  const Vec3 ph = t.vec3("phase", between(-2 * kPi, 2 * kPi, "rad"), Vec3::Zero());
  for (int k = 0; k < 3; ++k) {
    m.velocity_amplitude[k] = a[k];
    m.frequency[k] = f[k];
    m.phase[k] = ph[k];
    // A mesh that drifts (constant velocity) has no bounded excursion for the bump search.
    if (kind_of == "sieve.motion" && a[k] != 0 && f[k] == 0)
      t.fail("frequency", (t.has("frequency") ? show(t.raw("frequency")) : std::string("none")) + " leaves axis " +
                              std::string(1, char('x' + k)) + " with a velocity amplitude but no vibration",
             "frequency > 0 (Hz) on each axis with a velocity amplitude (the mesh vibrates)");
  }
  t.finish(valid);
  return m;
}

}  // namespace

void read_box(Table& top, Model& m) {
  if (top.has("box")) {
    Table t = top.table("box");
    t.refuse_unknown(keys::box);
    std::array<bool, 3> per{false, false, false};
    if (t.has("periodic")) {
      const toml::value& p = t.raw("periodic");
      const std::string allowed = "array of axis names from \"x\", \"y\", \"z\"";
      if (!p.is_array()) t.fail("periodic", show(p), allowed);
      for (const auto& e : p.as_array()) {
        if (!e.is_string()) t.fail("periodic", show(p), allowed);
        const std::string ax = e.as_string().str;
        if (ax != "x" && ax != "y" && ax != "z") t.fail("periodic", show(p), allowed);
        per[ax[0] - 'x'] = true;
      }
    }
    m.box.periodic = per;
    m.box.lo = t.vec3("lo", between(-1e6, 1e6, "m"), Vec3::Zero());
    m.box.hi = t.vec3("hi", between(-1e6, 1e6, "m"), Vec3::Zero());
    for (int k = 0; k < 3; ++k) {
      if (per[k] && !(m.box.hi[k] > m.box.lo[k]))
        t.fail("hi", "hi <= lo on periodic axis " + std::string(1, char('x' + k)), "hi > lo on each periodic axis");
      if (!per[k] && m.box.hi[k] < m.box.lo[k])
        t.fail("hi", "hi < lo on axis " + std::string(1, char('x' + k)),
               "hi > lo where the box bounds an axis, hi = lo where it does not");
    }
    t.finish(keys::box);
  }
}

void read_sieve(Table& top, Scene& sc, const MaterialIndex& materials, double sigma_hint) {
  Model& m = sc.model;
  if (top.has("sieve")) {
    Table t = top.table("sieve");
    t.refuse_unknown(keys::sieve);
    SieveMesh sv;
    sv.lattice = t.choice<Lattice>("lattice", {{"rectangular", Lattice::rectangular}, {"triangular", Lattice::triangular}},
                                   Lattice::rectangular);
    sv.pitch = t.number("pitch", between(1e-6, 10, "m"));
    sv.apertures = static_cast<int>(t.integer("apertures", 1, 1000));
    if (sv.lattice == Lattice::triangular && sv.apertures % 2)
      t.fail("apertures", std::to_string(sv.apertures), "an even count for a triangular lattice (periodic rows)");
    const double factor = SieveMesh::aperture_factor(sv.lattice);
    if (t.has("aperture") && t.has("bump_diameter"))
      t.fail("bump_diameter", "given together with aperture", "aperture or bump_diameter, not both");
    if (t.has("aperture")) {
      const double s2 = t.number("aperture", between(0, factor * sv.pitch, "m", true, true));
      sv.bump_diameter = factor * sv.pitch - s2;
      sc.notes.push_back("sieve: aperture S2 = " + std::to_string(s2) + " m gives bump diameter db2 = " +
                         std::to_string(sv.bump_diameter) + " m");
    } else {
      sv.bump_diameter = t.number("bump_diameter", between(0, factor * sv.pitch, "m", true, true));
      sc.notes.push_back("sieve: bump diameter db2 = " + std::to_string(sv.bump_diameter) +
                         " m gives aperture S2 = " + std::to_string(sv.aperture()) + " m");
    }
    if (sv.bump_diameter > sv.pitch)
      t.fail(t.has("aperture") ? "aperture" : "bump_diameter", "bumps of diameter " + std::to_string(sv.bump_diameter) +
             " m overlap at pitch " + std::to_string(sv.pitch) + " m",
             "bump diameter <= pitch, i.e. aperture >= (factor - 1)·pitch");
    sv.floor_y = t.number("floor_y", between(-1e6, 1e6, "m"), 0.0);
    sv.material = default_material(t, "material", materials);
    if (t.has("motion")) sv.motion = read_motion(t.table("motion"), "sieve.motion", sigma_hint, &sc.motion_parameters);
    t.finish(keys::sieve);
    // The mesh fills the periodic cell in x and z.
    m.box.periodic[0] = m.box.periodic[2] = true;
    m.box.lo[0] = m.box.lo[2] = 0;
    m.box.hi[0] = sv.cell_x();
    m.box.hi[2] = sv.cell_z();
    m.sieve = sv;
  }
}

void read_walls(Table& top, Scene& sc, const MaterialIndex& materials, double sigma_hint) {
  Model& m = sc.model;
  for (Table t : top.tables("wall")) {
    t.refuse_unknown(keys::wall);
    PlaneWall w;
    t.choice<int>("kind", {{"plane", 0}}, 0);
    w.point = t.vec3("point", between(-1e6, 1e6, "m"));
    const Vec3 nrm = t.vec3("normal", between(-1e6, 1e6, "1"));
    if (nrm.norm() < 1e-12) t.fail("normal", "zero vector", "a non-zero direction");
    w.normal = nrm.normalized();
    w.material = default_material(t, "material", materials);
    if (t.has("motion")) w.motion = read_motion(t.table("motion"), "wall.motion", sigma_hint, &sc.motion_parameters);
    t.finish(keys::wall);
    m.walls.push_back(w);
  }
}

}  // namespace sievedem::reading
