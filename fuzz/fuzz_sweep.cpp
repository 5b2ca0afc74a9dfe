// libFuzzer target: parse_spec (the sweep-file parser) on arbitrary text, then expand on what it
// accepts when the case count is small. Every input must be read or refused with a SceneError (the
// command's exit 2); any other exception, a crash, a hang or a sanitizer report is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <typeinfo>

#include "core/errors.hpp"
#include "study/sweep_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sievedem::sweep::Spec spec = sievedem::sweep::parse_spec(text, "fuzz-sweep.toml", "/nonexistent");
    double cases = 1;
    for (const auto& ax : spec.axes) cases *= static_cast<double>(ax.values.size());
    if (cases <= 4096) sievedem::sweep::expand(spec);
  } catch (const sievedem::SceneError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parse_spec threw a %s, not a SceneError: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
