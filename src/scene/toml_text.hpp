// TOML text to a toml::value for every reader of input files (scenes, sweep files), through the
// same checks: the text limits and UTF-8 check of scene/scene.hpp first (toml11 reads past its buffer
// on invalid UTF-8 and overflows its stack on deep nesting), then the parser, whose refusal becomes a
// SceneError naming the file and the line.
#pragma once

#include <toml.hpp>

#include <string>

namespace sievedem {

// Throws SceneError(file, line, "(file)", what, "TOML 1.0") for text that is not TOML or breaks a limit.
toml::value parse_toml_text(const std::string& text, const std::string& file);

}  // namespace sievedem
