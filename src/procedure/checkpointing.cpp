#include "procedure/checkpointing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "integrate/cvode.hpp"
#include "io/run_file.hpp"
#include "procedure/packing.hpp"

namespace sievedem {

namespace {

constexpr int kHistoryFields = 9;

void pack_histories(const std::vector<ContactHistory>& h, std::vector<double>& out) {
  for (const auto& c : h) {
    const double f[kHistoryFields] = {c.alpha_max, c.tangential.force.x(), c.tangential.force.y(), c.tangential.force.z(),
                                      c.tangential.slip_dir.x(), c.tangential.slip_dir.y(), c.tangential.slip_dir.z(),
                                      c.tangential.t_star, c.touching ? 1.0 : 0.0};
    out.insert(out.end(), f, f + kHistoryFields);
  }
}

std::vector<ContactHistory> unpack_histories(const std::vector<double>& v) {
  std::vector<ContactHistory> out(v.size() / kHistoryFields);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* f = v.data() + k * kHistoryFields;
    out[k].alpha_max = f[0];
    out[k].tangential.force = Vec3(f[1], f[2], f[3]);
    out[k].tangential.slip_dir = Vec3(f[4], f[5], f[6]);
    out[k].tangential.t_star = f[7];
    out[k].touching = f[8] != 0.0;
  }
  return out;
}

std::vector<int64_t> keys(const std::vector<IndexPair>& v) {
  std::vector<int64_t> k;
  for (const auto& p : v) k.push_back(static_cast<int64_t>(p.key));
  return k;
}

template <class T>
const T& need(const std::map<std::string, T>& m, const std::string& key, const std::string& path) {
  auto it = m.find(key);
  if (it == m.end()) throw io::IoError(path + ": checkpoint lacks '" + key + "'");
  return it->second;
}

// A count stored as a scalar: a whole number >= 0.
std::size_t count(const io::Checkpoint& c, const std::string& key, const std::string& path) {
  const double v = need(c.scalar, key, path);
  if (!(v >= 0 && v <= 1e15 && v == std::floor(v)))
    throw io::IoError(fmt::format("{}: checkpoint '{}' = {} is not a count", path, key, v));
  return static_cast<std::size_t>(v);
}

}  // namespace

