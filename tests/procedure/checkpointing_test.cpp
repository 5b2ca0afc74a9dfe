// Checkpoints: a restarted run continues the uninterrupted one bit for bit (state, series,
// profiles, run file), and refuses settings that shape the checkpointed state.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "procedure/checkpointing.hpp"

#include "io/checkpoint.hpp"
#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"
#include "procedure/packing.hpp"
#include "procedure/run_outputs.hpp"
#include "procedure/run_scene.hpp"
#include "run/simulation.hpp"
#include "scene/scene.hpp"
#include "../scene/deck_scene_util.hpp"

namespace sievedem {
namespace {

const std::string kScene = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
const std::string kPacking = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve-packing.csv";

Scene thesis_bed(const std::vector<std::string>& sets) {
  Scene sc = load_scene(kScene, sets);
  install_packing(sc, read_packing(kPacking, sc, 0));
  return sc;
}

// Runs the thesis bed to 4·scale ms, and to 2·scale ms then from a checkpoint on; *sorts gets the
// restarted run's count of spatial sorts after the checkpoint.
void expect_restart_bit_for_bit(std::vector<std::string> sets, double scale, long* sorts) {
  const double out = 0.001 * scale, end = 4 * out;
  for (const std::string& s : {fmt::format("run.duration={}", end), fmt::format("output.interval={}", out), std::string("output.zones=5")})
    sets.push_back(s);
  Scene sc = thesis_bed(sets);
  Simulation a(sc);
  SieveMonitor ma(sc, 0.01, 0.0016, out);
  a.run_until(end, out, &ma);

  Simulation b(sc);
  SieveMonitor mb(sc, 0.01, 0.0016, out);
  b.run_until(2 * out, out, &mb);
  const std::string path = ::testing::TempDir() + "/restart_test_checkpoint_" + std::to_string(::getpid()) + ".h5";
  io::write_checkpoint(path, make_checkpoint(b, mb));

  const io::Checkpoint c = io::read_checkpoint(path);
  const Scene sc2 = scene_from_checkpoint(c, path);
  Simulation r(sc2);
  SieveMonitor mr(sc2, 0.01, 0.0016, out);
  restore_checkpoint(c, path, r, mr);
  r.run_until(end, out, &mr);
  std::remove(path.c_str());

  ASSERT_EQ(r.state().size(), a.state().size());
  EXPECT_EQ(r.time(), a.time());
  for (std::size_t k = 0; k < a.state().data().size(); ++k)
    ASSERT_EQ(r.state().data()[k], a.state().data()[k]) << "component " << k;
  ASSERT_EQ(mr.rows().size(), ma.rows().size());
  for (std::size_t k = 0; k < ma.rows().size(); ++k) EXPECT_EQ(mr.rows()[k].kinetic_energy, ma.rows()[k].kinetic_energy);
  const auto pa = ma.profiles().long_term().granular_temperature, pr = mr.profiles().long_term().granular_temperature;
  for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_EQ(pr[k], pa[k]);
  EXPECT_EQ(r.dynamics().particles().id, a.dynamics().particles().id);
  *sorts = r.dynamics().sorts();
}

TEST(Checkpointing, RestartFromACheckpointContinuesBitForBit) {
  long sorts = -1;
  expect_restart_bit_for_bit({}, 1, &sorts);
  EXPECT_EQ(sorts, 0);
}

// A bed sorted in space every 25 steps (neighbor.sort_every): the arrays, ranks and pair keys
// the checkpoint holds are the sorted ones, and the restarted run sorts where the first did
// (over 15–30 ms: the bed has landed on the mesh, and its lists are rebuilt).
TEST(Checkpointing, ASortedBedRestartsBitForBit) {
  long sorts = -1;
  expect_restart_bit_for_bit({"neighbor.sort_every=25"}, 7.5, &sorts);
  EXPECT_GT(sorts, 0);
}

// An inclined open deck ([deck], no feed) restarts bit for bit: tilted gravity, the back plate, a
// sphere discharged past x = L before the checkpoint and one passing the mesh after it.
TEST(Checkpointing, AnInclinedDeckRestartsBitForBit) {
  const Scene sc = parse_scene(inclined_deck_scene(
      "motion = { velocity_amplitude = [0.0, 0.3836, 0.0], frequency = [0.0, 122.1, 0.0] }",
      "inclination = 15.0\napertures_along = 4", R"([[particle]]
diameter = 0.006
position = [0.01, 0.01, 0.005]
[[particle]]
diameter = 0.012
position = [0.02, 0.02, 0.015]
[[particle]]
diameter = 0.006
position = [0.035, 0.012, 0.025]
velocity = [0.3, 0.0, 0.0]
[integrator]
kind = "fixed"
steps_per_collision = 25
[run]
duration = 0.06
)"), "deck.toml");
  Simulation a(sc);
  SieveMonitor ma(sc, 0.01, 0.0012, 0.01);  // σ, the deck area A (m²), the interval
  a.run_until(0.06, 0.01, &ma);

  Simulation b(sc);
  SieveMonitor mb(sc, 0.01, 0.0012, 0.01);
  b.run_until(0.03, 0.01, &mb);
  EXPECT_EQ(b.take_discharges().size(), 1u);  // the fast sphere left past L = 0.04 m before it
  mb.collect_passages(b);
  const std::size_t passed_before = mb.passages().size();
  const std::string path = ::testing::TempDir() + "/restart_deck_checkpoint_" + std::to_string(::getpid()) + ".h5";
  io::write_checkpoint(path, make_checkpoint(b, mb));
  const io::Checkpoint c = io::read_checkpoint(path);
  const Scene sc2 = scene_from_checkpoint(c, path);
  Simulation r(sc2);
  SieveMonitor mr(sc2, 0.01, 0.0012, 0.01);
  restore_checkpoint(c, path, r, mr);
  r.run_until(0.06, 0.01, &mr);
  std::remove(path.c_str());
  mr.collect_passages(r);
  EXPECT_GT(mr.passages().size(), passed_before);  // a passage after the restart
  ASSERT_EQ(r.state().size(), a.state().size());
  EXPECT_EQ(r.time(), a.time());
  for (std::size_t k = 0; k < a.state().data().size(); ++k)
    ASSERT_EQ(r.state().data()[k], a.state().data()[k]) << "component " << k;
}

// Issue 14 item 8: CVODE restarts bit for bit. The uninterrupted run takes its checkpoint as shake()
// does (take_checkpoint: CVODE starts afresh there, at order 1, from the checkpoint's own save); a
// run restored from the file in a new Simulation then continues identically: the same state, bit for
// bit, and the same counters. Before, a restart re-initialised CVODE where the uninterrupted run did
// not, and the states differed at the first step (the last check shows that this one still does).
const std::string kCvodeScene = std::string(SIEVEDEM_SOURCE_DIR) + "/verification/crash_safety/cvode-bed.toml";
const std::string kCvodePacking = std::string(SIEVEDEM_SOURCE_DIR) + "/verification/crash_safety/cvode-bed-packing.csv";

void expect_cvode_restart_bit_for_bit(const std::string& method) {
  const std::vector<std::string> sets = {"run.duration=0.1", "output.interval=0.01", "output.zones=5",
                                         "integrator.method=\"" + method + "\""};
  Scene sc = load_scene(kCvodeScene, sets);
  install_packing(sc, read_packing(kCvodePacking, sc, 0));
  const double t_c = 0.05, t_end = 0.1, dt_out = 0.01;  // s; contacts with the mesh start at ~0.03 s
  Simulation a(sc);
  SieveMonitor ma(sc, 0.01, 0.0016, dt_out);
  a.run_until(t_c, dt_out, &ma);
  const std::string path = ::testing::TempDir() + "/restart_test_cvode_" + method + "_" + std::to_string(::getpid()) + ".h5";
  io::write_checkpoint(path, take_checkpoint(a, ma));
  a.run_until(t_end, dt_out, &ma);

  const io::Checkpoint c = io::read_checkpoint(path);
  std::remove(path.c_str());
  EXPECT_TRUE(cvode_restart_is_exact(c));
  const Scene sc2 = scene_from_checkpoint(c, path);
  Simulation r(sc2);
  SieveMonitor mr(sc2, 0.01, 0.0016, dt_out);
  restore_checkpoint(c, path, r, mr);
  r.run_until(t_end, dt_out, &mr);

  ASSERT_EQ(r.state().size(), a.state().size());
  EXPECT_EQ(r.time(), a.time());
  for (std::size_t k = 0; k < a.state().data().size(); ++k)
    ASSERT_EQ(r.state().data()[k], a.state().data()[k]) << method << ", component " << k;
  EXPECT_EQ(r.integrator().counters().steps, a.integrator().counters().steps);
  EXPECT_EQ(r.integrator().counters().force_evaluations, a.integrator().counters().force_evaluations);
  ASSERT_EQ(mr.rows().size(), ma.rows().size());
  for (std::size_t k = 0; k < ma.rows().size(); ++k) EXPECT_EQ(mr.rows()[k].kinetic_energy, ma.rows()[k].kinetic_energy);

  // The test can fail: a run that never restarts CVODE (the uninterrupted run before this change)
  // is not bit for bit with the restarted one.
  Simulation b(sc);
  SieveMonitor mb(sc, 0.01, 0.0016, dt_out);
  b.run_until(t_c, dt_out, &mb);
  b.run_until(t_end, dt_out, &mb);
  bool differs = b.state().size() != r.state().size();
  for (std::size_t k = 0; !differs && k < b.state().data().size(); ++k) differs = b.state().data()[k] != r.state().data()[k];
  EXPECT_TRUE(differs) << method << ": the restart at t_c changed nothing, so this test shows nothing";
}

TEST(Checkpointing, CvodeAdamsRestartsBitForBit) { expect_cvode_restart_bit_for_bit("adams"); }
TEST(Checkpointing, CvodeBdfRestartsBitForBit) { expect_cvode_restart_bit_for_bit("bdf"); }
// ARKODE's explicit Runge–Kutta: a fresh ERKStep memory at the save, in both runs alike.
TEST(Checkpointing, ArkodeErkRestartsBitForBit) { expect_cvode_restart_bit_for_bit("erk"); }

// Issue 12 item 5: a restarted run.h5 lacked the profiles and snapshots from before the checkpoint
// (compare refused it). The restart copies them from the run file beside the checkpoint: the
// continued run file holds what the uninterrupted one holds, bit for bit.
TEST(Checkpointing, RestartContinuesTheRunFileBitForBit) {
  const std::vector<std::string> sets = {"run.duration=0.004", "output.interval=0.001", "output.zones=5"};
  const Scene sc = thesis_bed(sets);
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("restart_run_file_test_" + std::to_string(::getpid()));
  for (const char* d : {"a", "b", "r"}) std::filesystem::create_directories(dir / d);
  auto h5 = [&](const char* d) { return (dir / d / "run.h5").string(); };
  auto csv = [&](const char* d) { return (dir / d / "series.csv").string(); };

  Simulation a(sc);
  SieveMonitor ma(sc, 0.01, 0.0016, 0.001);
  ma.attach_output(h5("a"), csv("a"), 0.001);
  a.run_until(0.004, 0.001, &ma);
  ma.collect_passages(a);
  ma.close();

  Simulation b(sc);
  SieveMonitor mb(sc, 0.01, 0.0016, 0.001);
  mb.attach_output(h5("b"), csv("b"), 0.001);
  b.run_until(0.0025, 0.001, &mb);  // between two output rows
  mb.collect_passages(b);
  const std::string ck = (dir / "b" / "checkpoint.h5").string();
  io::write_checkpoint(ck, make_checkpoint(b, mb));
  b.run_until(0.0035, 0.001, &mb);  // the run goes on past its checkpoint, then dies
  mb.close();

  const io::Checkpoint c = io::read_checkpoint(ck);
  const io::RunFileHistory history = run_file_history(c, ck);
  EXPECT_EQ(history.profile_time.size(), 2u) << "rows at 0.001 and 0.002 s, not the one b wrote after";
  EXPECT_EQ(history.snapshots.size(), 2u);
  const Scene r_scene = scene_from_checkpoint(c, ck);
  Simulation r(r_scene);
  SieveMonitor mr(r_scene, 0.01, 0.0016, 0.001);
  mr.attach_output(h5("r"), csv("r"), 0.001);
  restore_checkpoint(c, ck, r, mr, &history);
  r.run_until(0.004, 0.001, &mr);
  mr.collect_passages(r);
  mr.close();

  // summary.json's overlap statistics too: the restarted run's equal the uninterrupted one's.
  for (int kind = 0; kind < 3; ++kind) {
    const OverlapSummary &oa = a.overlap_summary(kind), &or_ = r.overlap_summary(kind);
    EXPECT_EQ(oa.max_ratio, or_.max_ratio) << contact_kind_name(kind);
    EXPECT_EQ(oa.time_above, or_.time_above) << contact_kind_name(kind);
    EXPECT_EQ(oa.samples(), or_.samples()) << contact_kind_name(kind);
    EXPECT_TRUE(std::equal(std::begin(oa.histogram), std::end(oa.histogram), std::begin(or_.histogram)))
        << contact_kind_name(kind);
  }
  EXPECT_GT(a.overlap_summary(ContactEvent::pair).samples(), 0u) << "the packed bed's spheres touch";

  std::vector<double> times;
  for (const SeriesRow& row : ma.rows()) times.push_back(row.time);
  ASSERT_EQ(times.size(), 4u);
  const auto fields = SieveMonitor::profile_fields();
  const io::RunFileHistory ha = io::read_run_history(h5("a"), times, fields, 4, 4);
  const io::RunFileHistory hr = io::read_run_history(h5("r"), times, fields, 4, 4);
  auto same = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(ha.profile_time, hr.profile_time));
  for (std::size_t f = 0; f < fields.size(); ++f) EXPECT_TRUE(same(ha.profiles[f], hr.profiles[f])) << fields[f].name;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(ha.snapshots[k].time, hr.snapshots[k].time);
    EXPECT_TRUE(same(ha.snapshots[k].position, hr.snapshots[k].position)) << "snapshot " << k;
    EXPECT_TRUE(same(ha.snapshots[k].angular_velocity, hr.snapshots[k].angular_velocity)) << "snapshot " << k;
  }
  bool sealed = false;
  io::File fa = io::open_run_file(h5("a"), &sealed), fr = io::open_run_file(h5("r"), &sealed);
  EXPECT_TRUE(sealed);
  io::Group sa = io::open_group(fa.get(), "series", h5("a")), sr = io::open_group(fr.get(), "series", h5("r"));
  for (const std::string& name : io::link_names(sa.get(), h5("a")))
    EXPECT_TRUE(same(io::read_double_array(sa.get(), name, h5("a")), io::read_double_array(sr.get(), name, h5("r"))))
        << "/series/" << name;
  std::filesystem::remove_all(dir);
}

// Issue 12 item 2: `restart --set output.zones=400` of a 40-zone run read 400 zones' sums from a
// checkpoint holding 40 (a heap over-read, garbage profiles, exit 0). The settings that shape the
// checkpointed diagnostics are refused naming the key; a monitor state of the wrong size is refused.
TEST(Checkpointing, RestartRefusesSettingsThatShapeTheCheckpointedState) {
  Scene sc = thesis_bed({"run.duration=0.002", "output.interval=0.001", "output.zones=5"});
  Simulation sim(sc);
  SieveMonitor mon(sc, 0.01, 0.0016, 0.001);
  sim.run_until(0.001, 0.001, &mon);
  const io::Checkpoint c = make_checkpoint(sim, mon);
  const std::string path = "dir/checkpoint.h5";
  auto refused_key = [&](const std::vector<std::string>& sets) -> std::string {
    try {
      scene_from_checkpoint(c, path, sets);
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("cannot change on restart"), std::string::npos) << e.what();
      return e.key();
    }
    return "";
  };
  EXPECT_EQ(refused_key({"output.zones=400"}), "output.zones");
  EXPECT_EQ(refused_key({"output.zone_height=0.02"}), "output.zone_height");
  EXPECT_EQ(refused_key({"output.interval=0.002"}), "output.interval");
  EXPECT_EQ(refused_key({"output.zones=5", "output.interval=0.001", "run.duration=0.004"}), "");
  EXPECT_EQ(refused_key({"output.snapshot_interval=0.0005", "output.checkpoint_interval=0.001"}), "");
  {
    // output.interval unset: a longer run.duration keeps the checkpointed interval (duration/100 of
    // the run that wrote it), instead of changing it to the new duration's hundredth.
    Scene unset = thesis_bed({"run.duration=0.002", "output.zones=5", "output.interval=0"});
    Simulation su(unset);
    SieveMonitor mu(unset, 0.01, 0.0016, 0.002 / 100);
    su.run_until(0.001, 0.002 / 100, &mu);
    const Scene longer = scene_from_checkpoint(make_checkpoint(su, mu), path, {"run.duration=0.004"});
    EXPECT_EQ(longer.duration, 0.004);
    EXPECT_EQ(longer.output.interval, 0.002 / 100);
  }

