#include "io/summary_json.hpp"

#include <cmath>
#include <cstdint>

#include "io/text_output.hpp"

namespace sievedem::io {

nlohmann::ordered_json summary_number(double v) {
  if (!std::isfinite(v)) return nullptr;
  // Below 2^53 an integral double is an exact integer.
  if (v == std::trunc(v) && std::abs(v) < 9007199254740992.0) return static_cast<int64_t>(v);
  return v;
}

void write_summary_json(const std::string& path, const nlohmann::ordered_json& fields) {
  write_file_atomically(path, fields.dump(2) + "\n");
}

}  // namespace sievedem::io
