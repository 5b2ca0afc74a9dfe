// Forces and torques from the state: the one force evaluation both integrators call.
// It owns the contact lists and their histories (keyed by particle ids, so they survive
// neighbour rebuilds and particle removal) and evaluates only the terms the model has.
#pragma once
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"
#include "neighbor/cell_list.hpp"
#include "neighbor/rebuild_rule.hpp"
#include "model/model.hpp"
#include "core/state.hpp"

namespace sievedem {

struct ContactEvent {
  enum Kind { pair, bump, wall } kind;
  int i, j;  // particle i; particle j, bump j or wall j
};

// One touching contact as a stress sample sees it (ForceField::touching_contacts).
struct ContactReport {
  ContactEvent::Kind kind;
  int i, j;       // sphere i; sphere j, bump j or wall j
  Vec3 branch;    // m, from i's centre: to j's centre (its periodic image), to the bump's centre
                  // (its image; in the floor plane), or to the wall's plane along the normal
  Vec3 force;     // N, the total contact force on i (normal + tangential)
};

struct Forces {
  std::vector<double> force;   // N, 3 per particle
  std::vector<double> torque;  // N m, 3 per particle
};

// Overlap ratios r = α/d of one contact kind at one evaluation, d the flowing sphere's diameter
// (sphere–sphere: the smaller of the two; a bump or wall is no sphere of the bed, so its own size
// does not enter). The histogram has fixed bins four to an octave, read from the bits of r (no
// log, no allocation): bin 0 holds r < 2^-26 (1.5e-8), bin b ≥ 1 holds [2^(e), 2^(e) + (q+1)/4·2^e)
// pieces of the octaves 2^-26 .. 2^1, the last bin also everything above.
struct OverlapKindStats {
  static constexpr int kBins = 4 * 27 + 1;
  double max_ratio = 0.0;  // largest α/d
  int particle = -1;       // its sphere (index)
  int partner = -1;        // its partner: sphere index, bump index or wall index
  uint32_t histogram[kBins] = {};
  static int bin(double r);
  static double upper_edge(int b);  // largest r of bin b (its exclusive upper edge)
  void add(double r, int i, int j) {
    ++histogram[bin(r)];
    if (r > max_ratio) max_ratio = r, particle = i, partner = j;
  }
  void clear() { *this = OverlapKindStats{}; }
};

struct EvaluationStats {
  std::vector<ContactEvent> started;  // contacts that began at this evaluation
  double elastic_energy = 0.0;        // J, springs of all contacts
  int contacts = 0;                   // touching now
  double max_overlap_ratio = 0.0;     // largest α / d over the kinds (OverlapKindStats' d)
  int max_overlap_particle = -1;
  OverlapKindStats overlap[3];        // by ContactEvent::Kind: pair, bump, wall
};

class ForceField {
 public:
  ForceField(Model model, Particles particles, NeighborSettings neighbors);

  const Model& model() const { return model_; }
  const Particles& particles() const { return particles_; }
  bool rotation() const { return rotation_; }
  double skin() const { return skin_; }

  // Forces at time t on state s. The tangential springs advance by the relative displacement
  // since the previous evaluation, ds = (relative contact-point velocity in s)·dt_increment with
  // boundary velocities taken at t_mid (both fixed-step schemes move positions by exactly these
  // velocities, so ds equals the true displacement). Updates contact histories.
  void evaluate(double t, double t_mid, double dt_increment, const State& s, Forces& out,
                EvaluationStats* stats = nullptr);

  // Every touching contact of state s at time t, its force recomputed from the same law with a
  // copy of its history and no history advance (dt = 0), so nothing the run keeps changes
  // (forces/contact_visitor.cpp). The forces are those of the last evaluation where s is the state
  // it was made at (velocity Verlet after its step).
  std::vector<ContactReport> touching_contacts(double t, const State& s) const;

  // Neighbour list upkeep: call after each step; rebuilds (and wraps positions) when needed.
  // Returns true when it rebuilt.
  bool maintain_neighbors(State& s, double t, double dt);
  void rebuild_neighbors(State& s, double t);
  long rebuilds() const { return rebuilds_; }

  // Changes radii (the pour's radius growth); masses stay those of the full size so that the
  // stability bound holds throughout. The neighbour list is rebuilt.
  void set_radii(State& s, const std::vector<double>& radius, double t);

  // Rebuilds the contact lists exactly as they were built from positions x_at_build at time
  // t_build (a restart), without touching the state.
  void restore_neighbors(const State& s, const std::vector<double>& x_at_build, double t_build);
  const std::vector<double>& positions_at_build() const { return x_at_build_; }

  // Spatial sort (issue 15, item 1): the first rebuild of a run and the first after each multiple
  // of `seconds` (0 = never) reorder state, constants and histories along a Morton curve of
  // cells, ids and histories carried along (sort_particles). The decision reads only t and the
  // last build's time, which a checkpoint keeps: a restarted run sorts where an uninterrupted one did.
  void set_sort_interval(double seconds) { sort_interval_ = seconds; }
  double sort_interval() const { return sort_interval_; }
  long sorts() const { return sorts_; }
  // After a sort: per-particle arrays and indices from before it, in the new order.
  void reorder(Forces& f) const;
  void renumber(EvaluationStats& st) const;