  // A checkpoint whose monitor state is another zone count's, or cut: refused, never over-read.
  for (std::size_t size : {std::size_t{0}, std::size_t{6}, c.real.at("monitor").size() - 1,
                           c.real.at("monitor").size() + 7}) {
    io::Checkpoint bad = c;
    bad.real["monitor"].resize(size, 1.0);
    const Scene r_scene = scene_from_checkpoint(bad, path);
    Simulation r(r_scene);
    SieveMonitor mr(r_scene, 0.01, 0.0016, 0.001);
    try {
      restore_checkpoint(bad, path, r, mr);
      ADD_FAILURE() << "a monitor state of " << size << " values was accepted";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("zones need"), std::string::npos) << e.what();
    }
  }
  // Cut contact histories and series rows: refused naming the array.
  for (const char* name : {"pair_history", "wall_history", "series", "passages", "fixed_force"}) {
    io::Checkpoint bad = c;
    auto& v = bad.real[name];
    v.push_back(0.5);
    const Scene r_scene = scene_from_checkpoint(bad, path);
    Simulation r(r_scene);
    SieveMonitor mr(r_scene, 0.01, 0.0016, 0.001);
    EXPECT_THROW(restore_checkpoint(bad, path, r, mr), io::IoError) << name;
  }
}

}  // namespace
}  // namespace sievedem
