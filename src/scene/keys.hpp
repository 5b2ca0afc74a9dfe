// The valid keys of each scene table, for refusing unknown ones with the nearest valid name.
#pragma once
#include <string>
#include <vector>

namespace sievedem::keys {

inline const std::vector<std::string> top = {"gravity", "material", "particle", "wall", "box", "integrator",
                                             "run", "neighbor", "sieve", "pour", "output", "watchdog",
                                             "deck", "feed"};
// [deck] (an inclined screen) and [feed] (a continuous feed; with the [pour] size keys).
inline const std::vector<std::string> deck = {"inclination", "g", "apertures_along"};
inline const std::vector<std::string> feed = {"rate", "length", "heights", "velocity", "seed", "window_start",
                                              "diameter", "material", "diameters", "mass_fractions",
                                              "number_fractions", "materials", "distribution", "classes"};
inline const std::vector<std::string> material = {"name", "density", "stiffness", "restitution", "friction",
                                                  "tangential_stiffness_ratio", "normal_model",
                                                  // the peers' laws (hooke, hertz; history, mindlin)
                                                  "tangential_model", "gamma_n", "gamma_t", "dampflag",
                                                  "youngs_modulus", "poisson_ratio", "tangential_damping_ratio",
                                                  "limit_damping"};
inline const std::vector<std::string> particle = {"id", "material", "diameter", "position", "velocity",
                                                  "angular_velocity"};
inline const std::vector<std::string> wall = {"kind", "point", "normal", "material", "motion"};
inline const std::vector<std::string> box = {"periodic", "lo", "hi"};
inline const std::vector<std::string> integrator_fixed = {"kind", "scheme", "steps_per_collision", "dt"};
inline const std::vector<std::string> integrator_cvode = {"kind", "method", "rtol", "atol", "max_step", "events"};
inline const std::vector<std::string> neighbor = {"skin", "rule", "search", "sort_every"};
inline const std::vector<std::string> run = {"duration", "procedure", "packing"};
inline const std::vector<std::string> sieve = {"lattice", "pitch", "apertures", "aperture", "bump_diameter",
                                               "floor_y", "material", "motion"};
inline const std::vector<std::string> pour = {"count", "diameter", "material", "seed", "aperture", "height",
                                              "kinetic_energy_threshold", "max_time", "growth_time",
                                              // a size distribution (issue 18)
                                              "diameters", "mass_fractions", "number_fractions", "materials",
                                              "distribution", "classes"};
// [sieve.motion] / [[wall]] motion: per-axis amplitudes and frequencies, or the thesis's parameters.
inline const std::vector<std::string> motion = {"velocity_amplitude", "frequency", "phase"};
inline const std::vector<std::string> motion_thesis = {"alpha", "vn2", "gamma", "g", "phase"};
inline const std::vector<std::string> output = {"interval", "checkpoint_interval", "snapshot_interval", "zones",
                                                "zone_height", "samples_per_interval", "progress", "dump",
                                                "partition_times"};
// [watchdog]: the limits at which a run stops as numerically broken.
inline const std::vector<std::string> watchdog = {"max_overlap", "max_energy_rise"};

}  // namespace sievedem::keys