io::Checkpoint make_checkpoint(const Simulation& sim, const SieveMonitor& mon) {
  io::Checkpoint c;
  const ForceField& dyn = sim.dynamics();
  const Particles& p = dyn.particles();
  c.text["scene"] = mon.scene_text();
  c.text["scene_name"] = mon.scene_path();
  c.scalar["time"] = sim.time();
  c.real["state"] = sim.state().data();
  c.integer["id"] = p.id;
  c.integer["rank"] = p.rank;  // the contact lists' order and the keys below (core/state.hpp)
  c.integer["material"] = std::vector<int64_t>(p.material.begin(), p.material.end());
  c.real["radius"] = p.radius;
  const auto& k = sim.integrator().counters();
  c.integer["counters"] = {k.steps, k.force_evaluations, k.neighbor_rebuilds, k.jacobian_evaluations, k.linear_solves,
                           k.root_events, k.reinitialisations, k.error_test_failures, k.convergence_failures};
  if (const auto* fs = dynamic_cast<const FixedStep*>(&sim.integrator())) {
    c.scalar["fixed_primed"] = fs->primed() ? 1 : 0;
    c.real["fixed_force"] = fs->last_forces().force;
    c.real["fixed_torque"] = fs->last_forces().torque;
  }
  if (const auto* cv = dynamic_cast<const CvodeIntegrator*>(&sim.integrator())) {
    CvodeIntegrator::Saved saved = cv->save();
    c.real["cvode_real"] = std::move(saved.real);
    c.integer["cvode_integer"] = std::move(saved.integer);
    // 1: the run that wrote it restarts CVODE here too (take_checkpoint), so a restart from it is
    // bit for bit; 0: written at a signal between checkpoint times, where the run did not.
    c.scalar["cvode_exact"] = sim.stopped() ? 0 : 1;
  }
  c.real["x_at_build"] = dyn.positions_at_build();
  c.scalar["last_build_time"] = dyn.last_rebuild_time();
  c.integer["pair_keys"] = keys(dyn.pairs());
  c.integer["bump_keys"] = keys(dyn.bumps());
  std::vector<double> h;
  pack_histories(dyn.pair_history(), h);
  c.real["pair_history"] = h;
  h.clear();
  pack_histories(dyn.bump_history(), h);
  c.real["bump_history"] = h;
  h.clear();
  pack_histories(dyn.wall_history(), h);
  c.real["wall_history"] = h;
  c.real["monitor"] = mon.pack();
  std::vector<double> rows;
  for (const SeriesRow& r : mon.rows()) {
    const double* f = &r.time;
    rows.insert(rows.end(), f, f + sizeof(SeriesRow) / sizeof(double));
  }
  c.real["series"] = rows;
  if (mon.classes() > 0) c.real["series_classes"] = mon.class_rows();  // a pour with a size distribution only
  std::vector<double> pass;
  for (const auto& ps : mon.passages()) {
    const double f[5] = {double(ps.id), ps.time, ps.velocity.x(), ps.velocity.y(), ps.velocity.z()};
    pass.insert(pass.end(), f, f + 5);
  }
  c.real["passages"] = pass;
  // The overlap statistics per contact kind: max, time above, histogram (counts exact below 2^53).
  std::vector<double> overlaps;
  for (int kind = 0; kind < 3; ++kind) {
    const OverlapSummary& o = sim.overlap_summary(kind);
    overlaps.push_back(o.max_ratio);
    overlaps.push_back(o.time_above);
    for (uint64_t h : o.histogram) overlaps.push_back(static_cast<double>(h));
  }
  c.real["overlap_summary"] = overlaps;
  // What the run file holds at this moment: a restart carries these rows over from it (item 5).
  c.scalar["run_file_profile_rows"] = static_cast<double>(mon.profile_rows_written());
  c.scalar["run_file_snapshots"] = static_cast<double>(mon.snapshots_written());
  return c;
}

io::Checkpoint take_checkpoint(Simulation& sim, const SieveMonitor& mon) {
  io::Checkpoint c = make_checkpoint(sim, mon);
  if (auto* cv = dynamic_cast<CvodeIntegrator*>(&sim.integrator()); cv && !sim.stopped())
    cv->resume({need(c.real, "cvode_real", "checkpoint"), need(c.integer, "cvode_integer", "checkpoint")});
  return c;
}

bool cvode_restart_is_exact(const io::Checkpoint& c) {
  if (!c.integer.count("cvode_integer") || !c.real.count("cvode_real")) return false;
  auto it = c.scalar.find("cvode_exact");
  return it != c.scalar.end() && it->second == 1;
}

