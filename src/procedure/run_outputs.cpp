#include "procedure/run_outputs.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include <filesystem>

#include "io/csv_series.hpp"
#include "io/lammps_dump.hpp"
#include "io/run_file.hpp"
#include "io/snapshot_scene.hpp"

namespace sievedem {

namespace {

const std::vector<io::Column> kSeries = {
    {"time", "s"},
    {"particles_on_sieve", "1"},
    {"mass_holdup", "1"},
    {"mass_on_sieve", "kg"},
    {"mass_flow_rate", "kg/s"},
    {"weight_passing", "1"},
    {"floor_collision_frequency", "1/s"},
    {"kinetic_energy", "J"},
    {"rotational_energy", "J"},
    {"elastic_energy", "J"},
    {"floor_y", "m"},
    {"particles_remaining", "1"},
    {"mass_holdup_remaining", "1"},
};

// The stress columns (diagnose/zone_profiles.hpp, compressive positive): the kinetic part, the
// total (kinetic + contact), the pressure tr σ/3 and the deviatoric stress √J₂.
std::vector<io::Column> profile_columns() {
  std::vector<io::Column> c = {{"solid_fraction", "1"}, {"velocity_x", "m/s"}, {"velocity_y", "m/s"},
                               {"velocity_z", "m/s"},   {"granular_temperature", "m^2/s^2"}, {"W", "1"}};
  for (const char* q : ZoneProfiles::kComponents) c.push_back({std::string("kinetic_stress_") + q, "Pa"});
  for (const char* q : ZoneProfiles::kComponents) c.push_back({std::string("stress_") + q, "Pa"});
  c.push_back({"pressure", "Pa"});
  c.push_back({"deviatoric_stress", "Pa"});
  c.push_back({"collision_frequency", "1/s"});
  return c;
}
const std::vector<io::Column> kProfiles = profile_columns();

}  // namespace

SieveMonitor::SieveMonitor(const Scene& scene, double sigma, double area, double interval)
    : sigma_(sigma), area_(area), interval_(interval),
      gravity_(scene.model.gravity ? scene.model.gravity->norm() : 0.0), scene_text_(scene.text), scene_path_(scene.path) {
  for (const auto& m : scene.model.materials) density_.push_back(m.density);
  const OutputSettings& o = scene.output;
  dump_mode_ = o.dump;
  box_ = scene.model.box;
  if (o.zones > 0) {
    const double h = o.zone_height > 0 ? o.zone_height : sigma;
    const double y0 = scene.model.sieve ? scene.model.sieve->floor_y
                                        : (scene.model.walls.empty() ? 0.0 : scene.model.walls[0].point.y());
    profiles_ = ZoneProfiles(y0, h, o.zones, area);
  }
  collisions_ = CollisionCounter(profiles_.zones());
  // Only what the scene builds is written (issue 17 item 3): no hold-up without a sieve, no floor
  // without a sieve or a wall.
  const bool sieve = scene.model.sieve.has_value(), floor = sieve || !scene.model.walls.empty();
  for (std::size_t k = 0; k < kSeries.size(); ++k) {
    const std::string& n = kSeries[k].name;
    const bool holdup = n == "particles_on_sieve" || n == "mass_holdup" || n == "mass_on_sieve" ||
                        n == "mass_flow_rate" || n == "weight_passing" || n == "mass_holdup_remaining";
    const bool floor_column = n == "floor_y" || n == "floor_collision_frequency";
    if ((!holdup || sieve) && (!floor_column || floor)) series_keep_.push_back(k);
  }
  // Per-class columns only for a pour with a size distribution on a sieve.
  if (sieve && scene.pour && scene.pour->polydisperse()) class_edges_ = scene.pour->size.edges;
  // Velocities decorrelate over many steps; sampling every step costs as much as the forces.
  sample_dt_ = interval / std::max(1, o.samples_per_interval);
}

SieveMonitor::~SieveMonitor() = default;

std::vector<double> SieveMonitor::written(const std::vector<double>& full_row) const {
  std::vector<double> out;
  for (std::size_t k : series_keep_) out.push_back(full_row[k]);
  return out;
}

std::vector<double> SieveMonitor::class_values(const State& s, const Particles& p, double floor_y) {
  const std::size_t n = classes();
  std::vector<double> v(2 * n, 0.0), remaining(n, 0.0), count(n, 0.0), dsum(n, 0.0);
  const auto x = s.pos();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int k = size_class(class_edges_, 2 * p.radius[i]);
    if (k < 0) continue;  // the reader's edges cover every drawn diameter; a packing's others are not counted
    remaining[k] += p.mass[i];
    count[k] += 1, dsum[k] += 2 * p.radius[i];
    if (x(1, i) - floor_y > p.radius[i]) v[k] += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
  }
  if (class_mass0_.empty()) {
    class_mass0_ = remaining, class_count0_ = count;
    for (std::size_t k = 0; k < n; ++k) class_diameter0_.push_back(count[k] > 0 ? dsum[k] / count[k] : 0.0);
  }
  for (std::size_t k = 0; k < n; ++k) {
    v[k] /= area_ * sigma_;
    v[n + k] = class_mass0_[k] - remaining[k];
  }
  return v;
}

