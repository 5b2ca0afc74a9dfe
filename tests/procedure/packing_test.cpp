// Packing CSV reader (`sievedem shake --from`): strict. Exactly the header's 11 columns, whole cells,
// integer unique ids in range, finite numbers in a [[particle]]'s ranges; each refusal a SceneError
// naming the file, the line and the column, showing the text as written (non-printable bytes escaped).
#include "procedure/packing.hpp"
#include "io/text_output.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sievedem {
namespace {

const Scene& scene() {
  static const Scene s = parse_scene(
      "[[material]]\nname = \"a\"\ndensity = 1200.0\nstiffness = 1.55e5\nrestitution = 0.9\n"
      "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n[run]\nduration = 0.01\nprocedure = \"shake\"\n"
      "packing = \"p.csv\"\n",
      "test.toml");
  return s;
}

const std::string kHeader = "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n";
const std::string kRow0 = "0,0.01,0.005,0.02,0.005,0,0,0,0,0,0\n";

Packing parse(const std::string& text) {
  std::istringstream in(text);
  return parse_packing(in, "p.csv", scene(), 0);
}

TEST(Packing, AWrittenPackingIsReadBack) {
  const Packing p = parse("# a comment\n" + kHeader + "# units\n" + kRow0 + "7,0.0095,1.5e-2,3e-2,0.01,0.1,-0.2,0,1e-3,0,5\r\n");
  ASSERT_EQ(p.particles.size(), 2u);
  EXPECT_EQ(p.particles.id[1], 7);
  EXPECT_DOUBLE_EQ(2 * p.particles.radius[1], 0.0095);
  EXPECT_DOUBLE_EQ(p.state.pos()(0, 1), 0.015);
  EXPECT_DOUBLE_EQ(p.state.vel()(1, 1), -0.2);
  EXPECT_DOUBLE_EQ(p.state.omega()(2, 1), 5.0);
}

// The header with units in the names (final.csv's, io/text_output.hpp) and the older unitless one with
// its `# units` line give the same packing bit for bit; the committed thesis packing reads as before.
TEST(Packing, NewAndOldHeadersReadTheSamePacking) {
  const std::string rows = kRow0 + "7,0.0095,1.5e-2,3e-2,0.01,0.1,-0.2,0,1e-3,0,5\n";
  const Packing a = parse(std::string(kFinalCsvHeader) + "\n" + rows);
  const Packing b = parse(kHeader + "# units: id 1, diameter m, x y z m, vx vy vz m/s, wx wy wz rad/s\n" + rows);
  ASSERT_EQ(a.particles.size(), 2u);
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_EQ(a.particles.radius, b.particles.radius);
  EXPECT_EQ(a.state.data(), b.state.data());
  // A header that is neither is refused naming both.
  try {
    parse("id [1],radius [m],x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],wz [rad/s]\n" + rows);
    ADD_FAILURE() << "a radius header was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(kFinalCsvHeader), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(kFinalCsvHeaderUnitless), std::string::npos) << e.what();
  }
}

// Each was accepted (or misread) before: the list, and its neighbours.
TEST(Packing, BadRowsAreRefusedNamingFileLineAndColumn) {
  struct Bad {
    std::string rows;  // after the header (line 1): the bad row is line 3
    std::string key, fragment;
  };
  const std::vector<Bad> bad = {
      {kRow0 + kRow0, "id", "0 used twice"},
      {kRow0 + "1.5,0.01,0,0.1,0,0,0,0,0,0,0\n", "id", "\"1.5\" is not an integer"},
      {kRow0 + "1e30,0.01,0,0.1,0,0,0,0,0,0,0\n", "id", "\"1e30\" is not an integer"},
      {kRow0 + "99999999999999999999,0.01,0,0.1,0,0,0,0,0,0,0\n", "id", "is out of range"},
      {kRow0 + "2147483648,0.01,0,0.1,0,0,0,0,0,0,0\n", "id", "\"2147483648\" is out of range"},
      {kRow0 + "-1,0.01,0,0.1,0,0,0,0,0,0,0\n", "id", "\"-1\" is out of range"},
      {kRow0 + ",0.01,0,0.1,0,0,0,0,0,0,0\n", "id", "is not an integer"},
      {kRow0 + "1,0.01,0,0.1,0,0,0,0,0,0,0,0\n", "(row)", "12 columns"},
      {kRow0 + "1,0.01,0,0.1,0,0,0,0,0,0,0,\n", "(row)", "12 columns"},
      {kRow0 + "1,0.01,0,0.1,0,0,0,0,0,0\n", "(row)", "10 columns"},
      {kRow0 + "1,0.01abc,0,0.1,0,0,0,0,0,0,0\n", "diameter", "\"0.01abc\" is not a number"},
      {kRow0 + "1,0.01,0, 0.1,0,0,0,0,0,0,0\n", "y", "\" 0.1\" is not a number"},
      {kRow0 + "1,0.01,0,0.1,0,0,0,0,0,0,\n", "wz", "\"\" is not a number"},
      {kRow0 + "1,1e-300,0,0.1,0,0,0,0,0,0,0\n", "diameter", "\"1e-300\" is out of range"},
      {kRow0 + "1,-0.01,0,0.1,0,0,0,0,0,0,0\n", "diameter", "out of range"},
      {kRow0 + "1,0.01,0,1e400,0,0,0,0,0,0,0\n", "y", "\"1e400\" is not a finite number"},
      {kRow0 + "1,0.01,0,0.1,0,nan,0,0,0,0,0\n", "vx", "\"nan\" is not a finite number"},
      {kRow0 + "1,0.01,0,0.1,0,0,0,0,0,0,1e8\n", "wz", "out of range; allowed: -1e+07 <= value <= 1e+07 (rad/s)"},
  };
  for (const Bad& b : bad) {
    try {
      parse(kHeader + b.rows);
      ADD_FAILURE() << b.rows << ": accepted";
    } catch (const SceneError& e) {
      const std::string m = e.what();
      EXPECT_EQ(e.file(), "p.csv") << m;
      EXPECT_EQ(e.line(), 3) << m;
      EXPECT_EQ(e.key(), b.key) << m;
      EXPECT_NE(m.find(b.fragment), std::string::npos) << "\"" << b.fragment << "\" not in " << m;
      EXPECT_NE(m.find("; allowed: "), std::string::npos) << m;
    }
  }
}

TEST(Packing, TheHeaderMustBeExactlyTheColumnsAndIsShownEscaped) {
  // Extra columns in the header, a header missing, a binary file.
  for (const std::string& header : {std::string("id,diameter,x,y,z,vx,vy,vz,wx,wy,wz,extra\n"), std::string("id,diameter,x,y,z\n"),
                                    std::string(kRow0)}) {
    try {
      parse(header + kRow0);
      ADD_FAILURE() << header << ": accepted";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.key(), "(header)") << e.what();
      EXPECT_EQ(e.line(), 1) << e.what();
    }
  }
  std::string binary("\x89HDF\r\n", 6);
  binary += std::string("\x1a\n\0\0\x01\x02\xff", 8) + std::string(500, 'x') + "\n";
  try {
    parse(binary);
    ADD_FAILURE() << "binary accepted";
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("\"\\x89HDF\""), std::string::npos) << m;
    for (char c : m) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "raw byte " << int(static_cast<unsigned char>(c)) << " in " << m;
  }
  const std::string x(500, 'y');
  try {
    parse(x + "\n" + kRow0);
    ADD_FAILURE();
  } catch (const SceneError& e) {
    const std::string m = e.what();
    // The line shown cut at 60 characters, plus the two headers allowed (the new one alone is 103).
    EXPECT_LT(m.size(), 300u) << m;
    EXPECT_NE(m.find("(500 bytes)"), std::string::npos) << m;
  }
}

TEST(Packing, EmptyOrHeaderOnlyIsRefused) {
  for (const std::string& text : {std::string(), kHeader, std::string("# only a comment\n")}) {
    try {
      parse(text);
      ADD_FAILURE() << text;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("no particles"), std::string::npos) << e.what();
    }
  }
}

TEST(Packing, ADirectoryOrAFifoIsRefusedBeforeOpening) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("sievedem-packing-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string fifo = (dir / "fifo.csv").string();
  ASSERT_EQ(std::system(("mkfifo '" + fifo + "'").c_str()), 0);
  for (const std::string& path : {dir.string(), fifo}) {
    try {
      read_packing(path, scene(), 0);
      ADD_FAILURE() << path;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sievedem
