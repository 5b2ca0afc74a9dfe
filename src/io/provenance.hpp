// Where a run's outputs came from (issue 17 item 8): the program (version, git commit, build type,
// compiler, target instruction set, fixed when it was built), the command line, the UTC start and the host, and the scene
// twice: the text of the scene file exactly as given and the scene as resolved (--set overrides
// applied, file paths absolute). run.h5 holds it in /provenance (RunFile::write_provenance),
// summary.json under "provenance" (provenance_json). Values that differ between an uninterrupted and
// a restarted run (date, command line, host) live only there, so that the rest compares bit for bit.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sievedem::io {

struct Provenance {
  std::string version;       // the project's version (CMake project(VERSION))
  std::string commit;        // `git describe --always --dirty` when built; "unknown" without git
  std::string build_type;    // CMAKE_BUILD_TYPE ("" when none was set)
  std::string compiler;      // id and version
  std::string target;        // the instruction set compiled for: GCC's -march, e.g. "x86-64" (SIEVEDEM_NATIVE: the processor's)
  std::string command_line;  // argv joined by spaces, each argument shell-quoted where it needs it
  std::string started_utc;   // ISO 8601, e.g. 2026-12-17T13:47:31Z
  std::string host;          // gethostname()
  std::string scene_file;    // the scene (or checkpoint) file as named on the command line, absolute
  std::string scene_as_given;  // its text, byte for byte
  std::string scene_resolved;  // the scene as run: overrides applied, paths absolute
};

// The program's part (version, commit, build type, compiler, target), fixed at build time.
Provenance build_provenance();
// build_provenance() with the command line of argv, the UTC time now and this host.
Provenance process_provenance(const std::vector<std::string>& argv);
// argv as one line a shell reads back to the same words.
std::string shell_join(const std::vector<std::string>& argv);
// The UTC time now, ISO 8601 to the second.
std::string utc_now_iso8601();

// Everything but the two scene texts (run.h5 holds those), as summary.json's "provenance" object.
nlohmann::ordered_json provenance_json(const Provenance& p);

}  // namespace sievedem::io
