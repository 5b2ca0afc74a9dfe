#include "procedure/feed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/constants.hpp"
#include "io/summary_json.hpp"
#include "scene/read_feed.hpp"

namespace sievedem {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

Feed::Feed(const Scene& sc, const Simulation& sim)
    : f_(*sc.feed), model_(sc.model), duration_(sc.duration), rng_(sc.feed->seed ^ kFeedPositionStream) {
  const SieveMesh& sv = *model_.sieve;
  aperture_ = sv.aperture();
  floor_y_ = sv.floor_y;
  back_excursion_ = reading::motion_excursion(sv.motion, 0);
  pitch_ = sv.pitch;
  deck_length_ = sc.deck->length;
  width_z_ = sv.cell_z();
  if (f_.size.polydisperse()) {
    edges_ = f_.size.size.edges;
    n_classes_ = class_count(edges_);
  }
  const Particles& p = sim.dynamics().particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    next_id_ = std::max(next_id_, p.id[i] + 1);
    initial_mass_ += p.mass[i];
  }
  const double interval = sc.output.interval > 0 ? sc.output.interval : sc.duration / 100;
  sample_interval_ = interval / sc.output.samples_per_interval;
  next_sample_ = f_.window_start;
  top_sum_.assign(sv.along_x(), 0.0);
  volume_sum_.assign(sv.along_x(), 0.0);
}

int Feed::class_of(double d) const {
  if (n_classes_ <= 1 || edges_.size() < 2) return 0;
  const int k = size_class(edges_, d);
  return k < 0 ? 0 : k;
}

void Feed::step(Simulation& sim) {
  for (auto& d : sim.take_discharges()) discharged_.push_back(d);
  const double t = sim.time();
  const std::size_t pool = f_.size.polydisperse() ? f_.size.diameters.size() : static_cast<std::size_t>(f_.size.count);
  // Sphere j is due once M_j <= rate·t (M_j: the mass fed before it).
  while (mass_fed_ <= f_.rate * t) {
    if (next_ >= pool)
      throw std::logic_error(fmt::format("feed: the pool of {} drawn spheres is used up at t = {:.6g} s (the reader sizes it "
                                         "for rate x duration)", pool, t));
    insert_one(sim);
  }
  if (t >= next_sample_ - 0.5 * sim.dt()) {
    sample(sim);
    next_sample_ += sample_interval_;
  }
}

void Feed::insert_one(Simulation& sim) {
  const bool poly = f_.size.polydisperse();
  const double d = poly ? f_.size.diameters[next_] : f_.size.diameter;
  const int mat = poly ? f_.size.materials[next_] : f_.size.material;
  const double r = 0.5 * d;
  const double mass = model_.materials[mat].density * kPi * d * d * d / 6;
  const double t = sim.time();
  const double fy = floor_y_ + model_.sieve->motion.displacement(t).y();
  const double x_lo = back_excursion_ + r, x_hi = f_.length - r;
  const double y_lo = fy + f_.height_lo + r, y_hi = fy + f_.height_hi - r;
  std::uniform_real_distribution<double> ux(x_lo, x_hi), uy(y_lo, y_hi), uz(0.0, width_z_);
  const Particles& p = sim.dynamics().particles();
  const auto x = sim.state().pos();
  for (int attempt = 0; attempt < kMaxPlacementTries; ++attempt) {
    const Vec3 c(ux(rng_), uy(rng_), uz(rng_));
    bool clear = true;
    for (std::size_t i = 0; i < p.size() && clear; ++i) {
      Vec3 dv = x.col(i) - c;
      model_.box.min_image(dv);
      const double reach = p.radius[i] + r;
      clear = dv.squaredNorm() > reach * reach;
    }
    if (!clear) continue;
    sim.add_particle(next_id_, mat, d, c, f_.velocity);
    fed_.push_back({next_id_, t, d, mass, class_of(d)});
    ++next_id_;
    ++next_;
    mass_fed_ += mass;
    return;
  }
  throw std::runtime_error(fmt::format(
      "feed: no place without overlap for sphere {} (d = {:g} m) in {} tries at t = {:.6g} s: the feed region x in [{:.4g}, "
      "{:.4g}] m, {:.4g} to {:.4g} m above the mesh plane, cannot take feed.rate = {:g} kg/s (the bed backs up into it); "
      "a smaller feed.rate, a longer feed.length, a taller feed.heights band or a faster feed.velocity",
      next_, d, kMaxPlacementTries, t, back_excursion_, f_.length, f_.height_lo, f_.height_hi, f_.rate));
}

void Feed::sample(const Simulation& sim) {
  const Particles& p = sim.dynamics().particles();
  const auto x = sim.state().pos();
  const double fy = floor_y_ + model_.sieve->motion.displacement(sim.time()).y();
  std::vector<double> top(top_sum_.size(), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const long b = static_cast<long>(std::floor(x(0, i) / pitch_));
    if (b < 0 || b >= static_cast<long>(top.size())) continue;
    const double r = p.radius[i];
    top[b] = std::max(top[b], x(1, i) + r - fy);
    volume_sum_[b] += 4.0 / 3.0 * kPi * r * r * r / (pitch_ * width_z_);
  }
  for (std::size_t b = 0; b < top.size(); ++b) top_sum_[b] += top[b];
  ++samples_;
}

