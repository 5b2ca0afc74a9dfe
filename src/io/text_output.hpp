// Small text outputs of a run: the final state as CSV and the cost summary as JSON. Each is
// written to a temporary file and renamed, so a reader never sees half a file.
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.hpp"  // write_file_atomically, which these use
#include "core/state.hpp"

namespace sievedem {

void write_final_csv(const std::string& path, const Particles& p, const State& s);
// A flat JSON object; values are numbers (finite) or strings.
struct JsonValue {
  bool is_string = false;
  double number = 0;
  std::string text;
};
void write_summary_json(const std::string& path, const std::vector<std::pair<std::string, JsonValue>>& fields);
JsonValue json_number(double v);
JsonValue json_string(std::string s);

}  // namespace sievedem
