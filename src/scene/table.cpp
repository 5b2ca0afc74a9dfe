#include "scene/table.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <memory>

namespace sievedem {

std::string nearest_name(const std::string& key, const std::vector<std::string>& valid) {
  auto dist = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev.swap(cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t bd = std::max<std::size_t>(3, key.size() / 2) + 1;
  for (const auto& v : valid) {
    const std::size_t d = dist(key, v);
    if (d < bd) bd = d, best = v;
  }
  return best;
}

namespace reading {

const toml::detail::region* region_of(const toml::value& v) {
  return dynamic_cast<const toml::detail::region*>(toml::detail::get_region(v));
}

std::string show(const toml::value& v) {
  std::ostringstream os;
  if (v.is_floating() || v.is_integer())
    if (const auto* r = region_of(v)) {
      const std::string s = r->str();
      if (!s.empty() && s.size() <= 64) return s;
    }
  if (v.is_table()) return "a table";
  if (v.is_array() && v.as_array().size() > 8) return "an array of " + std::to_string(v.as_array().size());
  os << v;
  std::string s = os.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The line a value starts on; 0 for a value from --set (one line of its own) or one made by the
// program (no source). toml11's own line number counts the newlines from the start of the file at
// every call, which made reading quadratic in the number of [[particle]] tables: the line starts of
// the source are indexed once per source and a value's offset found among them by binary search.
int line_of(const toml::value& v) {
  const toml::detail::region* r = region_of(v);
  if (!r || !r->source() || r->name().rfind("--set ", 0) == 0) return 0;
  struct Index {
    std::weak_ptr<const std::vector<char>> source;
    std::vector<std::size_t> starts;
  };
  thread_local Index index;
  if (index.source.lock() != r->source()) {
    index.starts.assign(1, 0);
    const std::vector<char>& text = *r->source();
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') index.starts.push_back(i + 1);
    index.source = r->source();
  }
  const auto offset = static_cast<std::size_t>(r->first() - r->begin());
  return static_cast<int>(std::upper_bound(index.starts.begin(), index.starts.end(), offset) - index.starts.begin());
}

// The file a value came from: `file`, or "--set key" for a value given by --set.
std::string file_of(const toml::value& v, const std::string& file) {
  const toml::detail::region_base* r = toml::detail::get_region(v);
  const std::string f = r ? r->name() : std::string();
  return f.rfind("--set ", 0) == 0 ? f : file;
}

// A float literal beyond the range of a double (toml11 reads 1e400 as the largest double and 1e-400
// as 0): refused as out of range, showing the text as written.
bool beyond_double(const toml::value& v) {
  if (!v.is_floating()) return false;
  const toml::detail::region* r = region_of(v);
  if (!r) return false;
  std::string s = r->str();
  s.erase(std::remove(s.begin(), s.end(), '_'), s.end());
  if (s.find_first_of("0123456789") == std::string::npos) return false;  // inf, nan
  errno = 0;
  const double d = std::strtod(s.c_str(), nullptr);
  return errno == ERANGE && (std::isinf(d) || d == 0.0);
}
const char* const kBeyondDouble = " is out of the range of a double (magnitudes 2.2e-308 .. 1.8e308, or 0)";

}  // namespace reading
}  // namespace sievedem
