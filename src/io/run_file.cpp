#include "io/run_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

#include "core/atomic_file.hpp"

namespace sievedem::io {

namespace {

constexpr const char* kFormat = "sievedem-run";
constexpr int64_t kFormatVersion = 1;
constexpr hsize_t kVector3 = 3;
constexpr auto kXdmfInterval = std::chrono::seconds(5);
constexpr int kSnapshotDigits = 6;  // /snapshots/000000 ...: names sort in time order up to 10^6 snapshots

constexpr const char* kUnitLength = "m";
constexpr const char* kUnitTime = "s";
constexpr const char* kUnitVelocity = "m/s";
constexpr const char* kUnitAngularVelocity = "rad/s";

void check_columns(const std::vector<Column>& columns, const std::set<std::string>& reserved,
                   const char* what, const std::string& path) {
  std::set<std::string> seen;
  for (const Column& column : columns) {
    check_link_name(column.name, what, path);
    if (reserved.count(column.name) > 0)
      throw IoError(fmt::format("{}: {} '{}' is a reserved name", path, what, column.name));
    if (!seen.insert(column.name).second)
      throw IoError(fmt::format("{}: {} '{}' is declared twice", path, what, column.name));
  }
}

ExtendibleDataset make_extendible(hid_t loc, const std::string& name, ExtendibleDataset::Element element,
                                  hsize_t row_width, const char* unit, const std::string& path) {
  ExtendibleDataset dataset(loc, name, element, row_width, path);
  if (unit != nullptr) write_string_attribute(dataset.id(), "unit", unit, path);
  return dataset;
}

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

RunFile::RunFile(const std::string& path, const std::string& scene_text, std::vector<Column> series_columns)
    : path_(path), series_columns_(std::move(series_columns)) {
  silence_hdf5_errors();
  check_columns(series_columns_, {}, "series column", path_);
  xdmf_path_ = std::filesystem::path(path_).replace_extension(".xdmf").string();

  // No file lock: a reader may look at a running run (HDF5 1.10 would otherwise refuse it).
  PropertyList access(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate", path_));
  check(H5Pset_file_locking(access.get(), false, true), "H5Pset_file_locking", path_);
  // The user block stays NUL until close() seals the file (io/seal.hpp).
  PropertyList create(check(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate", path_));
  check(H5Pset_userblock(create.get(), kSealUserBlock), "H5Pset_userblock", path_);
  file_ = create_file(path_, create.get(), access.get());

  write_string_attribute(file_.get(), "format", kFormat, path_);
  write_int64_attribute(file_.get(), "format_version", kFormatVersion, path_);
  write_string_dataset(file_.get(), "scene", scene_text, path_);

  series_group_ = create_group(file_.get(), "series", path_);
  for (const Column& column : series_columns_)
    series_.push_back(make_extendible(series_group_.get(), column.name, ExtendibleDataset::Element::Double, 0,
                                      column.unit.c_str(), path_));
  snapshots_group_ = create_group(file_.get(), "snapshots", path_);
  passage_group_ = create_group(file_.get(), "passage", path_);
  passage_id_ =
      make_extendible(passage_group_.get(), "id", ExtendibleDataset::Element::Int64, 0, nullptr, path_);
  passage_time_ =
      make_extendible(passage_group_.get(), "time", ExtendibleDataset::Element::Double, 0, kUnitTime, path_);
  passage_velocity_ = make_extendible(passage_group_.get(), "velocity", ExtendibleDataset::Element::Double,
                                      kVector3, kUnitVelocity, path_);
  flush();
}

void RunFile::write_provenance(const Provenance& p) {
  require_open("write_provenance");
  if (link_exists(file_.get(), "provenance", path_))
    throw IoError(fmt::format("{}: /provenance written twice", path_));
  Group g = create_group(file_.get(), "provenance", path_);
  const std::pair<const char*, const std::string*> attributes[] = {
      {"version", &p.version},           {"commit", &p.commit},           {"build_type", &p.build_type},
      {"compiler", &p.compiler},         {"target", &p.target},           {"command_line", &p.command_line},
      {"started_utc", &p.started_utc},
      {"host", &p.host},                 {"scene_file", &p.scene_file}};
  for (const auto& [name, value] : attributes) write_string_attribute(g.get(), name, *value, path_);
  write_string_dataset(g.get(), "scene_as_given", p.scene_as_given, path_);
  write_string_dataset(g.get(), "scene_resolved", p.scene_resolved, path_);
  flush();
}

void RunFile::write_table(const std::string& group, const std::vector<Column>& columns,
                          const std::vector<std::vector<double>>& values) {
  require_open("write_table");
  if (columns.size() != values.size())
    throw IoError(fmt::format("{}: /{} has {} columns but {} value lists", path_, group, columns.size(), values.size()));
  Group g = create_group(file_.get(), group, path_);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (values[c].size() != values[0].size())
      throw IoError(fmt::format("{}: /{}/{} has {} values, /{}/{} {}", path_, group, columns[c].name, values[c].size(), group,
                                columns[0].name, values[0].size()));
    check_link_name(columns[c].name, "a column", path_);
    write_string_attribute(write_double_array(g.get(), columns[c].name, {hsize_t(values[c].size())}, values[c].data(), path_).get(),
                           "unit", columns[c].unit, path_);
  }
  flush();
}

void RunFile::require_open(const char* operation) const {
  if (!file_) throw IoError(fmt::format("{}: {} after the run file was closed", path_, operation));
}

void RunFile::append_series(const std::vector<double>& row) {
  require_open("append_series");
  if (row.size() != series_.size())
    throw IoError(fmt::format("{}: series row has {} values, but {} columns were declared", path_, row.size(),
                              series_.size()));
  for (std::size_t c = 0; c < series_.size(); ++c) series_[c].append(&row[c], 1);
  ++series_rows_;
}

void RunFile::define_profiles(const std::vector<double>& zone_lower, const std::vector<double>& zone_upper,
                              std::vector<Column> profile_fields) {
  require_open("define_profiles");
  if (profiles_group_) throw IoError(fmt::format("{}: define_profiles called twice", path_));
  if (zone_lower.empty() || zone_lower.size() != zone_upper.size())
    throw IoError(
        fmt::format("{}: profile zones need as many lower as upper bounds, at least one ({} and {})", path_,
                    zone_lower.size(), zone_upper.size()));
  for (std::size_t i = 0; i < zone_lower.size(); ++i)
    if (!(zone_lower[i] < zone_upper[i]))
      throw IoError(fmt::format("{}: profile zone {} has lower bound {} not below upper bound {}", path_, i,
                                zone_lower[i], zone_upper[i]));
  check_columns(profile_fields, {"time", "zone_lower", "zone_upper"}, "profile field", path_);

  Group group = create_group(file_.get(), "profiles", path_);
  const std::vector<hsize_t> dims{zone_lower.size()};
  write_string_attribute(write_double_array(group.get(), "zone_lower", dims, zone_lower.data(), path_).get(),
                         "unit", kUnitLength, path_);
  write_string_attribute(write_double_array(group.get(), "zone_upper", dims, zone_upper.data(), path_).get(),
                         "unit", kUnitLength, path_);
  profile_time_ =
      make_extendible(group.get(), "time", ExtendibleDataset::Element::Double, 0, kUnitTime, path_);
  for (const Column& field : profile_fields)
    profiles_.push_back(make_extendible(group.get(), field.name, ExtendibleDataset::Element::Double,
                                        zone_lower.size(), field.unit.c_str(), path_));
  profile_fields_ = std::move(profile_fields);
  n_zones_ = zone_lower.size();
  zone_lower_ = zone_lower;
  zone_upper_ = zone_upper;
  profiles_group_ = std::move(group);
}

void RunFile::append_profiles(double t, const std::vector<std::vector<double>>& per_field_values) {
  require_open("append_profiles");
  if (!profiles_group_) throw IoError(fmt::format("{}: append_profiles before define_profiles", path_));
  if (per_field_values.size() != profiles_.size())
    throw IoError(fmt::format("{}: append_profiles got {} fields, but {} were defined", path_,
                              per_field_values.size(), profiles_.size()));
  for (std::size_t f = 0; f < profiles_.size(); ++f)
    if (per_field_values[f].size() != n_zones_)
      throw IoError(fmt::format("{}: profile field '{}' has {} values, but there are {} zones", path_,
                                profile_fields_[f].name, per_field_values[f].size(), n_zones_));
  // Fields first, time last: a reader trusts /profiles/time's length for the complete rows.
  for (std::size_t f = 0; f < profiles_.size(); ++f) profiles_[f].append(per_field_values[f].data(), 1);
  profile_time_.append(&t, 1);
}

void RunFile::write_snapshot(double t, const std::vector<int64_t>& id, const double* pos, const double* vel,
                             const double* omega, const std::vector<double>& radius, const SnapshotScene& b) {
  require_open("write_snapshot");
  const hsize_t n = id.size();
  if (radius.size() != n)
    throw IoError(fmt::format("{}: snapshot has {} ids but {} radii", path_, n, radius.size()));
  if (n > 0 && (pos == nullptr || vel == nullptr || omega == nullptr))
    throw IoError(fmt::format(
        "{}: snapshot of {} particles is missing position, velocity or angular velocity", path_, n));

  const std::size_t m = b.bump_diameter.size();
  if (b.bump_position.size() != 3 * m)
    throw IoError(fmt::format("{}: snapshot has {} bump diameters but {} bump coordinates", path_, m,
                              b.bump_position.size()));
  if (!b.floor_corners.empty() && b.floor_corners.size() != 4 * kVector3)
    throw IoError(fmt::format("{}: snapshot floor has {} coordinates, not 4 corners × 3", path_,
                              b.floor_corners.size()));
  if (!b.material.empty() && b.material.size() != n)
    throw IoError(fmt::format("{}: snapshot has {} ids but {} materials", path_, n, b.material.size()));

  const std::string name = fmt::format("{:0{}d}", snapshots_.size(), kSnapshotDigits);
  Group group = create_group(snapshots_group_.get(), name, path_);
  write_double_attribute(group.get(), "time", t, path_);
  write_string_attribute(group.get(), "unit", kUnitTime, path_);  // of the attribute time
  write_int64_attribute(group.get(), "step", b.step, path_);
  const std::vector<hsize_t> vectors{n, kVector3}, scalars{n};
  write_string_attribute(write_double_array(group.get(), "position", vectors, pos, path_).get(), "unit",
                         kUnitLength, path_);
  write_string_attribute(write_double_array(group.get(), "velocity", vectors, vel, path_).get(), "unit",
                         kUnitVelocity, path_);
  write_string_attribute(write_double_array(group.get(), "angular_velocity", vectors, omega, path_).get(),
                         "unit", kUnitAngularVelocity, path_);
  std::vector<double> diameter(radius.size());
  for (std::size_t i = 0; i < radius.size(); ++i) diameter[i] = 2 * radius[i];  // exact (a power of 2)
  write_string_attribute(write_double_array(group.get(), "diameter", scalars, diameter.data(), path_).get(),
                         "unit", kUnitLength, path_);
  write_int64_array(group.get(), "id", scalars, id.data(), path_);
  // Material indices (0-based), 0 for all when the caller gave none.
  std::vector<int64_t> material(n, 0);
  std::copy(b.material.begin(), b.material.end(), material.begin());
  write_int64_array(group.get(), "material", scalars, material.data(), path_);
  if (m > 0) {
    Group bumps = create_group(group.get(), "bumps", path_);
    const std::vector<hsize_t> bump_vectors{m, kVector3}, bump_scalars{m};
    write_string_attribute(
        write_double_array(bumps.get(), "position", bump_vectors, b.bump_position.data(), path_).get(), "unit",
        kUnitLength, path_);
    write_string_attribute(
        write_double_array(bumps.get(), "diameter", bump_scalars, b.bump_diameter.data(), path_).get(), "unit",
        kUnitLength, path_);
  }
  if (!b.floor_corners.empty()) {
    Group floor = create_group(group.get(), "floor", path_);
    const std::vector<hsize_t> corners{4, kVector3};
    write_string_attribute(
        write_double_array(floor.get(), "position", corners, b.floor_corners.data(), path_).get(), "unit",
        kUnitLength, path_);
  }
  snapshots_.push_back({name, t, static_cast<std::size_t>(n), m, !b.floor_corners.empty()});

  flush();  // the sidecar must never refer to a snapshot that is not on disk
  xdmf_stale_ = true;
  const auto now = std::chrono::steady_clock::now();
  if (snapshots_.size() == 1 || now - xdmf_written_ >= kXdmfInterval) {
    write_xdmf();
    xdmf_written_ = now;
    xdmf_stale_ = false;
  }
}

void RunFile::append_passage(int64_t id, double t, const double v[3]) {
  require_open("append_passage");
  // id last: a reader trusts /passage/id's length for the complete rows.
  passage_time_.append(&t, 1);
  passage_velocity_.append(v, 1);
  passage_id_.append(&id, 1);
}

void RunFile::flush() {
  require_open("flush");
  check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "H5Fflush", path_);
}

RunFile::~RunFile() {
  if (!file_ || !xdmf_stale_) return;
  try {
    write_xdmf();
  } catch (...) {  // a destructor cannot report it; close() does
  }
}

void RunFile::close() {
  require_open("close");
  flush();
  if (xdmf_stale_) write_xdmf();
  xdmf_stale_ = false;
  for (ExtendibleDataset& dataset : series_) dataset.close();
  for (ExtendibleDataset& dataset : profiles_) dataset.close();
  if (profiles_group_) profile_time_.close();
  passage_id_.close();
  passage_time_.close();
  passage_velocity_.close();
  series_group_.close("H5Gclose", path_);
  profiles_group_.close("H5Gclose", path_);
  snapshots_group_.close("H5Gclose", path_);
  passage_group_.close("H5Gclose", path_);
  file_.close("H5Fclose", path_);
  seal_file(path_, kRunFileSeal);
}

double RunFile::last_snapshot_time() const {
  return snapshots_.empty() ? std::nan("") : snapshots_.back().time;
}

void RunFile::append_history(const RunFileHistory& h) {
  require_open("append_history");
  if (!h.profile_time.empty()) {
    if (!profiles_group_)
      throw IoError(fmt::format("{}: the continued run {} has profiles, this run has none", path_, h.path));
    std::vector<std::string> names;
    for (const Column& field : profile_fields_) names.push_back(field.name);
    auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    if (names != h.profile_fields || !same(zone_lower_, h.zone_lower) || !same(zone_upper_, h.zone_upper))
      throw IoError(fmt::format("{}: the continued run {} has other profile zones or fields than this run", path_,
                                h.path));
    std::vector<std::vector<double>> row(profiles_.size(), std::vector<double>(n_zones_));
    for (std::size_t r = 0; r < h.profile_time.size(); ++r) {
      for (std::size_t f = 0; f < profiles_.size(); ++f)
        std::copy_n(h.profiles[f].begin() + static_cast<std::ptrdiff_t>(r * n_zones_), n_zones_, row[f].begin());
      append_profiles(h.profile_time[r], row);
    }
  }
  for (const RunFileHistory::Snapshot& s : h.snapshots)
    write_snapshot(s.time, s.id, s.position.data(), s.velocity.data(), s.angular_velocity.data(), s.radius,
                   s.scene);
  flush();
}

File open_run_file(const std::string& path, bool* sealed) {
  silence_hdf5_errors();
  const Seal seal = verify_seal_of_file(path, kRunFileSeal);
  if (sealed != nullptr) *sealed = seal == Seal::intact;
  PropertyList access(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate", path));
  check(H5Pset_file_locking(access.get(), false, true), "H5Pset_file_locking", path);
  return open_file(path, access.get());
}

RunFileHistory read_run_history(const std::string& path, const std::vector<double>& series_time,
                                const std::vector<Column>& fields, std::size_t profile_rows, std::size_t snapshots) {
  RunFileHistory h;
  h.path = path;
  File file = open_run_file(path, &h.sealed);
  const hid_t root = file.get();
  if (H5Aexists(root, "format") <= 0 || read_string_attribute(root, "format", path) != kFormat)
    throw IoError(fmt::format("{}: not a sievedem run file (no attribute format = \"{}\" on /)", path, kFormat));
  auto need = [&](hid_t loc, const std::string& group, const std::string& name) {
    if (!link_exists(loc, name, path))
      throw IoError(fmt::format("{}: /{}{} is missing, which the continued run wrote", path, group, name));
  };
  auto need_rows = [&](std::size_t have, std::size_t want, const std::string& what) {
    if (have < want)
      throw IoError(fmt::format("{}: {} has {} rows, but the checkpoint's run had written {}", path, what, have, want));
  };
  auto bits_equal = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };

  need(root, "", "series");
  Group series = open_group(root, "series", path);
  need(series.get(), "series/", "time");
  const std::vector<double> time = read_double_array(series.get(), "time", path);
  need_rows(time.size(), series_time.size(), "/series/time");
  for (std::size_t k = 0; k < series_time.size(); ++k)
    if (!bits_equal(time[k], series_time[k]))
      throw IoError(fmt::format("{}: /series/time[{}] = {} s, but the checkpoint's run wrote {} s there: the file is "
                                "another run's",
                                path, k, time[k], series_time[k]));

  if (profile_rows > 0) {
    need(root, "", "profiles");
    Group profiles = open_group(root, "profiles", path);
    for (const char* name : {"zone_lower", "zone_upper", "time"}) need(profiles.get(), "profiles/", name);
    h.zone_lower = read_double_array(profiles.get(), "zone_lower", path);
    h.zone_upper = read_double_array(profiles.get(), "zone_upper", path);
    const std::size_t zones = h.zone_lower.size();
    h.profile_time = read_double_array(profiles.get(), "time", path);
    need_rows(h.profile_time.size(), profile_rows, "/profiles/time");
    h.profile_time.resize(profile_rows);
    for (std::size_t k = 0; k < profile_rows; ++k)
      if (!bits_equal(h.profile_time[k], time[k]))
        throw IoError(fmt::format("{}: /profiles/time[{}] = {} s differs from /series/time[{}] = {} s", path, k,
                                  h.profile_time[k], k, time[k]));
    for (const Column& field : fields) {
      need(profiles.get(), "profiles/", field.name);
      std::vector<hsize_t> dims;
      std::vector<double> values = read_double_array(profiles.get(), field.name, path, &dims);
      if (dims.size() != 2 || dims[1] != zones)
        throw IoError(fmt::format("{}: /profiles/{} is not rows × {} zones", path, field.name, zones));
      need_rows(static_cast<std::size_t>(dims[0]), profile_rows, "/profiles/" + field.name);
      values.resize(profile_rows * zones);
      h.profile_fields.push_back(field.name);
      h.profiles.push_back(std::move(values));
    }
  }

  if (snapshots > 0) {
    need(root, "", "snapshots");
    Group group = open_group(root, "snapshots", path);
    for (std::size_t k = 0; k < snapshots; ++k) {
      const std::string name = fmt::format("{:0{}d}", k, kSnapshotDigits);
      if (!link_exists(group.get(), name, path))
        throw IoError(fmt::format("{}: /snapshots/{} is missing, but the checkpoint's run had written {} snapshots",
                                  path, name, snapshots));
      Group snap = open_group(group.get(), name, path);
      RunFileHistory::Snapshot s;
      s.time = read_double_attribute(snap.get(), "time", path);
      s.scene.step = H5Aexists(snap.get(), "step") > 0 ? read_int64_attribute(snap.get(), "step", path) : -1;
      const std::string at = "snapshots/" + name + "/";
      for (const char* d : {"position", "velocity", "angular_velocity", "diameter", "id"}) need(snap.get(), at, d);
      std::vector<hsize_t> dims;
      s.id = read_int64_array(snap.get(), "id", path, &dims);
      const std::size_t n = s.id.size();
      auto vectors = [&](const char* d, std::vector<double>& out, std::size_t width) {
        out = read_double_array(snap.get(), d, path, &dims);
        if (out.size() != n * width)
          throw IoError(fmt::format("{}: /{}{} has {} values for {} particles", path, at, d, out.size(), n));
      };
      vectors("position", s.position, kVector3);
      vectors("velocity", s.velocity, kVector3);
      vectors("angular_velocity", s.angular_velocity, kVector3);
      vectors("diameter", s.radius, 1);
      for (double& r : s.radius) r *= 0.5;  // exact
      if (link_exists(snap.get(), "material", path))
        for (int64_t v : read_int64_array(snap.get(), "material", path)) s.scene.material.push_back(static_cast<int>(v));
      if (link_exists(snap.get(), "bumps", path)) {
        Group bumps = open_group(snap.get(), "bumps", path);
        s.scene.bump_position = read_double_array(bumps.get(), "position", path);
        s.scene.bump_diameter = read_double_array(bumps.get(), "diameter", path);
      }
      if (link_exists(snap.get(), "floor", path)) {
        Group floor = open_group(snap.get(), "floor", path);
        s.scene.floor_corners = read_double_array(floor.get(), "position", path);
      }
      h.snapshots.push_back(std::move(s));
    }
  }
  return h;
}

void RunFile::write_xdmf() const {
  const std::string h5_name = xml_escape(std::filesystem::path(path_).filename().string());
  auto data_item = [&](const std::string& dataset, std::size_t n, bool vector, bool integer) {
    return fmt::format(
        "          <DataItem Dimensions=\"{}{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">"
        "{}:/snapshots/{}</DataItem>\n",
        n, vector ? " 3" : "", integer ? "Int" : "Float", h5_name, dataset);
  };
  struct AttributeItem {
    const char* name;
    bool vector;
    bool integer;
  };
  // One uniform grid of one snapshot: a Polyvertex of n points, or one Quadrilateral of 4.
  auto grid = [&](const SnapshotRecord& s, const std::string& prefix, std::size_t n, bool quad,
                  std::initializer_list<AttributeItem> attributes) {
    std::string g = fmt::format("      <Grid Name=\"{}\" GridType=\"Uniform\">\n", s.name);
    g += fmt::format("        <Time Value=\"{}\"/>\n", s.time);
    if (quad)  // the connectivity spelled out: ParaView's Xdmf3 readers make no cell without it
      g += "        <Topology TopologyType=\"Quadrilateral\" NumberOfElements=\"1\" NodesPerElement=\"4\">\n"
           "          <DataItem Dimensions=\"1 4\" NumberType=\"Int\" Format=\"XML\">0 1 2 3</DataItem>\n"
           "        </Topology>\n";
    else
      g += fmt::format(
          "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n", n);
    g += "        <Geometry GeometryType=\"XYZ\">\n";
    g += data_item(prefix + "position", n, true, false);
    g += "        </Geometry>\n";
    for (const AttributeItem& a : attributes) {
      g += fmt::format("        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n", a.name,
                       a.vector ? "Vector" : "Scalar");
      g += data_item(prefix + a.name, n, a.vector, a.integer);
      g += "        </Attribute>\n";
    }
    return g + "      </Grid>\n";
  };
  std::string particles, bumps, floor;
  // A grid without points breaks ParaView's reader: such a snapshot is left out (the .h5 keeps it).
  for (const SnapshotRecord& s : snapshots_) {
    if (s.particles > 0)
      particles += grid(s, s.name + "/", s.particles, false,
                        {{"diameter", false, false},
                         {"velocity", true, false},
                         {"angular_velocity", true, false},
                         {"id", false, true},
                         {"material", false, true}});
    if (s.bumps > 0) bumps += grid(s, s.name + "/bumps/", s.bumps, false, {{"diameter", false, false}});
    if (s.floor) floor += grid(s, s.name + "/floor/", 4, true, {});
  }
  std::string xml =
      "<?xml version=\"1.0\" ?>\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n";
  for (const auto& [name, grids] :
       {std::pair<const char*, const std::string*>{"particles", &particles}, {"bumps", &bumps}, {"floor", &floor}}) {
    if (grids->empty()) continue;
    xml += fmt::format("    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", name);
    xml += *grids;
    xml += "    </Grid>\n";
  }
  xml +=
      "  </Domain>\n"
      "</Xdmf>\n";
  try {
    write_file_atomically(xdmf_path_, xml);
  } catch (const std::runtime_error& e) {
    throw IoError(e.what());  // the io layer's one error type
  }
}

}  // namespace sievedem::io
