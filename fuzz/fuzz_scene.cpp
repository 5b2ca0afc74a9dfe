// libFuzzer target: parse_scene on arbitrary text. Every input must parse or be refused with a
// SceneError (the command's exit 2); any other exception (exit 1 for bad input), a crash, a hang or a
// sanitizer report is a finding. Leading lines "#set key.path=value" become --set overrides.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <typeinfo>
#include <vector>

#include "scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  while (text.rfind("#set ", 0) == 0) {
    const std::size_t nl = text.find('\n');
    sets.push_back(text.substr(5, nl == std::string::npos ? std::string::npos : nl - 5));
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  }
  try {
    sievedem::parse_scene(text, "fuzz.toml", sets);
  } catch (const sievedem::SceneError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parse_scene threw a %s, not a SceneError: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
