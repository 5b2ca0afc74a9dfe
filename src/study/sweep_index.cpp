#include "study/sweep_index.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include "io/hdf5_util.hpp"
#include "io/text_output.hpp"

namespace sievedem::sweep {

namespace fs = std::filesystem;

void write_index(const std::string& out, const Spec& spec, const std::vector<Case>& cases,
                 const std::vector<CaseResult>& results) {
  const std::vector<std::pair<std::string, std::string>> numeric = {
      {"holdup_start", "1"}, {"holdup_end", "1"},        {"flow_rate", "1/s"},        {"flow_rate_kg_s", "kg/s"},
      {"fit_t0", "s"},       {"fit_t1", "s"},            {"fit_samples", "1"},        {"t_half", "s"},
      {"wall_seconds", "s"}, {"simulated_seconds", "s"}, {"steps", "1"},              {"dt", "s"},
      {"exit_code", "1"},    {"flow_rate_half_drop", "1/s"}};
  auto value = [](const CaseResult& r, std::size_t k) -> double {
    switch (k) {
      case 0: return r.holdup_start;
      case 1: return r.holdup_end;
      case 2: return r.flow.rate;
      case 3: return r.flow_kg_s;
      case 4: return r.flow.t0;
      case 5: return r.flow.t1;
      case 6: return r.flow.samples;
      case 7: return r.t_half;
      case 8: return r.wall_seconds;
      case 9: return r.simulated_seconds;
      case 10: return r.steps;
      case 11: return r.dt;
      case 12: return r.exit_code;
      default: return r.flow_half_drop;
    }
  };
  auto num = [](double x) { return std::isfinite(x) ? fmt::format("{}", x) : std::string("nan"); };

  // CSV: one row per case.
  // One header row, a unit in every name: "[text]" for the text columns, "[toml]" for an axis (the
  // value as the sweep file writes it, in the unit of the scene key it sets: index.h5's attribute key).
  std::string csv = "index [1],name [text],status [text]";
  for (const Axis& a : spec.axes) csv += "," + a.name + " [toml]";
  csv += ",packing [text]";
  if (spec.replicas > 0) csv += ",replica [1]";
  for (const auto& [n, u] : numeric) csv += fmt::format(",{} [{}]", n, u);
  csv += "\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const CaseResult& r = results[i];
    csv += fmt::format("{},{},{}", c.index, c.name, r.status);
    for (const auto& p : c.params) {
      std::string v = p.second.toml;
      if (v.find_first_of(",\"\n") != std::string::npos) {
        std::string q = "\"";
        for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        v = q + "\"";
      }
      csv += "," + v;
    }
    csv += ",";
    csv += c.packing_name;
    if (spec.replicas > 0) csv += fmt::format(",{}", c.replica);
    for (std::size_t k = 0; k < numeric.size(); ++k) csv += "," + num(value(r, k));
    csv += "\n";
  }
  write_file_atomically(out + "/index.csv", csv);

  // HDF5: /cases/<column> datasets, axis datasets carry their scene key.
  const std::string path = out + "/index.h5";
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  try {
    io::File f = io::create_file(tmp);
    io::write_string_attribute(f.get(), "sweep", spec.name, tmp);
    io::write_string_attribute(f.get(), "scene", spec.scene, tmp);
    io::write_string_dataset(f.get(), "sweep_file", read_file_text(spec.path), tmp);
    io::Group g = io::create_group(f.get(), "cases", tmp);
    const hsize_t n = cases.size();
    auto write_strings = [&](const std::string& name, const std::vector<std::string>& v) {
      return io::write_string_array(g.get(), name, v, tmp);
    };
    const std::vector<hsize_t> dims = {n};
    {
      std::vector<int64_t> idx;
      for (const Case& c : cases) idx.push_back(c.index);
      io::write_int64_array(g.get(), "index", dims, idx.data(), tmp);
      std::vector<std::string> names, status, packing;
      for (std::size_t i = 0; i < cases.size(); ++i) {
        names.push_back(cases[i].name);
        status.push_back(results[i].status);
        packing.push_back(cases[i].packing_name);
      }
      write_strings("name", names);
      write_strings("status", status);
      write_strings("packing", packing);
      if (spec.replicas > 0) {
        std::vector<int64_t> rep;
        for (const Case& c : cases) rep.push_back(c.replica);
        io::write_int64_array(g.get(), "replica", dims, rep.data(), tmp);
      }
    }
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const Axis& ax = spec.axes[a];
      const bool numeric_axis = std::all_of(ax.values.begin(), ax.values.end(), [](const AxisValue& v) { return !std::isnan(v.number); });
      if (numeric_axis) {
        std::vector<double> v;
        for (const Case& c : cases) v.push_back(c.params[a].second.number);
        io::Dataset d = io::write_double_array(g.get(), ax.name, dims, v.data(), tmp);
        io::write_string_attribute(d.get(), "key", ax.key, tmp);
      } else {
        std::vector<std::string> v;
        for (const Case& c : cases) v.push_back(c.params[a].second.toml);
        io::Dataset d = write_strings(ax.name, v);
        io::write_string_attribute(d.get(), "key", ax.key, tmp);
      }
    }
    for (std::size_t k = 0; k < numeric.size(); ++k) {
      std::vector<double> v;
      for (const CaseResult& r : results) v.push_back(value(r, k));
      io::Dataset d = io::write_double_array(g.get(), numeric[k].first, dims, v.data(), tmp);
      io::write_string_attribute(d.get(), "unit", numeric[k].second, tmp);  // as run.h5's datasets
    }
    io::write_string_attribute(g.get(), "flow_rate",
                               "least-squares slope (negated) of mass_holdup_remaining over [fit_t0, fit_t1]: from the "
                               "first sample to the first one at or below half the initial hold-up (the whole run if "
                               "it never gets there); flow_rate_half_drop: the same up to half of the run's own drop",
                               tmp);
    g.close("H5Gclose", tmp);
    f.close("H5Fclose", tmp);
  } catch (...) {  // a full disk, say: no half index.h5 is left beside the old one
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path);
}

}  // namespace sievedem::sweep
