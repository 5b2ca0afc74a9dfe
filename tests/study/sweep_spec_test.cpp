// study/sweep_spec: sweep-file parsing and expansion; every refusal a SceneError naming the file, the
// line where known, the key and what is allowed.
#include "study/sweep_spec.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "core/errors.hpp"

namespace sievedem::sweep {
namespace {

TEST(SweepSpec, CartesianProductRowMajorWithRangesAndNames) {
  const Spec s = parse_spec(R"(
scene = "base.toml"
set = { "run.duration" = 0.5 }
[[axis]]
key = "material.0.friction"
name = "mu"
values = [0.03, 0.8]
[[axis]]
key = "sieve.motion.vn2"
range = { from = 0, to = 3, step = 1 }
[[axis]]
key = "sieve.motion.alpha"
range = { from = 0.25, to = 1.0, count = 4 }
[[axis]]
key = "neighbor.rule"
values = ["safe", "thesis"]
)", "/x/s.toml", "/x");
  EXPECT_EQ(s.scene, "/x/base.toml");
  EXPECT_EQ(s.name, "s");
  ASSERT_EQ(s.axes.size(), 4u);
  EXPECT_EQ(s.axes[1].name, "vn2");
  ASSERT_EQ(s.axes[1].values.size(), 4u);
  EXPECT_EQ(s.axes[1].values[3].toml, "3");  // integer range stays integer
  ASSERT_EQ(s.axes[2].values.size(), 4u);
  EXPECT_EQ(s.axes[2].values[1].toml, "0.5");
  EXPECT_EQ(s.axes[2].values[3].toml, "1.0");
  EXPECT_EQ(s.axes[3].values[1].toml, "\"thesis\"");
  EXPECT_EQ(s.axes[3].values[1].label, "thesis");

  const auto cases = expand(s);
  ASSERT_EQ(cases.size(), 2u * 4 * 4 * 2);
  EXPECT_EQ(cases[0].name, "mu-0.03_vn2-0_alpha-0.25_rule-safe");
  EXPECT_EQ(cases[1].name, "mu-0.03_vn2-0_alpha-0.25_rule-thesis");  // last axis fastest
  EXPECT_EQ(cases.back().name, "mu-0.8_vn2-3_alpha-1.0_rule-thesis");
  ASSERT_EQ(cases[1].sets.size(), 5u);
  EXPECT_EQ(cases[1].sets[0], "run.duration=0.5");
  EXPECT_EQ(cases[1].sets[1], "material.0.friction=0.03");
  EXPECT_EQ(cases[1].sets[4], "neighbor.rule=\"thesis\"");
  EXPECT_EQ(cases[1].packing, -1);
}

TEST(SweepSpec, ZipAxesVaryTogetherAndPoursAreShared) {
  const Spec s = parse_spec(R"(
scene = "/abs/base.toml"
[[axis]]
key = "material.0.friction"
name = "mu"
values = [0.03, 0.8]
[[axis]]
key = "integrator.steps_per_collision"
name = "n"
values = [10, 20, 40]
zip = "dt"
[[axis]]
key = "output.interval"
values = [0.01, 0.02, 0.04]
zip = "dt"
[pour]
by = ["mu"]
set = { "pour.seed" = 7 }
)", "s.toml", "/elsewhere");
  EXPECT_EQ(s.scene, "/abs/base.toml");
  std::vector<PourJob> pours;
  const auto cases = expand(s, &pours);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[2].name, "mu-0.03_n-40_interval-0.04");
  ASSERT_EQ(pours.size(), 2u);
  EXPECT_EQ(pours[0].name, "mu-0.03");
  EXPECT_EQ(pours[1].name, "mu-0.8");
  EXPECT_EQ(pours[1].sets.back(), "pour.seed=7");
  EXPECT_EQ(pours[1].sets.front(), "material.0.friction=0.8");
  EXPECT_EQ(cases[0].packing, 0);
  EXPECT_EQ(cases[5].packing, 1);
  EXPECT_EQ(cases[5].packing_name, "mu-0.8");
}

// replicas = N: a last (fastest) axis over pour.seed, one pour per replica and per `by` value, so that
// every replica of a cell is an independent packing and a cell's replicas sit side by side.
TEST(SweepSpec, ReplicasArePouredApartAndVaryFastest) {
  const Spec s = parse_spec(R"(
scene = "/abs/base.toml"
replicas = 3
replica_seed = 10
[[axis]]
key = "material.0.friction"
name = "mu"
values = [0.03, 0.8]
[[axis]]
key = "sieve.motion.vn2"
values = [1, 3]
[pour]
by = ["mu"]
)", "s.toml", "/");
  ASSERT_EQ(s.axes.size(), 3u);
  EXPECT_TRUE(s.axes.back().replica);
  EXPECT_EQ(s.axes.back().key, "pour.seed");
  std::vector<PourJob> pours;
  const auto cases = expand(s, &pours);
  ASSERT_EQ(cases.size(), 2u * 2 * 3);
  EXPECT_EQ(cases[0].name, "mu-0.03_vn2-1_seed-10");
  EXPECT_EQ(cases[2].name, "mu-0.03_vn2-1_seed-12");
  EXPECT_EQ(cases[3].name, "mu-0.03_vn2-3_seed-10");
  for (std::size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(cases[i].replica, static_cast<int>(i % 3));
  // One pour per (mu, seed): 6, the vn2 cases of one replica sharing it.
  ASSERT_EQ(pours.size(), 6u);
  EXPECT_EQ(pours[1].name, "mu-0.03_seed-11");
  EXPECT_EQ(pours[1].sets.back(), "pour.seed=11");
  EXPECT_EQ(cases[1].packing_name, "mu-0.03_seed-11");
  EXPECT_EQ(cases[4].packing_name, "mu-0.03_seed-11");
  EXPECT_NE(cases[0].packing, cases[1].packing);

  // Without [pour], replicas still pour (a base scene's run.packing would make them one packing).
  const Spec plain = parse_spec("scene = \"b.toml\"\nreplicas = 2\n", "s.toml", "/");
  EXPECT_TRUE(plain.has_pour);
  const auto two = expand(plain, &pours);
  ASSERT_EQ(two.size(), 2u);
  ASSERT_EQ(pours.size(), 2u);
  EXPECT_EQ(pours[0].sets.back(), "pour.seed=1");
  EXPECT_EQ(two[1].sets.back(), "pour.seed=2");
}

TEST(SweepSpec, ReplicasRefuseAConflictingSeed) {
  auto refusal = [](const std::string& t) -> std::string {
    try {
      (void)parse_spec("scene = \"b.toml\"\n" + t, "s.toml", "/");
    } catch (const SceneError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(refusal("replicas = 0\n").find("1 <= replicas <= 1000"), std::string::npos);
  EXPECT_NE(refusal("replicas = 1001\n").find("replicas"), std::string::npos);
  EXPECT_NE(refusal("replicas = 2.5\n").find("not an integer"), std::string::npos);
  EXPECT_NE(refusal("replica_seed = 3\n").find("without replicas"), std::string::npos);
  EXPECT_NE(refusal("replicas = 2\nreplica_seed = -1\n").find("replica_seed"), std::string::npos);
  EXPECT_NE(refusal("replicas = 2\nset = { \"pour.seed\" = 4 }\n").find("pour.seed"), std::string::npos);
  EXPECT_NE(refusal("replicas = 2\n[[axis]]\nkey = \"pour.seed\"\nvalues = [1, 2]\n").find("pour.seed"),
            std::string::npos);
  EXPECT_NE(refusal("replicas = 2\n[pour]\nset = { \"pour.seed\" = 4 }\n").find("pour.seed"), std::string::npos);
  EXPECT_EQ(refusal("replicas = 2\n"), "accepted");
}

TEST(SweepSpec, RefusesMistakes) {
  auto parse = [](const std::string& t) { return parse_spec("scene = \"b.toml\"\n" + t, "s.toml", "/"); };
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\n"), SceneError);                          // no values
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalues = [1]\nrange = {from=0, to=1, step=1}\n"), SceneError);
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalue = [1]\n"), SceneError);           // unknown key
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalues = [1, 2]\nzip = \"z\"\n[[axis]]\nkey = \"b\"\nvalues = [1]\nzip = \"z\"\n"),
               SceneError);                                                           // zip lengths
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nrange = {from=0, to=1, step=-1}\n"), SceneError);
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalues = [1]\n[pour]\nby = [\"nope\"]\n"), SceneError);
  EXPECT_THROW(parse_spec("name = \"x\"\n", "s.toml", "/"), SceneError);              // no scene
  EXPECT_THROW(parse("axes = 1\n"), SceneError);
}

// Ranges and products are bounded and non-finite ends and steps refused, each naming the file, the
// line, the key and the allowed range: an unbounded range would expand for minutes and gigabytes, a
// nan step to no case at all.
TEST(SweepSpec, RangesAndProductsAreBoundedAndMustBeFinite) {
  auto refusal = [](const std::string& axes) -> std::string {
    try {
      (void)parse_spec("scene = \"b.toml\"\n" + axes, "s.toml", "/");
    } catch (const SceneError& e) {
      EXPECT_EQ(e.file(), "s.toml");
      return e.what();
    }
    ADD_FAILURE() << "accepted: " << axes;
    return "";
  };
  std::string m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, count = 1000000000}\n");
  EXPECT_NE(m.find("s.toml:4: axis[0].range.count: 1000000000; allowed: an integer, 1 <= count <= 100000"), std::string::npos) << m;
  m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, step = 1e-9}\n");
  EXPECT_NE(m.find("values from 0.0 to 1.0 in steps of 1e-09; allowed: 1 <= values <= 100000"),
            std::string::npos) << m;
  m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, count = 100000}\n"
              "[[axis]]\nkey = \"b\"\nrange = {from = 0.0, to = 1.0, count = 100000}\n");
  EXPECT_NE(m.find("s.toml: axis: 10000000000 cases = axis[0] a (100000) x axis[1] b (100000); allowed: at most 100000 cases"),
            std::string::npos) << m;
  for (const char* r : {"from = 0.0, to = 1.0, step = nan", "from = 0.0, to = 1.0, step = inf", "from = nan, to = 1.0, count = 3",
                        "from = 0.0, to = -inf, count = 3"}) {
    m = refusal(std::string("[[axis]]\nkey = \"a\"\nrange = {") + r + "}\n");
    EXPECT_NE(m.find("; allowed: a finite number"), std::string::npos) << r << ": " << m;
  }
  m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, step = 0.0}\n");
  EXPECT_NE(m.find("axis[0].range.step: 0.0; allowed:"), std::string::npos) << m;
  // A zip group counts once; exactly the maximum is allowed.
  const Spec ok = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"a\"\nrange = {from = 0, to = 99999, step = 1}\nzip = \"z\"\n"
                             "[[axis]]\nkey = \"b\"\nrange = {from = 0.0, to = 1.0, count = 100000}\nzip = \"z\"\n",
                             "s", "/");
  EXPECT_EQ(ok.axes[0].values.size(), 100000u);
  EXPECT_EQ(ok.axes[1].values.size(), 100000u);
}