void SieveMonitor::attach_output(const std::string& h5_path, const std::string& csv_path, double snapshot_interval) {
  std::vector<io::Column> columns;
  for (std::size_t k : series_keep_) columns.push_back(kSeries[k]);
  for (std::size_t k = 0; k < classes(); ++k) columns.push_back({fmt::format("holdup_class_{}", k + 1), "1"});
  for (std::size_t k = 0; k < classes(); ++k) columns.push_back({fmt::format("passed_mass_class_{}", k + 1), "kg"});
  h5_ = std::make_unique<io::RunFile>(h5_path, scene_text_, columns);
  csv_ = std::make_unique<io::CsvSeries>(csv_path, columns);
  if (profiles_.zones() > 0) h5_->define_profiles(profiles_.lower(), profiles_.upper(), kProfiles);
  const io::DumpMode dump = io::parse_dump_mode(dump_mode_);
  if (dump != io::DumpMode::none) {
    const std::filesystem::path dir = std::filesystem::path(h5_path).parent_path();
    dump_ = std::make_unique<io::LammpsDump>(dir.empty() ? "." : dir.string(), dump);
  }
  snapshot_interval_ = snapshot_interval;
}

void SieveMonitor::write_provenance(const io::Provenance& provenance) {
  if (h5_) h5_->write_provenance(provenance);
}

double SieveMonitor::holdup(const Simulation& sim) const {
  const double fy = floor_height(sim.setup().model, sim.time());
  return count_holdup(sim.state(), sim.dynamics().particles(), fy).volume_on / (area_ * sigma_);
}

void SieveMonitor::on_step(const Simulation& sim, const EvaluationStats& stats) {
  collisions_.add(stats.started, sim.state(), profiles_);
  last_elastic_ = stats.elastic_energy;
  if (profiles_.zones() > 0) {
    const double k = std::floor(sim.time() / sample_dt_);
    if (k != last_sample_) {
      last_sample_ = k;
      // The contact part from the force field's histories, which a fixed step keeps current; CVODE
      // writes them back only at its restarts, so under it the contact stress is NaN, not stale.
      if (sim.integrator().name().rfind("cvode", 0) == 0) {
        profiles_.sample(sim.state(), sim.dynamics().particles(), density_, nullptr);
      } else {
        const std::vector<ContactReport> contacts = sim.dynamics().touching_contacts(sim.time(), sim.state());
        profiles_.sample(sim.state(), sim.dynamics().particles(), density_, &contacts);
      }
    }
  }
}