  // Removes particle k (state, constants, contact histories), keeping the others' order.
  void remove_particle(State& s, std::size_t k);
  // Appends a particle (a feed's insertion; id unused so far) with no contact history.
  void add_particle(State& s, int64_t id, int material, double diameter, const Vec3& x, const Vec3& v);

  // Contact lists and histories, for checkpoints and tests.
  const std::vector<IndexPair>& pairs() const { return pairs_; }
  const std::vector<ContactHistory>& pair_history() const { return pair_hist_; }
  const std::vector<IndexPair>& bumps() const { return bump_pairs_; }
  const std::vector<ContactHistory>& bump_history() const { return bump_hist_; }
  // Each listed pair's and bump's periodic image (neighbor/cell_list.hpp's code, fixed from one
  // build to the next) and the shifts the codes name.
  const std::vector<uint8_t>& pair_images() const { return pair_image_; }
  const std::vector<uint8_t>& bump_images() const { return bump_image_; }
  const ImageShifts& image_shifts() const { return shifts_; }
  const std::vector<ContactHistory>& wall_history() const { return wall_hist_; }
  std::vector<ContactHistory>& wall_history() { return wall_hist_; }
  // Restores histories by key (from a checkpoint) into the current lists.
  void restore_histories(const std::vector<uint64_t>& pair_keys, const std::vector<ContactHistory>& ph,
                         const std::vector<uint64_t>& bump_keys, const std::vector<ContactHistory>& bh,
                         const std::vector<ContactHistory>& wh);
  const std::vector<Vec3>& bump_centres() const { return bump_centre_; }
  double bump_radius() const { return bump_radius_; }
  double last_rebuild_time() const { return last_build_t_; }

 private:
  Model model_;
  Particles particles_;
  NeighborSettings settings_;
  bool rotation_ = false;
  double skin_ = 0.0;
  double bump_radius_ = 0.0;
  double bump_margin_ = 0.0;
  std::vector<Vec3> bump_centre_;

  std::vector<IndexPair> pairs_;
  std::vector<ContactHistory> pair_hist_;
  std::vector<IndexPair> bump_pairs_;
  std::vector<ContactHistory> bump_hist_;
  std::vector<ContactHistory> wall_hist_;  // particles × walls
  void build_lists(const State& s);
  void sort_particles(State& s);
  double sort_interval_ = 0.0;
  long sorts_ = 0;
  std::vector<int> sort_order_, sort_inverse_;  // the last sort: new k = old order[k]; inverse
  std::vector<double> x_at_build_;
  double last_build_t_ = 0.0;
  long rebuilds_ = 0;

  // The force loop's layout, rebuilt with the lists (see force_field.cpp): each pair's periodic
  // image, the threads' shares of the pair and bump lists, the particle each thread owns, and
  // the slots where a thread leaves a force on a particle it does not own (added by the owner
  // after a barrier, in a fixed order: same thread count, same bits).
 public:
  int threads() const { return threads_; }
  // Threads of the force loop (0: OpenMP's default, then at most one per 2000 particles).
  void set_threads(int n) { requested_threads_ = n; }

 private:
  struct ThreadStats {
    std::vector<ContactEvent> started[3];  // pairs, bumps, walls
    double elastic_energy = 0.0;
    int contacts = 0;
    OverlapKindStats overlap[3];
    std::vector<uint32_t> touch;  // the force loop's kept contacts (list indices), pass 1 to pass 2
  };
  struct ContactSlots {
    std::vector<int32_t> slot_j;           // per pair: −1 = the thread owns the second particle
    std::vector<double> value;             // 6 per slot: force, torque
    std::vector<std::vector<int32_t>> incoming_slot;  // per thread: slots to add, in order
    std::vector<std::vector<int32_t>> incoming_particle;
  };
  void plan_threads(int n);
  void mark_touching();
  template <class Law> void evaluate_with(const Law& law, double t, double t_mid, double dt_inc, const State& s,
                                          Forces& out, EvaluationStats* stats);
  ImageShifts shifts_{PeriodicBox{}};
  std::vector<uint8_t> pair_image_, bump_image_;
  CellListWork cell_work_;
  BumpGrid bump_grid_;
  int requested_threads_ = 0;
  int threads_ = 1;
  std::vector<std::size_t> pair_chunk_, bump_chunk_;  // threads_ + 1 bounds each
  ContactSlots slots_;
  std::vector<uint8_t> pair_was_, bump_was_;  // per listed contact: touched at the last evaluation
  std::vector<ThreadStats> thread_stats_;
  std::vector<IndexPair> fresh_pairs_;
  std::vector<uint8_t> fresh_image_;
  std::vector<ContactHistory> carried_;
  std::vector<Vec3> wall_point_, wall_velocity_;  // this evaluation's wall positions and velocities
};

// Kinetic energy of translation and rotation (J).
double kinetic_energy(const State& s, const Particles& p);
double rotational_energy(const State& s, const Particles& p);

}  // namespace sievedem
