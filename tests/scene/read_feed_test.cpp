// [deck] and [feed] (scene/read_feed.hpp): what they build and what they refuse.
#include "scene/read_feed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "deck_scene_util.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

// An 8 × 3 aperture deck at 10 degrees fed with 6 and 12 mm spheres; `deck` and `feed` replace the
// tables' bodies, `extra` is appended.
std::string fed_scene(const std::string& deck = "inclination = 10.0\napertures_along = 8",
                      const std::string& feed = "rate = 0.02\nlength = 0.02\nheights = [0.01, 0.03]\n"
                                                "diameters = [0.006, 0.012]\nmass_fractions = [0.5, 0.5]",
                      const std::string& extra = "") {
  return inclined_deck_scene("motion = { velocity_amplitude = [0.2, 0.3836, 0.0], frequency = [122.1, 122.1, 0.0] }",
                             deck, "[feed]\n" + feed + R"(

[integrator]
kind = "fixed"
steps_per_collision = 25

[run]
duration = 0.2
)" + extra);
}

TEST(ReadDeck, TiltsGravityOpensXAndAddsTheBackPlate) {
  const Scene sc = parse_scene(fed_scene(), "t.toml");
  ASSERT_TRUE(sc.deck && sc.feed && sc.model.gravity);
  const double th = 10.0 * kPi / 180;
  // g = |g| (sin θ, −cos θ, 0), |g| the default 9.81 m/s².
  EXPECT_NEAR((*sc.model.gravity)[0], kDefaultGravity * std::sin(th), 1e-12);
  EXPECT_NEAR((*sc.model.gravity)[1], -kDefaultGravity * std::cos(th), 1e-12);
  EXPECT_EQ((*sc.model.gravity)[2], 0.0);
  EXPECT_FALSE(sc.model.box.periodic[0]);
  EXPECT_TRUE(sc.model.box.periodic[2]);
  ASSERT_TRUE(sc.model.discharge_x);
  EXPECT_DOUBLE_EQ(*sc.model.discharge_x, 0.08);  // L = 8 S
  ASSERT_FALSE(sc.model.walls.empty());
  EXPECT_EQ(sc.model.walls.back().normal, Vec3(1, 0, 0));
  // The back plate moves with the mesh.
  EXPECT_EQ(sc.model.walls.back().motion.velocity_amplitude, sc.model.sieve->motion.velocity_amplitude);
  // Bumps close both ends: 9 columns at x = 0 .. L of 3 rows.
  EXPECT_EQ(sc.model.sieve->centres().size(), 27u);
  // The pool covers rate·duration over the lightest (6 mm) sphere's mass.
  const double m6 = 1200.0 * kPi / 6 * std::pow(0.006, 3);
  EXPECT_GE(static_cast<double>(sc.feed->size.diameters.size()), 0.02 * 0.2 / m6);
}

TEST(ReadFeed, Refusals) {
  using scene_test::refusal;
  const std::string feed = "rate = 0.02\nlength = 0.02\nheights = [0.01, 0.03]\ndiameter = 0.006";
  struct Case {
    std::string text, key;
  };
  const Case cases[] = {
      {fed_scene("inclination = 50.0"), "deck.inclination"},
      {fed_scene("inclination = -1.0"), "deck.inclination"},
      {fed_scene("inclination = 10.0\napertures_along = 0"), "deck.apertures_along"},
      {fed_scene("inclination = 10.0\nlength = 1.0"), "deck.length"},  // unknown key
      {fed_scene("inclination = 10.0", "rate = 0.0\nlength = 0.02\nheights = [0.01, 0.03]\ndiameter = 0.006"), "feed.rate"},
      {fed_scene("inclination = 10.0", "rate = 0.02\nlength = 0.2\nheights = [0.01, 0.03]\ndiameter = 0.006"), "feed.length"},
      {fed_scene("inclination = 10.0", "rate = 0.02\nlength = 0.005\nheights = [0.01, 0.03]\ndiameter = 0.006"), "feed.length"},
      {fed_scene("inclination = 10.0", "rate = 0.02\nlength = 0.02\nheights = [0.0, 0.03]\ndiameter = 0.006"), "feed.heights"},
      {fed_scene("inclination = 10.0", "rate = 0.02\nlength = 0.02\nheights = [0.01, 0.012]\ndiameter = 0.006"), "feed.heights"},
      {fed_scene("inclination = 10.0", "rate = 0.02\nlength = 0.02\ndiameter = 0.006"), "feed.heights"},
      {fed_scene("inclination = 10.0", feed + "\nwindow_start = 0.2"), "feed.window_start"},  // = duration
      {fed_scene("inclination = 10.0", "rate = 0.02\nlength = 0.02\nheights = [0.01, 0.03]"), "feed.diameter"},
      {fed_scene("inclination = 10.0", "rate = 1e3\nlength = 0.02\nheights = [0.01, 0.03]\ndiameter = 0.006"), "feed.rate"},
      // CVODE and checkpoints are refused with a feed.
      {fed_scene("inclination = 10.0", feed, "[output]\ncheckpoint_interval = 0.1\n"), "feed.rate"},
      // Gravity is the deck's: a top-level vector as well is refused.
      {"gravity = [0.0, -9.81, 0.0]\n" + fed_scene("inclination = 10.0", feed), "deck.inclination"},
  };
  for (const Case& c : cases) {
    const SceneError e = refusal(c.text);
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_EQ(e.file(), "test.toml") << e.what();  // scene_test::refusal's name
  }
  std::string cv = fed_scene("inclination = 10.0", feed);
  cv.replace(cv.find("kind = \"fixed\"\nsteps_per_collision = 25"), std::string("kind = \"fixed\"\nsteps_per_collision = 25").size(),
             "kind = \"cvode\"");
  EXPECT_EQ(refusal(cv).key(), "feed.rate");
  // A feed without a deck, a deck without a sieve.
  std::string no_deck = fed_scene("inclination = 10.0", feed);
  no_deck.erase(no_deck.find("[deck]"), no_deck.find("[feed]") - no_deck.find("[deck]"));
  EXPECT_EQ(refusal(no_deck).key(), "feed.rate");
  std::string no_sieve = fed_scene();
  no_sieve.erase(no_sieve.find("[sieve]"), no_sieve.find("[deck]") - no_sieve.find("[sieve]"));
  EXPECT_EQ(refusal(no_sieve).key(), "deck.inclination");
}

}  // namespace
}  // namespace sievedem
