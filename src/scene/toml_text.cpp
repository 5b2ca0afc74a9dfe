#include "scene/toml_text.hpp"

#include <sstream>

#include "scene/scene.hpp"
#include "core/errors.hpp"

namespace sievedem {

toml::value parse_toml_text(const std::string& text, const std::string& file) {
  check_toml_text(text, file, "(file)");
  check_toml_limits(text, file, "(file)");
  try {
    std::istringstream in(text);
    return toml::parse(in, file);
  } catch (const toml::exception& e) {
    throw SceneError(file, static_cast<int>(e.location().line()), "(file)", std::string("TOML syntax error: ") + e.what(),
                     "TOML 1.0");
  }
}

}  // namespace sievedem