nlohmann::ordered_json Feed::write_outputs(const std::string& dir, const std::vector<Simulation::Passed>& passages,
                                           const Simulation& sim, std::string* text) const {
  const std::size_t n = n_classes_;
  const double tw = f_.window_start;
  // Index of each fed sphere by id (ids are consecutive from the first fed one).
  const int64_t id0 = fed_.empty() ? 0 : fed_.front().id;
  auto record = [&](int64_t id) -> const Record* {
    if (fed_.empty() || id < id0 || id >= id0 + static_cast<int64_t>(fed_.size())) return nullptr;
    return &fed_[static_cast<std::size_t>(id - id0)];
  };
  std::vector<double> fed(n, 0), passed(n, 0), out(n, 0), bed(n, 0), wfed(n, 0), wpassed(n, 0), wout(n, 0);
  double under_fed = 0, under_passed = 0, passed_total = 0, out_total = 0, bed_total = 0;
  for (const Record& r : fed_) {
    fed[r.size_class] += r.mass;
    if (r.time >= tw) {
      wfed[r.size_class] += r.mass;
      if (r.diameter < aperture_) under_fed += r.mass;
    }
  }
  const std::size_t bins = top_sum_.size();
  std::vector<double> per_length(bins, 0), wper_length(bins, 0);
  for (const auto& ps : passages) {
    const Record* r = record(ps.id);
    if (!r) continue;
    passed[r->size_class] += r->mass;
    passed_total += r->mass;
    const long b = std::clamp(static_cast<long>(std::floor(ps.position.x() / pitch_)), 0L, static_cast<long>(bins) - 1);
    per_length[b] += r->mass / pitch_;
    if (ps.time >= tw) {
      wpassed[r->size_class] += r->mass;
      wper_length[b] += r->mass / pitch_;
      if (r->diameter < aperture_) under_passed += r->mass;
    }
  }
  for (const auto& ds : discharged_) {
    const Record* r = record(ds.id);
    if (!r) continue;
    out[r->size_class] += r->mass;
    out_total += r->mass;
    if (ds.time >= tw) wout[r->size_class] += r->mass;
  }
  const Particles& p = sim.dynamics().particles();
  double bed_all = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bed_all += p.mass[i];
    if (const Record* r = record(p.id[i])) bed[r->size_class] += r->mass, bed_total += r->mass;
  }
  std::string csv =
      "class [1],d_lo [m],d_hi [m],fed_mass [kg],passed_mass [kg],discharged_mass [kg],bed_mass [kg],"
      "window_fed_mass [kg],window_passed_mass [kg],window_discharged_mass [kg],efficiency [1]\n";
  nlohmann::ordered_json fields;
  std::vector<double> eff(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double lo = n > 1 || edges_.size() >= 2 ? edges_[k] : f_.size.diameter;
    const double hi = n > 1 || edges_.size() >= 2 ? edges_[k + 1] : f_.size.diameter;
    eff[k] = wfed[k] > 0 ? wpassed[k] / wfed[k] : kNaN;
    csv += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", k + 1, lo, hi, fed[k],
                       passed[k], out[k], bed[k], wfed[k], wpassed[k], wout[k], eff[k]);
  }
  write_file_atomically(dir + "/feed_classes.csv", csv);
  std::string prof =
      "x_lo [m],x_hi [m],passed_mass_per_length [kg/m],window_passed_mass_per_length [kg/m],bed_top [m],solids_depth [m]\n";
  for (std::size_t b = 0; b < bins; ++b)
    prof += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", b * pitch_, (b + 1) * pitch_, per_length[b],
                        wper_length[b], samples_ ? top_sum_[b] / samples_ : kNaN,
                        samples_ ? volume_sum_[b] / samples_ : kNaN);
  write_file_atomically(dir + "/deck_profile.csv", prof);
  const double under = under_fed > 0 ? under_passed / under_fed : kNaN;
  fields["feed_rate"] = io::summary_number(f_.rate);
  fields["fed_spheres"] = io::summary_number(double(fed_.size()));
  fields["fed_mass"] = io::summary_number(mass_fed_);
  fields["passed_mass"] = io::summary_number(passed_total);
  fields["discharged_mass"] = io::summary_number(out_total);
  fields["bed_mass"] = io::summary_number(bed_total);
  fields["initial_mass"] = io::summary_number(initial_mass_);
  fields["efficiency_window_start"] = io::summary_number(tw);
  fields["undersize_efficiency"] = io::summary_number(under);
  for (std::size_t k = 0; k < n; ++k) fields[fmt::format("efficiency_class_{}", k + 1)] = io::summary_number(eff[k]);
  fields["feed_units"] = "feed_rate kg/s; *_mass kg; efficiency_window_start s; efficiencies dimensionless (mass passed / "
                         "mass fed in the window [efficiency_window_start, end]; undersize: diameter < S2)";
  if (text) {
    *text += fmt::format("feed: {} spheres, {:.6g} kg fed ({:.6g} kg/s asked); {:.6g} kg passed, {:.6g} kg discharged, {:.6g} kg on the deck "
                         "(+ {:.6g} kg of the scene's own spheres at the start, {:.6g} kg on the deck in all)\n",
                         fed_.size(), mass_fed_, f_.rate, passed_total, out_total, bed_total, initial_mass_, bed_all);
    *text += fmt::format("feed: over t >= {:g} s, undersize (d < S2 = {:.4g} m) efficiency {:.4g}; per class", tw, aperture_, under);
    for (std::size_t k = 0; k < n; ++k) *text += fmt::format(" {:.4g}", eff[k]);
    *text += fmt::format("; in {0}/feed_classes.csv and {0}/deck_profile.csv\n", dir);
  }
  return fields;
}

}  // namespace sievedem
