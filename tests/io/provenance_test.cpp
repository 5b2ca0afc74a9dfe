// io/provenance: the command line joined so a shell reads back the same words, the UTC date in
// ISO 8601, and /provenance in a run file read back field by field (issue 17 item 8).
#include "io/provenance.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"

namespace sievedem::io {
namespace {

namespace fs = std::filesystem;

// What /bin/sh makes of `line`: its words, one per output line (printf '%s\n').
std::vector<std::string> shell_words(const std::string& line) {
  const std::string cmd = "printf '%s\\n' " + line;
  std::vector<std::string> words;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return words;
  std::string all;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) all += buf;
  ::pclose(p);
  std::size_t at = 0;
  for (std::size_t nl; (nl = all.find('\n', at)) != std::string::npos; at = nl + 1) words.push_back(all.substr(at, nl - at));
  return words;
}

TEST(Provenance, TheCommandLineReadsBackToTheSameWords) {
  const std::vector<std::string> argv = {"/opt/sievedem", "run", "scenes/a b.toml", "--set",
                                         "sieve.motion={alpha=1.0, vn2=3.0}", "--set", "name=\"it's\"", "-o", "out/x"};
  const std::string line = shell_join(argv);
  EXPECT_EQ(shell_words(line), argv) << line;
  // Plain words stay unquoted (the line reads as typed).
  EXPECT_EQ(shell_join({"sievedem", "run", "scenes/x.toml", "--set", "run.duration=0.5"}),
            "sievedem run scenes/x.toml --set run.duration=0.5");
}

TEST(Provenance, TheStartIsUtcIso8601AndTheHostIsThisOne) {
  const Provenance p = process_provenance({"sievedem", "info"});
  EXPECT_TRUE(std::regex_match(p.started_utc, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)"))) << p.started_utc;
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  EXPECT_EQ(p.host, host);
  EXPECT_EQ(p.command_line, "sievedem info");
  EXPECT_FALSE(p.version.empty());
  EXPECT_FALSE(p.commit.empty());
  EXPECT_FALSE(p.compiler.empty());
}

TEST(Provenance, ARunFileHoldsItInItsOwnGroupOnce) {
  const fs::path dir = fs::temp_directory_path() / ("sievedem-provenance-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "run.h5").string();
  Provenance p = process_provenance({"sievedem", "run", "x.toml"});
  p.scene_file = "/abs/x.toml";
  p.scene_as_given = "# a comment\n[run]\nduration = 1.0  # s\n";
  p.scene_resolved = "[run]\nduration = 1.0\n";
  {
    RunFile f(path, "scene", {{"time", "s"}});
    f.write_provenance(p);
    EXPECT_THROW(f.write_provenance(p), IoError);
    f.close();
  }
  bool sealed = false;
  const File f = open_run_file(path, &sealed);
  EXPECT_TRUE(sealed);
  const Group g = open_group(f.get(), "provenance", path);
  EXPECT_EQ(read_string_attribute(g.get(), "command_line", path), "sievedem run x.toml");
  EXPECT_EQ(read_string_attribute(g.get(), "started_utc", path), p.started_utc);
  EXPECT_EQ(read_string_attribute(g.get(), "host", path), p.host);
  EXPECT_EQ(read_string_attribute(g.get(), "commit", path), p.commit);
  EXPECT_EQ(read_string_attribute(g.get(), "version", path), p.version);
  EXPECT_EQ(read_string_attribute(g.get(), "scene_file", path), "/abs/x.toml");
  EXPECT_EQ(read_string_dataset(g.get(), "scene_as_given", path), p.scene_as_given);
  EXPECT_EQ(read_string_dataset(g.get(), "scene_resolved", path), p.scene_resolved);
  const auto j = provenance_json(p);
  EXPECT_EQ(j["command_line"], "sievedem run x.toml");
  EXPECT_FALSE(j.contains("scene_as_given"));  // the texts live in run.h5
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sievedem::io
