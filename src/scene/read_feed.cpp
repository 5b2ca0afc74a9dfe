#include "scene/read_feed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"
#include "scene/keys.hpp"
#include "scene/read_particles.hpp"

namespace sievedem::reading {

namespace {

// Inclinations of industrial screens run 0 to about 30 degrees; past 45 degrees gravity's component
// along the deck exceeds its normal one (tan θ > 1, above any friction coefficient the scenes use),
// so the bed slides off as a free chute flow rather than being screened.
constexpr double kMaxInclinationDeg = 45;
// The pool of drawn feed diameters: rate · duration over the lightest sphere's mass, at most this.
constexpr double kMaxFeedSpheres = 1e7;

}  // namespace

double motion_excursion(const BoundaryMotion& m, int k) {
  if (m.velocity_amplitude[k] == 0) return 0;
  const double w = 2 * kPi * m.frequency[k];
  if (w == 0) return HUGE_VAL;
  return std::abs(m.velocity_amplitude[k]) / w * (1 + std::abs(std::sin(m.phase[k])));
}

void read_deck(Table& top, Scene& sc, const MaterialIndex& materials) {
  (void)materials;
  if (!top.has("deck")) return;
  Table t = top.table("deck");
  t.refuse_unknown(keys::deck);
  Model& m = sc.model;
  if (!m.sieve) t.fail("inclination", "a [deck] without a [sieve]", "a [sieve] table: the deck is the sieve mesh, tilted");
  if (m.gravity)
    t.fail("inclination", "given together with the top-level gravity vector",
           "either gravity = [gx, gy, gz] or [deck] inclination (gravity g (sin θ, −cos θ, 0) tilted by it), not both");
  DeckSettings d;
  const double deg = t.number("inclination", between(0, kMaxInclinationDeg, "deg"));
  d.inclination = deg * kPi / 180;
  d.g = t.number("g", between(0, 1e3, "m/s^2", true), kDefaultGravity);
  SieveMesh& sv = *m.sieve;
  d.apertures_along = static_cast<int>(t.integer("apertures_along", 1, 100000, sv.apertures));
  t.finish(keys::deck);
  sv.apertures_x = d.apertures_along;
  d.length = sv.cell_x();
  // Gravity tilted instead of the mesh: the flow runs towards +x, the deck normal is +y.
  m.gravity = Vec3(d.g * std::sin(d.inclination), -d.g * std::cos(d.inclination), 0.0);
  // Open along x: neither periodic nor bounded by the box (lo = hi), the back plate and the
  // discharge end bound it.
  m.box.periodic[0] = false;
  m.box.lo[0] = m.box.hi[0] = 0;
  PlaneWall back;
  back.point = Vec3(0.0, sv.floor_y, 0.0);
  back.normal = Vec3(1.0, 0.0, 0.0);
  back.material = sv.material;
  back.motion = sv.motion;  // part of the deck: it moves with the mesh
  m.walls.push_back(back);
  m.discharge_x = d.length;
  sc.notes.push_back(fmt::format("deck: inclination {:g} deg, gravity ({:.6g}, {:.6g}, 0) m/s^2, length L = {:g} m "
                                 "({} apertures), back plate at x = 0, discharge at x > L",
                                 deg, (*m.gravity)[0], (*m.gravity)[1], d.length, d.apertures_along));
  sc.deck = d;
}

void read_feed(Table& top, Scene& sc, const MaterialIndex& materials) {
  if (!top.has("feed")) return;
  Table t = top.table("feed");
  t.refuse_unknown(keys::feed);
  const Model& m = sc.model;
  if (!sc.deck) t.fail("rate", "a [feed] without a [deck]", "a [deck] table: the feed inserts onto an inclined deck");
  if (top.has("pour"))
    t.fail("rate", "given together with a [pour] table",
           "[feed] alone: a fed deck starts empty (or from [[particle]] entries); its sizes are the feed's own keys");
  if (sc.integrator.kind == IntegratorKind::cvode)
    t.fail("rate", "with integrator.kind = \"cvode\"",
           "integrator.kind = \"fixed\": CVODE's state vector and its history would be rebuilt at every insertion "
           "(a re-initialisation per sphere), so a feed is refused with it");
  if (sc.output.checkpoint_interval > 0)
    t.fail("rate", fmt::format("with output.checkpoint_interval = {:g} s", sc.output.checkpoint_interval),
           "output.checkpoint_interval = 0: a fed run cannot be checkpointed (the feed's state is not in the "
           "checkpoint), rerun it instead");
  FeedSettings f;
  f.rate = t.number("rate", between(0, 100, "kg/s", true));
  const SieveMesh& sv = *m.sieve;
  const double L = sc.deck->length;
  f.length = t.number("length", between(0, L, fmt::format("m, within the deck length L = {:g} m", L), true), 0.25 * L);
  f.seed = static_cast<uint64_t>(t.integer("seed", 0, (1L << 62), 1));
  f.velocity = t.vec3("velocity", between(-100, 100, "m/s"), Vec3::Zero());
  f.window_start = t.number("window_start", between(0, sc.duration, fmt::format("s, within run.duration = {:g} s", sc.duration), false, true),
                            0.5 * sc.duration);
  PourSettings& p = f.size;
  p.material = default_material(t, "material", materials);
  p.seed = f.seed;
  p.count = 1;
  read_size_distribution(t, p, materials, m);
  // The pool: the mass fed by t is below rate·t plus one sphere, so rate·duration over the lightest
  // sphere's mass, plus one, bounds the count inserted.
  double m_min = HUGE_VAL, d_max = 0;
  if (!p.polydisperse()) {
    m_min = m.materials[p.material].density * kPi * std::pow(p.diameter, 3) / 6;
    d_max = p.diameter;
  } else if (p.size.law == SizeLaw::discrete) {
    for (std::size_t k = 0; k < p.size.diameters.size(); ++k)
      m_min = std::min(m_min, m.materials[p.size.materials[k]].density * kPi * std::pow(p.size.diameters[k], 3) / 6);
    d_max = p.size.diameters.back();
  } else {
    m_min = m.materials[p.material].density * kPi * std::pow(p.size.min, 3) / 6;
    d_max = p.size.max;
  }
  const double pool = std::floor(f.rate * sc.duration / m_min) + 2;
  if (!(pool <= kMaxFeedSpheres))
    t.fail("rate", fmt::format("{:g} kg/s over run.duration = {:g} s: up to {:.3g} spheres of the lightest mass {:.3g} kg",
                               f.rate, sc.duration, pool, m_min),
           fmt::format("at most {:g} spheres fed in a run (a smaller rate or duration)", kMaxFeedSpheres));
  p.count = static_cast<int>(pool);
  if (p.polydisperse()) {
    draw_diameters(p.size, p.seed, p.count, p.material, p.diameters, p.materials);
    double sum = 0;
    for (double x : p.diameters) sum += x;
    p.diameter = sum / p.diameters.size();
  }
  // The band: above the mesh's bump tops at their highest, at least one largest sphere tall.
  const std::string heights_allowed =
      fmt::format("[lo, hi] m above sieve.floor_y with lo >= {:.6g} m (the bump tops at their highest: db2/2 + the "
                  "mesh's y excursion) and hi - lo >= {:.6g} m (the largest feed diameter)",
                  0.5 * sv.bump_diameter + motion_excursion(sv.motion, 1), d_max);
  if (!t.has("heights")) t.fail_missing("heights", heights_allowed);
  const toml::value& h = t.raw("heights");
  if (!h.is_array() || h.as_array().size() != 2) t.fail("heights", show(h), heights_allowed);
  double hv[2];
  for (int k = 0; k < 2; ++k) {
    const toml::value& e = h.as_array()[k];
    if (!e.is_floating() && !e.is_integer()) t.fail("heights", show(h), heights_allowed);
    hv[k] = e.is_floating() ? e.as_floating() : double(e.as_integer());
  }
  f.height_lo = hv[0], f.height_hi = hv[1];
  if (!(f.height_lo >= 0.5 * sv.bump_diameter + motion_excursion(sv.motion, 1)) || !(f.height_hi - f.height_lo >= d_max) ||
      !(f.height_hi <= 1e3))
    t.fail("heights", show(h), heights_allowed);
  const double back = motion_excursion(sv.motion, 0);
  if (!(f.length >= back + d_max))
    t.fail("length", fmt::format("{:g} m", f.length),
           fmt::format("at least {:.6g} m: the back plate's x excursion {:.3g} m plus the largest feed diameter {:g} m",
                       back + d_max, back, d_max));
  t.finish(keys::feed);
  sc.notes.push_back(fmt::format("feed: {:g} kg/s into x in [0, {:g}] m, {:g} to {:g} m above the mesh plane, up to {} spheres drawn",
                                 f.rate, f.length, f.height_lo, f.height_hi, p.count));
  sc.feed = f;
}

}  // namespace sievedem::reading
