// The sieving simulation end to end on small cases with known outcomes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "procedure/run_outputs.hpp"
#include "io/checkpoint.hpp"
#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"
#include "procedure/checkpointing.hpp"
#include "procedure/packing.hpp"
#include "procedure/run_scene.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

const std::string kScene = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
const std::string kPacking = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve-packing.csv";

Scene thesis_bed(const std::vector<std::string>& sets) {
  Scene sc = load_scene(kScene, sets);
  install_packing(sc, read_packing(kPacking, sc, 0));
  return sc;
}

TEST(Sieve, RoughSpheresDoNotPassAClosedStillMesh) {
  // μ = 0.8, S2 = 0.95 σ < σ, no vibration: the bed rests on the mesh (thesis 3.1).
  Scene sc = thesis_bed({"sieve.aperture=0.0095", "sieve.motion={ velocity_amplitude = [0.0, 0.0, 0.0] }"});
  Simulation sim(sc);
  sim.run_until(0.03, 0.0, nullptr);
  EXPECT_EQ(sim.take_passages().size(), 0u);
  EXPECT_EQ(sim.state().size(), 611u);
}

// A sphere resting on a plane that vibrates vertically with Γ = a ω²/g: it stays in contact for
// Γ < 1 (the floor never accelerates downward faster than g) and leaves it for Γ > 1.
long contacts_started_after_rest(double gamma) {
  const double f = 50.0, w = 2 * M_PI * f, g = 9.81;
  const double vamp = gamma * g / w;  // a ω = vamp, a ω² = Γ g
  const double m = 1200 * M_PI * 1e-6 / 6;
  const double y0 = 0.005 - m * g / 1.55e5;  // static overlap mg/K1
  const std::string text = R"(
gravity = [0.0, -9.81, 0.0]
[[material]]
name = "acrylic"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[[particle]]
diameter = 0.01
position = [0.0, )" + std::to_string(y0) + R"(, 0.0]
[[wall]]
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
motion = { velocity_amplitude = [0.0, )" + std::to_string(vamp) + R"(, 0.0], frequency = [0.0, 50.0, 0.0], phase = [0.0, 1.5707963267948966, 0.0] }
[integrator]
steps_per_collision = 50
[run]
duration = 0.1
)";
  // The phase π/2 starts the floor at rest at its lowest point... v = −vamp sin ωt: it begins by
  // moving down, so a Γ > 1 floor drops away from the sphere within the first period.
  Scene sc = parse_scene(text, "vibrating-plane");
  Simulation sim(sc);
  struct Count : Observer {
    long started = 0;
    void on_step(const Simulation& s, const EvaluationStats& st) override {
      if (s.time() > 1e-4) started += static_cast<long>(st.started.size());
    }
  } count;
  sim.run_until(0.1, 0.0, &count);
  return count.started;
}

TEST(Sieve, SphereOnVibratingPlaneLeavesItOnlyAboveGammaOne) {
  EXPECT_EQ(contacts_started_after_rest(0.5), 0);
  EXPECT_GT(contacts_started_after_rest(2.0), 0);
}

TEST(Sieve, MassHoldupOfHandPlacedSpheresIsExact) {
  // N spheres well above the floor: m_t = N π σ²/(6A) (eq. 2-8-1).
  Scene sc = load_scene(kScene);
  Packing pk;
  const int n = 7;
  pk.state = State(n);
  for (int i = 0; i < n; ++i) {
    pk.particles.add(i, 0, 0.01, 1200);
    pk.state.pos().col(i) = Vec3(0.005 + 0.005 * (i % 4), 0.03 + 0.012 * i, 0.02);
  }
  install_packing(sc, pk);
  Simulation sim(sc);
  SieveMonitor mon(sc, 0.01, 0.04 * 0.04, 0.01);
  EXPECT_NEAR(mon.holdup(sim), n * M_PI * 1e-4 / (6 * 0.0016), 1e-12);
}

// A snapshot at every multiple of snapshot_interval, though dt does not divide the output interval
// (outputs fall within half a step of their grid points, ahead or behind).
TEST(Sieve, SnapshotsFallOnEveryMultipleOfTheirInterval) {
  Scene sc = thesis_bed({"output.interval=0.0001"});  // dt = 5.375e-6 s: 18.6 steps per output
  Simulation sim(sc);
  SieveMonitor mon(sc, 0.01, 0.0016, 0.0001);
  const std::string dir = ::testing::TempDir() + "/snapshot_grid_test";
  std::filesystem::create_directories(dir);
  mon.attach_output(dir + "/run.h5", dir + "/series.csv", 0.0002);
  sim.run_until(0.004, 0.0001, &mon);
  mon.close();
  io::File f = io::open_file(dir + "/run.h5");
  io::Group g = io::open_group(f.get(), "snapshots", dir + "/run.h5");
  const auto names = io::link_names(g.get(), dir + "/run.h5");
  EXPECT_EQ(names.size(), 21u) << "t = 0, 0.0002, ..., 0.004 s";
  std::filesystem::remove_all(dir);
}

