// The continuous feed of an inclined deck (issue 18 item 5; scene keys [deck], [feed]) and its
// outputs.
//
// Insertion: the feed's spheres (diameters drawn when the scene is read, FeedSettings::size) are
// inserted in order, sphere j once the run reaches t_j = M_j / rate, M_j the mass of the spheres
// before it (sphere 0 at t = 0). After every step all spheres due are inserted, so at each step end
//   rate·t < M(t) <= rate·t + m_max          (M(t) the mass fed by t, m_max the heaviest sphere).
// Placement: centre uniform in x in [e_x + r, L_feed − r] (e_x the back plate's x excursion), y in
// floor_y(t) + [h_lo + r, h_hi − r], z in [0, L_z), redrawn until it overlaps no sphere (nearest
// image in z), at most kMaxPlacementTries times; past that the region cannot take the rate and the
// run stops (std::runtime_error, exit 1). Positions come from std::mt19937_64 seeded with
// feed.seed ^ kFeedPositionStream (std::uniform_real_distribution: libstdc++'s output). Ids follow
// the largest id of the scene's own spheres and are never reused.
//
// Outputs (written at the end of the run):
//   feed_classes.csv: per size class the mass fed, passed through the deck, discharged past x = L and
//     still on the deck, over the whole run and over the steady-state window [feed.window_start,
//     end]; the efficiency E_k = (mass of class k passed in the window) / (mass of class k fed in
//     the window) (NaN where none was fed in it). Only fed spheres count (not [[particle]] ones).
//   deck_profile.csv: per x bin of one pitch S along the deck, the mass passed per unit length
//     (x of the centre when it was removed below the deck), over the run and the window [kg/m], and
//     the bed depth over the window: the time-mean height of the highest sphere top above the mesh
//     plane (bed_top; 0 for an empty bin) and the time-mean solids volume per unit deck area
//     (solids_depth, the depth of the bed at solids fraction 1: divide by a packing fraction for a
//     bed depth), sampled output.samples_per_interval times per output interval.
//   summary.json: fed_mass, passed_mass, discharged_mass, bed_mass, initial_mass (kg),
//     undersize_efficiency (diameter < S2: undersize passed / undersize fed, in the window),
//     efficiency_class_<k>.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run/simulation.hpp"
#include "scene/spec.hpp"

namespace sievedem {

inline constexpr uint64_t kFeedPositionStream = 0xfeed'0000'0000'0001ULL;
inline constexpr int kMaxPlacementTries = 10000;

class Feed {
 public:
  struct Record {
    int64_t id;
    double time;      // s, inserted at
    double diameter;  // m
    double mass;      // kg
    int size_class;
  };

  // sim: the simulation it feeds (its particles at the start are the scene's own).
  Feed(const Scene& scene, const Simulation& sim);

  // Inserts every sphere due by sim.time(), collects the discharged spheres and samples the bed.
  void step(Simulation& sim);

  const std::vector<Record>& fed() const { return fed_; }
  const std::vector<Simulation::Passed>& discharged() const { return discharged_; }
  double mass_fed() const { return mass_fed_; }
  double initial_mass() const { return initial_mass_; }
  std::size_t classes() const { return n_classes_; }

  // Writes feed_classes.csv and deck_profile.csv into dir; returns the summary.json fields and
  // appends the report's lines to *text.
  nlohmann::ordered_json write_outputs(const std::string& dir, const std::vector<Simulation::Passed>& passages,
                                       const Simulation& sim, std::string* text) const;

 private:
  void insert_one(Simulation& sim);
  void sample(const Simulation& sim);
  int class_of(double d) const;

  FeedSettings f_;
  Model model_;
  double duration_ = 0;
  double aperture_ = 0;         // S2, m
  double floor_y_ = 0;          // m
  double back_excursion_ = 0;   // m
  double pitch_ = 0, deck_length_ = 0, width_z_ = 0;
  std::size_t n_classes_ = 1;
  std::vector<double> edges_;
  std::mt19937_64 rng_;
  std::size_t next_ = 0;        // the next sphere of the pool
  int64_t next_id_ = 0;
  double mass_fed_ = 0, initial_mass_ = 0;
  std::vector<Record> fed_;
  std::vector<Simulation::Passed> discharged_;
  // bed samples over the window
  double sample_interval_ = 0, next_sample_ = 0;
  long samples_ = 0;
  std::vector<double> top_sum_, volume_sum_;
};

}  // namespace sievedem