TEST(SweepSpec, NumbersRoundTripAsTomlFloats) {
  EXPECT_EQ(format_number(3.0), "3.0");
  EXPECT_EQ(format_number(0.0108), "0.0108");
  EXPECT_EQ(format_number(1.77e-6), "1.77e-06");
  // 0.1 + 2·0.1 would print 0.30000000000000004 without the 12-digit rounding of ranges.
  const Spec s = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"a\"\nrange = {from = 0.1, to = 0.3, step = 0.1}\n", "s", "/");
  ASSERT_EQ(s.axes[0].values.size(), 3u);
  EXPECT_EQ(s.axes[0].values[2].toml, "0.3");
}

// Sweep files reach toml11 only through the scene reader's text checks: deep nesting overflows its
// stack, invalid UTF-8 makes it read past its buffer. Both are refused as the scene refuses them, a
// SceneError (exit 2) naming the file and the line.
std::string refusal(const std::string& text) {
  try {
    parse_spec(text, "s.toml", "/nonexistent");
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "s.toml");
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 60);
  return "";
}

TEST(SweepParse, DeepNestingAndInvalidUtf8AreRefusedBeforeTomlParses) {
  const std::string deep = refusal("scene = \"a.toml\"\nx = " + std::string(100000, '[') + "\n");
  EXPECT_NE(deep.find("s.toml:2: (file): arrays and inline tables nested more than 32 deep"), std::string::npos) << deep;
  const std::string utf = refusal("scene = \"a.toml\"\n'\xa1'");
  EXPECT_NE(utf.find("s.toml:2: (file): byte 0xa1 at column 2 is not UTF-8"), std::string::npos) << utf;
  const std::string key = refusal("a" + std::string(1 << 20, 'a') + " = 1\n");
  EXPECT_NE(key.find("a key longer than 256 characters"), std::string::npos) << key.substr(0, 200);
}

TEST(SweepParse, ASyntaxErrorNamesItsLine) {
  const std::string m = refusal("scene = \"a.toml\"\n[[axis]]\nkey = \n");
  EXPECT_NE(m.find("s.toml:3: (file): TOML syntax error"), std::string::npos) << m;
  EXPECT_NE(m.find("; allowed: TOML 1.0"), std::string::npos) << m;
}

TEST(SweepParse, AFifoOrAFolderAsTheSweepFileIsRefusedWithoutBlocking) {
  // A FIFO as the sweep file would block the reader for ever.
  const std::string dir = ::testing::TempDir() + "sievedem-sweep-fifo";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string fifo = dir + "/sweep.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, dir}) {
    try {
      load_spec(path);
      ADD_FAILURE() << "accepted " << path;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sievedem::sweep
