// A scene's validated parameters: what a simulation is made of and the procedure and outputs that
// run it, as the readers (scene/read_*.hpp) leave them and scene/build.hpp completes them.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "integrate/integrator_settings.hpp"
#include "model/model.hpp"
#include "neighbor/rebuild_rule.hpp"
#include "run/simulation.hpp"
#include "scene/size_distribution.hpp"

namespace sievedem {

struct OutputSettings {
  double interval = 0;             // s, diagnostics and series (dtout); 0 = duration/100
  double checkpoint_interval = 0;  // s (dtdump); 0 = none
  double snapshot_interval = 0;    // s; 0 = first and last only
  int zones = 0;                   // y-zones for depth profiles; 0 = none
  double zone_height = 0;          // m; 0 = one diameter
  int samples_per_interval = 50;   // profile samples per output interval
  std::string progress = "auto";   // auto | bar | lines | none
  std::string dump = "none";       // none | single (DIR/dump.lammpstrj) | per_snapshot (DIR/dump/NNNNNN.lammpstrj)
  std::vector<double> partition_times;  // s, the partition curve's times (a pour size distribution's); empty = the end
};

struct PourSettings {
  int count = 0;
  double diameter = 0;     // m
  int material = 0;
  uint64_t seed = 1;
  double aperture = 0;     // S2 while pouring, m (< diameter)
  double height = 0;       // m, top of the insertion region; 0 = from the count and a loose fraction
  double kinetic_energy_threshold = 0;  // J per particle; 0 = 1e-6·m g d
  double max_time = 0;     // s; 0 = 2 s
  double growth_time = 0;  // s, radius growth (Findrad); 0 = 0.02 s
  // A size distribution (issue 18; scene/size_distribution.hpp): the law, and the drawn diameter (m)
  // and material of each sphere, drawn when the scene is read (empty for one diameter). With one,
  // `diameter` above is the reference σ of the hold-up m_t = Σ V/(A σ): the number-mean diameter
  // of the draw.
  SizeDistribution size;
  std::vector<double> diameters;
  std::vector<int> materials;
  bool polydisperse() const { return !diameters.empty(); }
  double min_diameter() const;  // m, the smallest sphere (the diameter when there is one)
  double max_diameter() const;  // m
  double mean_volume() const;   // m³ per sphere
};

// An inclined screen deck (issue 18 item 5; [deck]): the mesh stays in the x-z plane and gravity
// is tilted instead, g = |g| (sin θ, −cos θ, 0), so the bed flows towards +x. Not periodic along x:
// a back plate (a plane wall at x = 0 moving with the mesh) and an open discharge end at
// x = L = apertures_along · S, past which a sphere leaves as discharged (oversize product).
struct DeckSettings {
  double inclination = 0;  // θ, rad (read in degrees)
  double g = 0;            // |g|, m/s²
  int apertures_along = 0; // mesh apertures along x (the deck's length L = apertures_along · S)
  double length = 0;       // L, m
};

// A continuous feed ([feed]; procedure/feed.hpp): spheres inserted at a mass rate in a region
// above the deck's upstream end, x in [back plate excursion + r, length − r], the centre y in
// floor_y + [heights[0] + r, heights[1] − r], any z; sizes drawn from the feed's own size
// distribution (the [pour] keys), positions from their own seeded stream.
struct FeedSettings {
  double rate = 0;                // kg/s
  double length = 0;              // L_feed, m (x extent of the region from the back plate)
  double height_lo = 0, height_hi = 0;  // m above the mesh plane floor_y
  Vec3 velocity = Vec3::Zero();   // m/s, each sphere's initial velocity
  double window_start = 0;        // s, start of the steady-state window of the efficiencies
  PourSettings size;              // the size distribution and the diameters drawn (count = the pool)
  uint64_t seed = 1;
};

// A scene: what a simulation is made of (SimulationSetup: path, model, particles, state, integrator,
// neighbour and watchdog settings; [watchdog] max_overlap and max_energy_rise fill the last) and
// the procedure and outputs that run it.
struct Scene : SimulationSetup {
  std::string text;        // scene TOML as run (after --set), for the output files
  OutputSettings output;
  double duration = 0;     // s
  std::optional<PourSettings> pour;
  std::optional<DeckSettings> deck;  // an inclined deck ([deck])
  std::optional<FeedSettings> feed;  // a continuous feed ([feed])
  bool shake = false;      // [run] procedure includes shaking
  std::string packing;     // [run] packing: a packing file to start the shake from
  std::optional<double> shake_aperture;  // S2 for shaking when the pour used another
  std::vector<std::string> notes;  // derived values worth printing (db2 from S2, dt and n, ...)
  // Where each key was given, for checks made after reading (the time step, the output intervals,
  // the periodic box, the floor motion): key path -> (file, or "--set key" for an override; line, 0
  // for none). Every key but those of [[particle]] entries.
  std::map<std::string, std::pair<std::string, int>> key_lines;
  std::map<std::string, double> motion_parameters;  // "sieve.motion.alpha", ".gamma" as given, for messages
};

// Where the first of the keys given was given: (file or "--set key", line); (scene path, 0) if none.
std::pair<std::string, int> key_place(const Scene& sc, const std::string& a, const std::string& b = "",
                                      const std::string& c = "");

// The bytes a run of the scene with `particles` spheres will write (run.h5 snapshots and series,
// series.csv), estimated from the output intervals and the duration; and, when that exceeds
// kLargeOutputBytes, a warning naming the estimate and the key to change ("" otherwise).
inline constexpr double kLargeOutputBytes = 1e9;
double estimate_output_bytes(const Scene& scene, std::size_t particles);
std::string output_size_warning(const Scene& scene, std::size_t particles);

}  // namespace sievedem
