#include "procedure/packing.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "io/text_output.hpp"

namespace sievedem {

namespace {

const char* const kColumns[11] = {"id", "diameter", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
// final.csv's header (io/text_output.hpp); the older one without units is read as the same columns.
const char* const kHeader = kFinalCsvHeader;

// The ranges of a scene's [[particle]] keys (scene/read_particles.cpp): id, diameter, position, velocity, angular
// velocity.
constexpr int64_t kMaxId = (int64_t(1) << 31) - 1;
struct ColumnRange {
  double lo, hi;
  bool lo_open;
  const char* allowed;
};
const ColumnRange kRanges[11] = {
    {0, 0, false, ""},
    {1e-9, 100, true, "1e-09 < value <= 100 (m)"},
    {-1e6, 1e6, false, "-1e+06 <= value <= 1e+06 (m)"},
    {-1e6, 1e6, false, "-1e+06 <= value <= 1e+06 (m)"},
    {-1e6, 1e6, false, "-1e+06 <= value <= 1e+06 (m)"},
    {-1e4, 1e4, false, "-10000 <= value <= 10000 (m/s)"},
    {-1e4, 1e4, false, "-10000 <= value <= 10000 (m/s)"},
    {-1e4, 1e4, false, "-10000 <= value <= 10000 (m/s)"},
    {-1e7, 1e7, false, "-1e+07 <= value <= 1e+07 (rad/s)"},
    {-1e7, 1e7, false, "-1e+07 <= value <= 1e+07 (rad/s)"},
    {-1e7, 1e7, false, "-1e+07 <= value <= 1e+07 (rad/s)"},
};

// A line as a message shows it: at most 60 characters, bytes outside printable ASCII as \xNN.
std::string printable(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < 60; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7F && c != '"' && c != '\\') out += char(c);
    else if (c == '"' || c == '\\') out += std::string("\\") + char(c);
    else out += fmt::format("\\x{:02x}", c);
  }
  if (s.size() > 60) out += fmt::format("... ({} bytes)", s.size());
  return "\"" + out + "\"";
}

}  // namespace

