// Small text outputs of a run: the final state as CSV (summary.json: io/summary_json.hpp). Each is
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

// The whole content of the file at path, byte for byte; empty when it cannot be opened (absent).
std::string read_file_text(const std::string& path);

}  // namespace sievedem