void SieveMonitor::on_output(const Simulation& sim) {
  const auto& p = sim.dynamics().particles();
  const double fy = floor_height(sim.setup().model, sim.time());
  const Holdup h = count_holdup(sim.state(), p, fy);
  const double tmass = h.mass_on;
  if (tmass0_ < 0) tmass0_ = tmass_prev_ = tmass;
  SeriesRow r;
  r.time = sim.time();
  r.particles_on_sieve = static_cast<double>(h.on_sieve);
  r.mass_holdup = h.volume_on / (area_ * sigma_);
  r.mass_on_sieve = tmass;
  r.mass_flow_rate = (tmass_prev_ - tmass) / interval_;
  r.weight_passing = tmass0_ > 0 ? (tmass0_ - tmass) / tmass0_ : 0;
  r.floor_collision_frequency = collisions_.floor() / interval_;
  r.kinetic_energy = kinetic_energy(sim.state(), p);
  r.rotational_energy = rotational_energy(sim.state(), p);
  r.elastic_energy = last_elastic_;
  r.floor_y = fy;
  r.particles_remaining = static_cast<double>(sim.state().size());
  r.mass_holdup_remaining = h.volume_all / (area_ * sigma_);
  tmass_prev_ = tmass;
  rows_.push_back(r);
  std::vector<double> row = written({r.time, r.particles_on_sieve, r.mass_holdup, r.mass_on_sieve, r.mass_flow_rate,
                                     r.weight_passing, r.floor_collision_frequency, r.kinetic_energy,
                                     r.rotational_energy, r.elastic_energy, r.floor_y, r.particles_remaining,
                                     r.mass_holdup_remaining});
  if (classes() > 0) {
    const std::vector<double> c = class_values(sim.state(), p, fy);
    class_rows_.insert(class_rows_.end(), c.begin(), c.end());
    row.insert(row.end(), c.begin(), c.end());
  }
  collect_passages(sim);
  if (h5_) {
    h5_->append_series(row);
    if (profiles_.zones() > 0) {
      const auto a = profiles_.short_term();
      std::vector<double> w, cf;
      for (std::size_t k = 0; k < a.granular_temperature.size(); ++k) {
        w.push_back(fluctuation_ratio(a.granular_temperature[k], sigma_, gravity_));
        cf.push_back(collisions_.zones()[k] / interval_);
      }
      std::vector<std::vector<double>> fields = {a.solid_fraction, a.velocity_x, a.velocity_y, a.velocity_z,
                                                 a.granular_temperature, w};
      for (const auto& q : a.kinetic_stress) fields.push_back(q);
      for (const auto& q : a.stress) fields.push_back(q);
      fields.push_back(a.pressure);
      fields.push_back(a.deviatoric_stress);
      fields.push_back(cf);
      h5_->append_profiles(sim.time(), fields);
    }
    // Outputs fall on the step nearest each multiple of the output interval (within half a step,
    // Simulation::run_until); snapshots take the same rule on their own grid.
    if (snapshot_interval_ > 0 && sim.time() >= next_snapshot_ - 0.5 * sim.dt()) write_snapshot(sim);
    h5_->flush();
  }
  if (csv_) csv_->append(row);
  collisions_.reset();
  profiles_.reset_short_term();
}

void SieveMonitor::collect_passages(const Simulation& sim) {
  for (const auto& ps : sim.take_passages()) {
    passages_.push_back(ps);
    if (h5_) {
      const double v[3] = {ps.velocity.x(), ps.velocity.y(), ps.velocity.z()};
      h5_->append_passage(ps.id, ps.time, v);
    }
  }
}

const std::vector<io::Column>& SieveMonitor::profile_fields() { return kProfiles; }

std::size_t SieveMonitor::profile_rows_written() const { return h5_ ? h5_->profile_rows() : 0; }

std::size_t SieveMonitor::snapshots_written() const { return h5_ ? h5_->snapshots() : 0; }

void SieveMonitor::restore_run_file(const io::RunFileHistory& history) {
  if (!h5_) return;
  h5_->append_history(history);
  if (h5_->snapshots() > 0) last_snapshot_time_ = h5_->last_snapshot_time();
  if (dump_)  // the dump holds every snapshot of the run file, the carried-over ones too
    for (const auto& s : history.snapshots)
      dump_->write(io::dump_frame(box_, s.scene.step, s.id, s.scene.material, s.position.data(), s.velocity.data(),
                                  s.radius));
}

void SieveMonitor::write_snapshot(const Simulation& sim) {
  // The procedures ask for the first and last states, which the interval may have written already.
  if (!h5_ || sim.time() == last_snapshot_time_) return;
  last_snapshot_time_ = sim.time();
  const auto& p = sim.dynamics().particles();
  const Model& model = sim.setup().model;
  const int64_t step = sim.integrator().counters().steps;
  h5_->write_snapshot(sim.time(), p.id, sim.state().pos_ptr(), sim.state().vel_ptr(), sim.state().omega_ptr(), p.radius,
                      io::snapshot_scene(model, p, sim.time(), step));
  if (dump_)
    dump_->write(io::dump_frame(model.box, step, p.id, p.material, sim.state().pos_ptr(), sim.state().vel_ptr(), p.radius));
  // The next multiple of snapshot_interval after the one this output stands for (t = time + interval
  // would drift by the output's offset from its grid point and skip snapshots).
  if (snapshot_interval_ > 0)
    next_snapshot_ = snapshot_interval_ * (std::floor((sim.time() + 0.5 * sim.dt()) / snapshot_interval_) + 1);
}

