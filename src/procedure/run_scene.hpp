// `sievedem run`: carries out a scene's procedure (run, pour, shake) and writes its outputs.
#pragma once
#include <functional>
#include <string>

#include "io/scene.hpp"

namespace sievedem {

struct RunOptions {
  std::string output_dir;
  std::function<void()> prepare_output;  // creates the folder; called only once input is valid
  // phase label, fraction done (negative: a new phase starts), detail text
  std::function<void(const std::string&, double, const std::string&)> progress;
};

struct RunReport {
  std::string text;  // printed at the end (tables)
};

RunReport run_scene(const Scene& scene, const RunOptions& options);

}  // namespace sievedem
