// The scenes and the refusal helper the scene tests share.
#pragma once
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace sievedem::scene_test {

// Two equal acrylic spheres 0.2 mm apart, approaching head on; no gravity, no walls.
inline const char* const kTwoSpheres = R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
friction = 0.0

[[particle]]
diameter = 0.01
position = [-0.00499, 0.0, 0.0]
velocity = [0.5, 0.0, 0.0]

[[particle]]
diameter = 0.01
position = [0.00499, 0.0, 0.0]

[integrator]
steps_per_collision = 50

[run]
duration = 1e-4
)";

// Two spheres overlapping by 2% of a diameter (the start checks' case).
inline const char* const kTwo = R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9

[[particle]]
diameter = 0.01
position = [0.0, 0.0, 0.0]

[[particle]]
diameter = 0.01
position = [0.0098, 0.0, 0.0]

[run]
duration = 0.001
)";

// The SceneError parse_scene throws for text (a test failure when it throws another or none).
inline SceneError refusal(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_scene(text, "test.toml", sets);
  } catch (const SceneError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a SceneError: " << e.what();
    return SceneError("", 0, "", "", "");
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return SceneError("", 0, "", "", "");
}

}  // namespace sievedem::scene_test
