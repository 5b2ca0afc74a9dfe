// The outputs of a sieving run, written every output interval dtout from what diagnose/ computes
// (thesis 2.7, 2.8, 3.2): the series rows, depth profiles, passages and snapshots.
//   mass hold-up m_t = Σ_on V_i/(A σ)  (= N π σ²/(6A) for equal spheres, eq. 2-8-1/2-8-2), where a
//   particle is on the sieve while its centre is above the floor by more than its radius (2-8-2);
//   mass on the sieve (kg); mass flow rate = (mass at the previous output − mass now)/dtout (kg/s,
//   > 0 while draining; eq. 2-8-3 as printed, (tmass1 − tmass0)/dtout, mixes the last output with
//   the initial mass and has the sign of a loss: read here as the rate over the last interval);
//   weight-passing fraction p_w = (tmass0 − tmass)/tmass0 (2-8-4);
//   collision frequencies at the floor and per zone: a collision counted once, when a contact
//   starts (2.7), divided by dtout; a sphere–sphere collision goes to the zone of the midpoint of
//   the centres (2-7-3);
//   depth profiles (ZoneProfiles), kinetic, rotational and elastic energy;
//   with a pour size distribution (issue 18), per size class k (the pour's class edges, a sphere's
//   class by its diameter): holdup_class_k = Σ_on,k V_i/(A σ) (the m_t of the class's spheres on
//   the sieve, σ the pour's number-mean diameter: the classes' m_t add up to mass_holdup) and
//   passed_mass_class_k = M_k(0) − Σ_remaining,k m_i (kg: the class's mass at the first output
//   less what has not passed, as mass_holdup_remaining counts it).
// The thesis's hold-up counts a sphere sitting in an aperture as off the sieve while the floor is
// up and on it while the floor is down, so it flickers; mass_holdup_remaining counts every sphere
// that has not yet passed (fallen a diameter below the floor), which only falls.
#pragma once
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "diagnose/collisions.hpp"
#include "diagnose/holdup.hpp"
#include "diagnose/zone_profiles.hpp"
#include "run/simulation.hpp"
#include "scene/scene.hpp"

namespace sievedem {

namespace io {
struct Provenance;
class RunFile;
class CsvSeries;
class LammpsDump;
struct RunFileHistory;
struct Column;
}  // namespace io

struct SeriesRow {
  double time, particles_on_sieve, mass_holdup, mass_on_sieve, mass_flow_rate, weight_passing,
      floor_collision_frequency, kinetic_energy, rotational_energy, elastic_energy, floor_y,
      particles_remaining, mass_holdup_remaining;
};

class SieveMonitor : public Observer {
 public:
  // sigma: reference diameter for m_t (m); area: sieve plane area A (m²). The scene gives the
  // outputs' settings and the text and path the run file and checkpoints record.
  SieveMonitor(const Scene& scene, double sigma, double area, double interval);
  ~SieveMonitor() override;

  // Also the LAMMPS dump ([output] dump) in h5_path's folder.
  void attach_output(const std::string& h5_path, const std::string& csv_path, double snapshot_interval);
  // Writes the run file's /provenance (after attach_output; nothing without a run file).
  void write_provenance(const io::Provenance& provenance);
  void on_step(const Simulation& sim, const EvaluationStats& stats) override;
  void on_output(const Simulation& sim) override;
  void write_snapshot(const Simulation& sim);  // also called by the run for the first/last states
  // Takes the spheres that passed since the last call from sim into the passage log (and the run
  // file). on_output calls it; the run calls it before a checkpoint and at the end, so that a sphere
  // that falls between two output rows is neither lost nor logged twice.
  void collect_passages(const Simulation& sim);
  void close();

  const std::vector<SeriesRow>& rows() const { return rows_; }
  const ZoneProfiles& profiles() const { return profiles_; }
  double gravity() const { return gravity_; }  // |g| of the scene, m/s²; 0 without gravity
  const std::vector<Simulation::Passed>& passages() const { return passages_; }
  double holdup(const Simulation& sim) const;
  const std::string& scene_text() const { return scene_text_; }
  const std::string& scene_path() const { return scene_path_; }

  // Accumulators and last-output values, for checkpoints. unpack throws std::length_error when v is not
  // the size pack gives for this monitor's zones (a checkpoint of another zone count).
  std::vector<double> pack() const;
  std::size_t packed_size() const;
  void unpack(const std::vector<double>& v);
  // Series rows and passages of the run before a restart; written to the attached outputs. Throws
  // std::length_error when they are not whole rows.
  // class_rows: the per-class values of those rows (class_rows()), for a scene with size classes.
  void restore_history(const std::vector<double>& rows, const std::vector<double>& passages,
                       const std::vector<double>& class_rows = {});
  // Size classes (the pour's edges, m; none without a size distribution) and, per series row, the
  // per-class columns: holdup_class_1..n then passed_mass_class_1..n.
  std::size_t classes() const { return class_count(class_edges_); }
  const std::vector<double>& class_edges() const { return class_edges_; }
  const std::vector<double>& class_rows() const { return class_rows_; }
  // Each class's spheres at the first output: count, mass (kg), mean diameter (m).
  const std::vector<double>& class_count0() const { return class_count0_; }
  const std::vector<double>& class_mass0() const { return class_mass0_; }
  const std::vector<double>& class_diameter0() const { return class_diameter0_; }
  // run.h5 /<group> (io::RunFile::write_table); nothing without a run file.
  void write_table(const std::string& group, const std::vector<io::Column>& columns,
                   const std::vector<std::vector<double>>& values);
  // The profile rows and snapshots the run before a restart wrote to its run file.
  void restore_run_file(const io::RunFileHistory& history);
  // What the attached run file holds so far (0 without one), for checkpoints.
  std::size_t profile_rows_written() const;
  std::size_t snapshots_written() const;
  static const std::vector<io::Column>& profile_fields();

 private:
  double sigma_, area_, interval_;
  double gravity_;
  std::string scene_text_, scene_path_;
  std::vector<Simulation::Passed> passages_;
  std::vector<double> density_;
  ZoneProfiles profiles_;
  double tmass0_ = -1, tmass_prev_ = -1;
  CollisionCounter collisions_;
  double last_elastic_ = 0;
  std::vector<SeriesRow> rows_;
  std::unique_ptr<io::RunFile> h5_;
  std::unique_ptr<io::CsvSeries> csv_;
  // The series columns this scene has (indices into the full row): the hold-up columns only with a
  // sieve, the floor's only with a sieve or a wall. Checkpoints keep whole rows.
  std::vector<std::size_t> series_keep_;
  std::vector<double> class_edges_, class_rows_, class_count0_, class_mass0_, class_diameter0_;
  std::vector<double> class_values(const State& s, const Particles& p, double floor_y);
  std::vector<double> written(const std::vector<double>& full_row) const;
  std::string dump_mode_;                 // [output] dump
  PeriodicBox box_;                       // the cell, for the dump's box
  std::unique_ptr<io::LammpsDump> dump_;  // beside the run file, each snapshot as a LAMMPS dump frame
  double snapshot_interval_ = 0, next_snapshot_ = 0;
  double last_snapshot_time_ = std::nan("");  // s; no snapshot twice of one state
  double sample_dt_ = 0;      // profiles are sampled once per sample_dt (s), not every step
  double last_sample_ = -1;   // index of the last sample period, floor(t / sample_dt)
};

}  // namespace sievedem
