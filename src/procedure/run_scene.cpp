#include "procedure/run_scene.hpp"

#include <fmt/format.h>

#include "io/text_output.hpp"
#include "procedure/simulation.hpp"

namespace sievedem {

RunReport run_scene(const Scene& scene, const RunOptions& opt) {
  Simulation sim(scene);
  if (opt.prepare_output) opt.prepare_output();
  if (opt.progress) opt.progress("run", -1, "");
  sim.run_until(scene.duration, 0.0, nullptr, [&](double f) {
    if (opt.progress) opt.progress("run", f, fmt::format("t = {:.4g} s", f * scene.duration));
  });
  const std::string dir = opt.output_dir;
  write_final_csv(dir + "/final.csv", sim.dynamics().particles(), sim.state());
  const auto& c = sim.integrator().counters();
  write_summary_json(dir + "/summary.json",
                     {{"integrator", json_string("fixed")},
                      {"scheme", json_string(sim.integrator().name())},
                      {"steps", json_number(c.steps)},
                      {"force_evaluations", json_number(c.force_evaluations)},
                      {"neighbor_rebuilds", json_number(c.neighbor_rebuilds)},
                      {"wall_seconds", json_number(sim.wall_seconds())},
                      {"simulated_seconds", json_number(sim.time())},
                      {"dt", json_number(sim.dt())},
                      {"steps_per_collision", json_number(scene.integrator.steps_per_collision)},
                      {"contact_time", json_number(scene.integrator.contact_time)},
                      {"particles", json_number(sim.state().size())}});
  RunReport r;
  r.text = fmt::format("ran {} steps of dt = {:.6g} s (n = {:.4g}) to t = {:.6g} s in {:.3g} s wall; wrote {}/final.csv, {}/summary.json\n",
                       c.steps, sim.dt(), scene.integrator.steps_per_collision, sim.time(), sim.wall_seconds(), dir, dir);
  return r;
}

}  // namespace sievedem
