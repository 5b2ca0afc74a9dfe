// What the spec says of its outputs: the estimated bytes and the warning naming the key to change.
#include <gtest/gtest.h>

#include "scene/spec.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;

// Issue 12 item 12: output and snapshot intervals of dt wrote 22 GB for the default scene's 2 s
// unannounced. The estimate, and the warning naming the key to change.
TEST(Spec, LargeOutputsAreEstimatedAndWarnedOf) {
  const std::string thesis = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
  Scene sc = load_scene(thesis, {"run.procedure=\"shake\""});
  Particles p;
  for (int i = 0; i < 611; ++i) p.add(i, 0, 0.01, 1200.0);
  sc.particles = p;
  sc.state = State(611);
  sc.integrator.dt = 5.4e-6;
  EXPECT_LT(estimate_output_bytes(sc, 611), 1e8);  // the scene as shipped: ~3 MB of snapshots
  EXPECT_EQ(output_size_warning(sc, 611), "");
  sc.output.interval = sc.output.snapshot_interval = sc.integrator.dt;
  const double bytes = estimate_output_bytes(sc, 611);
  EXPECT_GT(bytes, 18e9);
  EXPECT_LT(bytes, 26e9);
  const std::string w = output_size_warning(sc, 611);
  EXPECT_NE(w.find("output.snapshot_interval"), std::string::npos) << w;
  EXPECT_NE(w.find(" GB"), std::string::npos) << w;
  sc.output.snapshot_interval = 0.1;
  sc.output.zones = 4000;
  EXPECT_NE(output_size_warning(sc, 611).find("raise output.interval"), std::string::npos) << output_size_warning(sc, 611);
}

TEST(Spec, KeyPlaceNamesWhereTheFirstGivenKeyWas) {
  const Scene sc = parse_scene(kTwoSpheres, "two.toml", {"run.duration=2e-4"});
  EXPECT_EQ(key_place(sc, "absent", "material[0].density"), std::make_pair(std::string("two.toml"), 4));
  EXPECT_EQ(key_place(sc, "run.duration").first, "--set run.duration");
  EXPECT_EQ(key_place(sc, "absent"), std::make_pair(std::string("two.toml"), 0));
}

}  // namespace
}  // namespace sievedem
