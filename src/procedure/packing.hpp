// Packings: particle sets at rest that a pour writes and a shake starts from. Stored as the
// final-state CSV (io/text_output.hpp's kFinalCsvHeader: "id [1],diameter [m],x [m],..."; SI; the
// older unitless header "id,diameter,x,..." with its `# units` comment is read too).
#pragma once
#include <istream>
#include <string>

#include "scene/scene.hpp"

namespace sievedem {

struct Packing {
  Particles particles;
  State state;
};

// Reads a packing; every particle gets `material` of the scene. Strict: the header exactly as written
// (after '#' comment lines), then rows of exactly its 11 columns, each cell whole: an integer id in
// 0 .. 2^31-1, unique; finite numbers within a [[particle]]'s ranges (diameter 1e-9 < d <= 100 m,
// position within 1e6 m, velocity 1e4 m/s, angular velocity 1e7 rad/s). Errors (SceneError) name the
// file, the line and the column, and show the text as written (non-printable bytes escaped). The file
// must be a regular file.
Packing read_packing(const std::string& path, const Scene& scene, int material);

// A packing holds no materials: where the scene's pour has discrete size classes of several
// materials (pour.materials), each sphere takes its class's material (and that material's density),
// the class found by its diameter, which must be one of pour.diameters exactly (as a pour of the
// scene wrote it); otherwise a SceneError naming the file (path) and pour.materials. Nothing
// changes for any other scene.
void assign_pour_materials(Packing& packing, const Scene& scene, const std::string& path);
// The same from a stream; `path` names it in messages.
Packing parse_packing(std::istream& in, const std::string& path, const Scene& scene, int material);
void write_packing(const std::string& path, const Particles& p, const State& s);

// Puts a packing into a scene as its particles and resolves the time step for them.
void install_packing(Scene& scene, const Packing& packing);

}  // namespace sievedem