Scene scene_from_checkpoint(const io::Checkpoint& c, const std::string& path, const std::vector<std::string>& sets) {
  for (const auto& s : sets)
    if (s.rfind("run.duration=", 0) != 0 && s.rfind("output.", 0) != 0)
      throw SceneError("--set", 0, s.substr(0, s.find('=')), "cannot change on a restart",
                       "run.duration or output.* (the rest would not continue the same run)");
  Scene sc = parse_scene(need(c.text, "scene", path), need(c.text, "scene_name", path), sets);
  if (!sets.empty()) {
    // The settings that shape the checkpointed diagnostics: the zone grid (the sums are per zone) and
    // the output interval (the collision counts and the flow rate are per interval).
    const Scene was = parse_scene(need(c.text, "scene", path), need(c.text, "scene_name", path));
    auto refuse = [&](const std::string& key, const std::string& found, const std::string& allowed) {
      throw SceneError("--set", 0, key, found + ": it cannot change on restart (the checkpoint's diagnostics depend on it)",
                       allowed);
    };
    if (sc.output.zones != was.output.zones)
      refuse("output.zones", std::to_string(sc.output.zones), "the checkpointed run's " + std::to_string(was.output.zones));
    if (sc.output.zone_height != was.output.zone_height)
      refuse("output.zone_height", fmt::format("{}", sc.output.zone_height),
             fmt::format("the checkpointed run's {}", was.output.zone_height));
    auto interval = [](const Scene& s) { return s.output.interval > 0 ? s.output.interval : s.duration / 100; };
    // Unset in both, the interval would follow a new run.duration (duration/100): it stays the
    // checkpointed run's instead, so that a restart can lengthen a run.
    if (sc.output.interval == was.output.interval && sc.output.interval <= 0) sc.output.interval = interval(was);
    if (interval(sc) != interval(was)) {
      refuse("output.interval", fmt::format("{} s", interval(sc)),
             fmt::format("the checkpointed run's {} s", interval(was)));
    }
  }
  const auto& id = need(c.integer, "id", path);
  const auto& mat = need(c.integer, "material", path);
  const auto& radius = need(c.real, "radius", path);
  const auto& y = need(c.real, "state", path);
  if (mat.size() != id.size() || radius.size() != id.size() || y.size() != 9 * id.size())
    throw io::IoError(path + ": checkpoint arrays disagree on the particle count");
  Packing pk;
  pk.state = State(id.size());
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (mat[i] < 0 || mat[i] >= static_cast<int64_t>(sc.model.materials.size()))
      throw io::IoError(path + ": checkpoint names a material the scene lacks");
    pk.particles.add(id[i], static_cast<int>(mat[i]), 2 * radius[i], sc.model.materials[mat[i]].density);
    pk.particles.radius[i] = radius[i];  // bit for bit, not via the diameter
  }
  // The ranks of a sorted bed (a checkpoint without them predates sorting: ranks from the ids).
  if (auto r = c.integer.find("rank"); r != c.integer.end()) {
    if (r->second.size() != id.size()) throw io::IoError(path + ": checkpoint arrays disagree on the particle count");
    for (std::size_t i = 1; i < id.size(); ++i)
      if (r->second[i] <= r->second[i - 1]) throw io::IoError(path + ": checkpoint ranks do not increase with the index");
    pk.particles.rank = r->second;
  }
  pk.state.data() = y;
  install_packing(sc, pk);
  return sc;
}

io::RunFileHistory run_file_history(const io::Checkpoint& c, const std::string& path) {
  const std::size_t rows = count(c, "run_file_profile_rows", path);
  const std::size_t snapshots = count(c, "run_file_snapshots", path);
  io::RunFileHistory none;
  if (rows == 0 && snapshots == 0) return none;
  const std::string run_file = (std::filesystem::path(path).parent_path() / "run.h5").string();
  const auto& series = need(c.real, "series", path);
  constexpr std::size_t w = sizeof(SeriesRow) / sizeof(double);
  std::vector<double> times;
  for (std::size_t k = 0; k + w <= series.size(); k += w) times.push_back(series[k]);
  try {
    return io::read_run_history(run_file, times, SieveMonitor::profile_fields(), rows, snapshots);
  } catch (const io::IoError& e) {
    throw io::IoError(fmt::format("{} (restart continues the run file beside the checkpoint {}, whose first {} profile "
                                  "rows and {} snapshots it copies)",
                                  e.what(), path, rows, snapshots));
  }
}

