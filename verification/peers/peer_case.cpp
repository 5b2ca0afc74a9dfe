// One cross-validation case on the sievedem side (verification/peers/run_peers.py writes the scene
// and the matching LAMMPS input): runs the scene's fixed steps and prints, one "key value" line
// each, the contact time (steps with a contact × dt, sampled where LAMMPS's end-of-step output
// samples it), the largest overlap, and each particle's final velocity and angular velocity:
//   contact_time T
//   max_overlap D
//   particle ID vx vy vz wx wy wz
//   sievedem_peer_case SCENE.toml
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

#include "scene/scene.hpp"
#include "run/simulation.hpp"

namespace {

struct Track : sievedem::Observer {
  long contact_steps = 0;
  double max_ratio = 0.0;
  void on_step(const sievedem::Simulation&, const sievedem::EvaluationStats& st) override {
    if (st.contacts > 0) ++contact_steps;
    max_ratio = std::max(max_ratio, st.max_overlap_ratio);
  }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace sievedem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: sievedem_peer_case SCENE.toml\n");
    return 2;
  }
  try {
    Scene sc = load_scene(argv[1]);
    Simulation sim(sc);
    sim.dynamics().set_threads(1);
    Track track;
    sim.watchdog().max_overlap_ratio = 1.0;  // the cases press hard (Chung & Ooi test 1: 1.4 % of d)
    sim.run_until(sc.duration, 0.0, &track);
    const auto& p = sim.dynamics().particles();
    fmt::print("steps {}\ncontact_time {:.17g}\nmax_overlap {:.17g}\n", sim.integrator().counters().steps,
               track.contact_steps * sim.dt(), track.max_ratio * 2 * p.min_radius());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto v = sim.state().vel().col(i);
      const auto w = sim.state().omega().col(i);
      fmt::print("particle {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], v[0], v[1], v[2], w[0],
                 w[1], w[2]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sievedem_peer_case: %s\n", e.what());
    return 1;
  }
  return 0;
}