Packing parse_packing(std::istream& in, const std::string& path, const Scene& scene, int material) {
  Packing pk;
  std::string line;
  int lineno = 0;
  std::vector<std::array<double, 11>> rows;
  std::vector<int64_t> ids;
  std::unordered_set<int64_t> seen;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != kHeader && line != kFinalCsvHeaderUnitless)
        throw SceneError(path, lineno, "(header)", printable(line),
                         std::string(kHeader) + " (or, written before units were in the names, " +
                             kFinalCsvHeaderUnitless + ")");
      header = true;
      continue;
    }
    std::array<double, 11> r{};
    int c = 0;
    std::size_t begin = 0;
    for (;; ++c) {
      const std::size_t comma = line.find(',', begin);
      const std::string cell = line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
      if (c >= 11) {
        int n = c + 1;
        for (std::size_t p = comma; p != std::string::npos; p = line.find(',', p + 1)) ++n;
        throw SceneError(path, lineno, "(row)", std::to_string(n) + " columns", std::string("11 columns: ") + kHeader);
      }
      const char* first = cell.data();
      const char* last = cell.data() + cell.size();
      if (c == 0) {
        // An integer, whole: "1.5" and "1e30" are not ids.
        int64_t id = 0;
        const auto res = std::from_chars(first, last, id);
        const std::string allowed = fmt::format("an integer 0 <= id <= {}, unique", kMaxId);
        if (res.ec == std::errc::result_out_of_range || (res.ec == std::errc() && res.ptr == last && (id < 0 || id > kMaxId)))
          throw SceneError(path, lineno, "id", printable(cell) + " is out of range", allowed);
        if (res.ec != std::errc() || res.ptr != last || cell.empty())
          throw SceneError(path, lineno, "id", printable(cell) + " is not an integer", allowed);
        if (!seen.insert(id).second) throw SceneError(path, lineno, "id", std::to_string(id) + " used twice", allowed);
        r[0] = static_cast<double>(id);
        ids.push_back(id);
      } else {
        // A number, whole: "0.01abc" is not one; strtod reads what from_chars for double (GCC 11+) would.
        const ColumnRange& range = kRanges[c];
        char* end = nullptr;
        errno = 0;
        const double x = cell.empty() || std::isspace(static_cast<unsigned char>(cell[0])) ? 0.0 : std::strtod(first, &end);
        if (cell.empty() || end != last)
          throw SceneError(path, lineno, kColumns[c], printable(cell) + " is not a number", range.allowed);
        if (!std::isfinite(x) || (errno == ERANGE && (std::isinf(x) || x == 0.0)))
          throw SceneError(path, lineno, kColumns[c], printable(cell) + " is not a finite number in the range of a double",
                           range.allowed);
        if ((range.lo_open ? !(x > range.lo) : !(x >= range.lo)) || !(x <= range.hi))
          throw SceneError(path, lineno, kColumns[c], printable(cell) + " is out of range", range.allowed);
        r[c] = x;
      }
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    if (c + 1 != 11)
      throw SceneError(path, lineno, "(row)", std::to_string(c + 1) + " columns", std::string("11 columns: ") + kHeader);
    rows.push_back(r);
  }
  if (in.bad()) throw SceneError(path, lineno, "(packing)", "cannot be read", "a packing CSV written by `sievedem pour`");
  if (!header || rows.empty()) throw SceneError(path, lineno, "(packing)", "no particles", "a header and at least one row");
  pk.state = State(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    pk.particles.add(ids[i], material, r[1], scene.model.materials[material].density);
    for (int k = 0; k < 3; ++k) {
      pk.state.pos()(k, i) = r[2 + k];
      pk.state.vel()(k, i) = r[5 + k];
      pk.state.omega()(k, i) = r[8 + k];
    }
  }
  return pk;
}

Packing read_packing(const std::string& path, const Scene& scene, int material) {
  const std::string allowed = "a packing CSV written by `sievedem pour`";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw SceneError(path, 0, "(packing)", fmt::format("cannot be opened ({})", std::strerror(errno)), allowed);
  if (!S_ISREG(st.st_mode))
    throw SceneError(path, 0, "(packing)", S_ISDIR(st.st_mode) ? "is a directory, not a regular file"
                                                                : "is not a regular file (a FIFO, socket or device)",
                     allowed);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 0, "(packing)", "cannot be opened", allowed);
  return parse_packing(in, path, scene, material);
}

void write_packing(const std::string& path, const Particles& p, const State& s) { write_final_csv(path, p, s); }

void install_packing(Scene& scene, const Packing& packing) {
  install_particles(scene, packing.particles, packing.state);
}

void assign_pour_materials(Packing& pk, const Scene& sc, const std::string& path) {
  if (!sc.pour || sc.pour->size.law != SizeLaw::discrete) return;
  const SizeDistribution& s = sc.pour->size;
  if (std::all_of(s.materials.begin(), s.materials.end(), [&](int m) { return m == s.materials[0]; }) &&
      s.materials[0] == sc.pour->material)
    return;  // one material, the one read_packing gave
  Particles out;
  const Particles& p = pk.particles;
  for (std::size_t i = 0; i < p.id.size(); ++i) {
    const double d = 2 * p.radius[i];
    const auto k = std::find(s.diameters.begin(), s.diameters.end(), d) - s.diameters.begin();
    if (k == static_cast<long>(s.diameters.size()))
      throw SceneError(path, 0, "pour.materials",
                       fmt::format("sphere id {} has diameter {} m, none of pour.diameters", p.id[i], d),
                       "a packing poured from this scene (each sphere of one of pour.diameters, whose class names its material)");
    const int m = s.materials[k];
    out.add(p.id[i], m, d, sc.model.materials[m].density);
  }
  pk.particles = out;
}

}  // namespace sievedem
