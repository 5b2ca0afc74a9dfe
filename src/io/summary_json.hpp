// summary.json: one flat JSON object of a run's counts, times and statistics, in the order given,
// written through nlohmann_json (every string escaped as JSON requires) and atomically (a reader
// sees the old file or the new one).
#pragma once
#include <nlohmann/json.hpp>

#include <string>

namespace sievedem::io {

// A number as summary.json writes it: an integer when the value is one (counts), null when it is
// not finite (JSON has no NaN or ∞), else the shortest decimal that reads back to the same double.
nlohmann::ordered_json summary_number(double v);

void write_summary_json(const std::string& path, const nlohmann::ordered_json& fields);

}  // namespace sievedem::io
