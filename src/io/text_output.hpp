// Small text outputs of a run: the final state as CSV (one row per particle; ids, diameters,
// positions, velocities and angular velocities) (summary.json: io/summary_json.hpp). Each is
// written to a temporary file and renamed, so a reader never sees half a file.
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.hpp"  // write_file_atomically, which these use
#include "core/state.hpp"

namespace sievedem {

// The header of final.csv and packing.csv: one row, the unit in each name (SI), no comment lines.
inline constexpr const char* kFinalCsvHeader =
    "id [1],diameter [m],x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],wz [rad/s]";
// Before the units went into the names (a `# units` line followed it); packing readers accept it.
inline constexpr const char* kFinalCsvHeaderUnitless = "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz";

void write_final_csv(const std::string& path, const Particles& p, const State& s);

// The whole content of the file at path, byte for byte; empty when it cannot be opened (absent).
std::string read_file_text(const std::string& path);

}  // namespace sievedem