void SieveMonitor::write_table(const std::string& group, const std::vector<io::Column>& columns,
                               const std::vector<std::vector<double>>& values) {
  if (h5_) h5_->write_table(group, columns, values);
}

void SieveMonitor::close() {
  if (h5_) h5_->close();
  if (csv_) csv_->close();
}

std::vector<double> SieveMonitor::pack() const {
  std::vector<double> v = {tmass0_, tmass_prev_, collisions_.floor(), last_elastic_, next_snapshot_, last_sample_};
  v.insert(v.end(), collisions_.zones().begin(), collisions_.zones().end());
  const auto prof = profiles_.pack();
  v.insert(v.end(), prof.begin(), prof.end());
  // Size classes (none without a size distribution): count, mass and mean diameter at the first output.
  if (classes() > 0) {
    std::vector<double> c0 = class_count0_, m0 = class_mass0_, d0 = class_diameter0_;
    c0.resize(classes(), -1.0), m0.resize(classes(), -1.0), d0.resize(classes(), -1.0);  // -1: no output yet
    for (const auto* a : {&c0, &m0, &d0}) v.insert(v.end(), a->begin(), a->end());
  }
  return v;
}

std::size_t SieveMonitor::packed_size() const {
  return 6 + collisions_.zones().size() + profiles_.packed_size() + 3 * classes();
}

void SieveMonitor::unpack(const std::vector<double>& v) {
  if (v.size() != packed_size())
    throw std::length_error(fmt::format("the monitor's state has {} values, but {} zones need {}", v.size(),
                                        profiles_.zones(), packed_size()));
  tmass0_ = v[0];
  tmass_prev_ = v[1];
  last_elastic_ = v[3];
  next_snapshot_ = v[4];
  last_sample_ = v[5];
  collisions_.restore(v[2], v.data() + 6);
  const std::size_t o = 6 + collisions_.zones().size();
  const std::size_t nc = classes();
  profiles_.unpack(std::vector<double>(v.begin() + o, v.end() - 3 * nc));
  if (nc > 0 && v[v.size() - 2 * nc] >= 0) {
    const auto c = v.end() - 3 * nc;
    class_count0_.assign(c, c + nc), class_mass0_.assign(c + nc, c + 2 * nc), class_diameter0_.assign(c + 2 * nc, c + 3 * nc);
  }
}

void SieveMonitor::restore_history(const std::vector<double>& rows, const std::vector<double>& pass,
                                   const std::vector<double>& class_rows) {
  constexpr std::size_t w = sizeof(SeriesRow) / sizeof(double);
  if (rows.size() % w != 0)
    throw std::length_error(fmt::format("the series holds {} values, not whole rows of {}", rows.size(), w));
  const std::size_t cw = 2 * classes();
  if (class_rows.size() != rows.size() / w * cw)
    throw std::length_error(fmt::format("the per-class series holds {} values, not {} rows of {} ({} size classes)",
                                        class_rows.size(), rows.size() / w, cw, classes()));
  if (pass.size() % 5 != 0)
    throw std::length_error(fmt::format("the passages hold {} values, not whole rows of 5", pass.size()));
  for (std::size_t k = 0; k + w <= rows.size(); k += w) {
    SeriesRow r;
    std::copy(rows.begin() + k, rows.begin() + k + w, &r.time);
    rows_.push_back(r);
    std::vector<double> row = written(std::vector<double>(rows.begin() + k, rows.begin() + k + w));
    const auto c = class_rows.begin() + k / w * cw;
    row.insert(row.end(), c, c + cw);
    class_rows_.insert(class_rows_.end(), c, c + cw);
    if (h5_) h5_->append_series(row);
    if (csv_) csv_->append(row);
  }
  for (std::size_t k = 0; k + 5 <= pass.size(); k += 5) {
    Simulation::Passed ps{static_cast<int64_t>(pass[k]), pass[k + 1], Vec3(pass[k + 2], pass[k + 3], pass[k + 4])};
    passages_.push_back(ps);
    if (h5_) {
      const double v[3] = {pass[k + 2], pass[k + 3], pass[k + 4]};
      h5_->append_passage(ps.id, ps.time, v);
    }
  }
}

}  // namespace sievedem
