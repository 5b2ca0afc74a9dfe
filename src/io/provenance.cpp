#include "io/provenance.hpp"

#include <unistd.h>

#include <ctime>

#include "io/build_info.hpp"

namespace sievedem::io {

Provenance build_provenance() {
  Provenance p;
  p.version = build_info::kVersion;
  p.commit = build_info::kCommit;
  p.build_type = build_info::kBuildType;
  p.compiler = build_info::kCompiler;
  p.target = build_info::kTarget;
  return p;
}

std::string shell_join(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789-_./=:,+@%") == std::string::npos;
    std::string q = a;
    if (!plain) {  // single quotes; a quote inside as '\''
      q = "'";
      for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      q += "'";
    }
    out += (out.empty() ? "" : " ") + q;
  }
  return out;
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Provenance process_provenance(const std::vector<std::string>& argv) {
  Provenance p = build_provenance();
  p.command_line = shell_join(argv);
  p.started_utc = utc_now_iso8601();
  char host[256] = {};
  p.host = ::gethostname(host, sizeof host - 1) == 0 ? host : "unknown";
  return p;
}

nlohmann::ordered_json provenance_json(const Provenance& p) {
  return {{"version", p.version},       {"commit", p.commit},         {"build_type", p.build_type},
          {"compiler", p.compiler},     {"target", p.target},         {"command_line", p.command_line}, {"started_utc", p.started_utc},
          {"host", p.host},             {"scene_file", p.scene_file}};
}

}  // namespace sievedem::io
