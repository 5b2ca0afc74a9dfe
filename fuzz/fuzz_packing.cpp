// libFuzzer target: parse_packing (the `shake --from` CSV reader) on arbitrary bytes. Every input must
// be read or refused with a SceneError (the command's exit 2); any other exception, a crash, a hang or
// a sanitizer report is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <typeinfo>

#include "procedure/packing.hpp"

namespace {

const sievedem::Scene& scene() {
  static const sievedem::Scene s = sievedem::parse_scene(
      "[[material]]\nname = \"a\"\ndensity = 1200.0\nstiffness = 1.55e5\nrestitution = 0.9\n"
      "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n[run]\nduration = 0.01\nprocedure = \"shake\"\n"
      "packing = \"fuzz.csv\"\n",
      "fuzz.toml");
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const sievedem::Packing p = sievedem::parse_packing(in, "fuzz.csv", scene(), 0);
    if (p.particles.size() == 0 || p.state.size() != p.particles.size()) {
      std::fprintf(stderr, "parse_packing returned %zu particles and %zu states\n", p.particles.size(), p.state.size());
      std::abort();
    }
  } catch (const sievedem::SceneError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parse_packing threw a %s, not a SceneError: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
