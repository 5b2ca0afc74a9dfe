// Scene files (TOML): what exists and how to run it. Every key is checked for type, unit range
// and consistency when the scene is read; unknown keys are refused with the nearest valid name.
// The reader in parts: spec.hpp (the parameters), table.hpp (the table validator), read_*.hpp (one
// reader per table), toml_limits.hpp, start_checks.hpp, build.hpp (laws, particles, dt).
#pragma once
#include <string>
#include <vector>

#include "scene/build.hpp"
#include "scene/spec.hpp"
#include "scene/start_checks.hpp"
#include "scene/toml_limits.hpp"

namespace sievedem {

// Reads and validates a scene; `sets` are "key.path=value" overrides (value in TOML syntax).
Scene load_scene(const std::string& path, const std::vector<std::string>& sets = {});
Scene parse_scene(const std::string& text, const std::string& name,
                  const std::vector<std::string>& sets = {});

// A human-readable account of what the scene builds (for `sievedem info`).
std::string describe(const Scene& scene);
// The realised size classes of a pour's drawn diameters, one line each (describe.cpp).
std::string size_classes_text(const PourSettings& pour, const Model& model);
// The word for the scene's shaking phase, as `info`, the progress and summary.json use it: "shake"
// on a sieve, "vibrate" on a moving plane floor, "run" otherwise (describe.cpp).
std::string shaking_phase(const Scene& scene);

// The nearest of `valid` to `key` by edit distance, or "" when none is close.
std::string nearest_name(const std::string& key, const std::vector<std::string>& valid);

}  // namespace sievedem