void restore_checkpoint(const io::Checkpoint& c, const std::string& path, Simulation& sim, SieveMonitor& mon,
                        const io::RunFileHistory* history) {
  const std::size_t n = sim.state().size();
  auto sized = [&](const std::vector<double>& v, std::size_t expected, const char* name) -> const std::vector<double>& {
    if (v.size() != expected)
      throw io::IoError(fmt::format("{}: checkpoint '{}' has {} values, expected {}", path, name, v.size(), expected));
    return v;
  };
  sim.state().data() = sized(need(c.real, "state", path), sim.state().data().size(), "state");
  sim.set_time(need(c.scalar, "time", path));
  ForceField& dyn = sim.dynamics();
  const auto& xb = need(c.real, "x_at_build", path);
  if (xb.size() != 3 * sim.state().size()) throw io::IoError(path + ": x_at_build has the wrong size");
  dyn.restore_neighbors(sim.state(), xb, need(c.scalar, "last_build_time", path));
  auto to_keys = [](const std::vector<int64_t>& v) { return std::vector<uint64_t>(v.begin(), v.end()); };
  const auto& pair_keys = need(c.integer, "pair_keys", path);
  const auto& bump_keys = need(c.integer, "bump_keys", path);
  sized(need(c.real, "pair_history", path), kHistoryFields * pair_keys.size(), "pair_history");
  sized(need(c.real, "bump_history", path), kHistoryFields * bump_keys.size(), "bump_history");
  sized(need(c.real, "wall_history", path), kHistoryFields * dyn.wall_history().size(), "wall_history");
  for (const auto* keys : {&pair_keys, &bump_keys})
    if (!std::is_sorted(keys->begin(), keys->end(),
                        [](int64_t a, int64_t b) { return static_cast<uint64_t>(a) < static_cast<uint64_t>(b); }))
      throw io::IoError(path + ": checkpoint contact keys are not in order");
  dyn.restore_histories(to_keys(pair_keys), unpack_histories(need(c.real, "pair_history", path)), to_keys(bump_keys),
                        unpack_histories(need(c.real, "bump_history", path)),
                        unpack_histories(need(c.real, "wall_history", path)));
  const auto& k = need(c.integer, "counters", path);
  if (k.size() != 9) throw io::IoError(path + ": counters have the wrong size");
  if (auto* fs = sim.fixed_step()) {
    Forces f;
    // Carried forces are read only once primed (before the first step they may be empty).
    const bool primed = need(c.scalar, "fixed_primed", path) != 0;
    const auto& force = need(c.real, "fixed_force", path);
    const auto& torque = need(c.real, "fixed_torque", path);
    f.force = primed || !force.empty() ? sized(force, 3 * n, "fixed_force") : force;
    f.torque = primed || !torque.empty() ? sized(torque, 3 * n, "fixed_torque") : torque;
    fs->restore(primed, f);
    IntegratorCounters& ic = fs->counters();
    ic.steps = k[0];
    ic.force_evaluations = k[1];
    ic.neighbor_rebuilds = k[2];
  }
  if (auto* cv = dynamic_cast<CvodeIntegrator*>(&sim.integrator())) {
    // A checkpoint without the CVODE save (written by a fixed-step run, or by an older build):
    // CVODE is set up afresh from the state and the histories, to its tolerances only.
    auto r = c.real.find("cvode_real");
    auto i = c.integer.find("cvode_integer");
    if (r != c.real.end() && i != c.integer.end()) cv->resume({r->second, i->second});
  }
  const std::vector<double>& overlaps =
      sized(need(c.real, "overlap_summary", path), 3 * (2 + OverlapKindStats::kBins), "overlap_summary");
  for (int kind = 0; kind < 3; ++kind) {
    const double* f = overlaps.data() + kind * (2 + OverlapKindStats::kBins);
    OverlapSummary o;
    o.max_ratio = f[0];
    o.time_above = f[1];
    for (int b = 0; b < OverlapKindStats::kBins; ++b) {
      if (!(f[2 + b] >= 0 && f[2 + b] <= 0x1p53 && f[2 + b] == std::floor(f[2 + b])))
        throw io::IoError(fmt::format("{}: checkpoint 'overlap_summary' holds a count that is no whole number", path));
      o.histogram[b] = static_cast<uint64_t>(f[2 + b]);
    }
    sim.restore_overlap_summary(kind, o);
  }
  try {
    mon.unpack(need(c.real, "monitor", path));
    const auto classes = c.real.find("series_classes");
    mon.restore_history(need(c.real, "series", path), need(c.real, "passages", path),
                        classes == c.real.end() ? std::vector<double>{} : classes->second);
  } catch (const std::length_error& e) {
    throw io::IoError(fmt::format("{}: checkpoint does not fit this run: {}", path, e.what()));
  }
  if (history) mon.restore_run_file(*history);
}

}  // namespace sievedem