TEST(Sieve, SummaryHasOverlapStatisticsPerContactKindWithUnits) {
  // A short shake of the thesis bed: summary.json carries, per kind, the largest overlap and its
  // 99th percentile as fractions of the sphere diameter and the time above 1 % of it, in seconds.
  // 0.02 s: the shaking mesh's smaller bumps meet the poured bed after a few ms.
  const std::string dir = ::testing::TempDir() + "/summary_overlap_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Scene sc = load_scene(kScene, {"run.duration=0.02", "output.interval=0.001", "output.checkpoint_interval=0",
                                 "output.snapshot_interval=0"});
  RunOptions opt;
  opt.output_dir = dir;
  opt.shake_only = true;
  opt.plot = false;
  run_scene(sc, opt);
  std::ifstream in(dir + "/summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string json = ss.str();
  auto number = [&](const std::string& key) {
    const std::size_t at = json.find("\"" + key + "\": ");
    if (at == std::string::npos) {
      ADD_FAILURE() << key << " not in\n" << json;
      return std::nan("");
    }
    return std::stod(json.substr(at + key.size() + 4));
  };
  for (const std::string kind : {"sphere_sphere", "sphere_bump", "sphere_wall"}) {
    const double mx = number("overlap_max_" + kind), p99 = number("overlap_p99_" + kind),
                 above = number("overlap_time_above_1pct_" + kind);
    EXPECT_GE(mx, 0.0) << kind;
    EXPECT_LE(p99, mx) << kind;  // the bin edge is capped at the maximum
    EXPECT_GE(above, 0.0) << kind;
    EXPECT_LE(above, 0.02 * (1 + 1e-9)) << kind;
  }
  // The bed rests on the bumps and on itself: both kinds have contacts; there is no plane wall.
  EXPECT_GT(number("overlap_max_sphere_bump"), 0.0);
  EXPECT_GT(number("overlap_max_sphere_sphere"), 0.0);
  EXPECT_EQ(number("overlap_max_sphere_wall"), 0.0);
  EXPECT_NE(json.find("overlap_max_*, overlap_p99_* fractions of the sphere diameter"), std::string::npos) << json;
  EXPECT_NE(json.find("overlap_time_above_1pct_* s"), std::string::npos) << json;
  std::filesystem::remove_all(dir);
}

TEST(Sieve, RestartFromACheckpointContinuesBitForBit) {
  const std::vector<std::string> sets = {"run.duration=0.004", "output.interval=0.001", "output.zones=5"};
  Scene sc = thesis_bed(sets);
  Simulation a(sc);
  SieveMonitor ma(sc, 0.01, 0.0016, 0.001);
  a.run_until(0.004, 0.001, &ma);

  Simulation b(sc);
  SieveMonitor mb(sc, 0.01, 0.0016, 0.001);
  b.run_until(0.002, 0.001, &mb);
  const std::string path = ::testing::TempDir() + "/restart_test_checkpoint.h5";
  io::write_checkpoint(path, make_checkpoint(b, mb));

  const io::Checkpoint c = io::read_checkpoint(path);
  const Scene sc2 = scene_from_checkpoint(c, path);
  Simulation r(sc2);
  SieveMonitor mr(sc2, 0.01, 0.0016, 0.001);
  restore_checkpoint(c, path, r, mr);
  r.run_until(0.004, 0.001, &mr);
  std::remove(path.c_str());

  ASSERT_EQ(r.state().size(), a.state().size());
  EXPECT_EQ(r.time(), a.time());
  for (std::size_t k = 0; k < a.state().data().size(); ++k)
    ASSERT_EQ(r.state().data()[k], a.state().data()[k]) << "component " << k;
  ASSERT_EQ(mr.rows().size(), ma.rows().size());
  for (std::size_t k = 0; k < ma.rows().size(); ++k) EXPECT_EQ(mr.rows()[k].kinetic_energy, ma.rows()[k].kinetic_energy);
  const auto pa = ma.profiles().long_term().granular_temperature, pr = mr.profiles().long_term().granular_temperature;
  for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_EQ(pr[k], pa[k]);
}

// Issue 12 item 5: a restarted run.h5 lacked the profiles and snapshots from before the checkpoint
// (compare refused it). The restart copies them from the run file beside the checkpoint: the
// continued run file holds what the uninterrupted one holds, bit for bit.
TEST(Sieve, RestartContinuesTheRunFileBitForBit) {
  const std::vector<std::string> sets = {"run.duration=0.004", "output.interval=0.001", "output.zones=5"};
  const Scene sc = thesis_bed(sets);
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "restart_run_file_test";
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
TEST(Sieve, RestartRefusesSettingsThatShapeTheCheckpointedState) {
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
