// The index of a sweep: one row per case with its axis values and headline numbers, as
// DIR/index.csv and DIR/index.h5.
#pragma once

#include <string>
#include <vector>

#include "study/case_result.hpp"
#include "study/sweep_spec.hpp"

namespace sievedem::sweep {

// DIR/index.csv (a header "name [unit]", one row per case) and DIR/index.h5 (group /cases, one
// dataset per column; axis datasets carry their scene key, numeric ones their unit), each written
// whole beside the old one and renamed over it.
void write_index(const std::string& out, const Spec& spec, const std::vector<Case>& cases,
                 const std::vector<CaseResult>& results);

}  // namespace sievedem::sweep
