// study/sweep_index: index.csv and index.h5 from given case results (values chosen here, not computed
// by the code under test), and a disk too small for the index.
#include "study/sweep_index.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../cli/cli_test_util.hpp"
#include "io/hdf5_util.hpp"

namespace sievedem::sweep {
namespace {

namespace fs = std::filesystem;
namespace t = testing_cli;

// A 1-D variable-length string dataset, with its character set.
std::vector<std::string> read_strings(hid_t group, const char* name, H5T_cset_t* cset) {
  const hid_t d = H5Dopen2(group, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  const hid_t stored = H5Dget_type(d);
  *cset = H5Tget_cset(stored);
  EXPECT_GT(H5Tis_variable_str(stored), 0) << name;
  const hid_t memory = H5Tcopy(H5T_C_S1);
  H5Tset_size(memory, H5T_VARIABLE);
  H5Tset_cset(memory, H5T_CSET_UTF8);
  const hid_t space = H5Dget_space(d);
  std::vector<char*> text(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  EXPECT_GE(H5Dread(d, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), 0) << name;
  std::vector<std::string> out(text.begin(), text.end());
  H5Dvlen_reclaim(memory, space, H5P_DEFAULT, text.data());
  H5Sclose(space);
  H5Tclose(memory);
  H5Tclose(stored);
  H5Dclose(d);
  return out;
}

TEST(SweepIndex, OneRowAndOneDatasetEntryPerCase) {
  t::TempDir tmp("index");
  const std::string out = tmp.path.string();
  const Spec s = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"x.y\"\nvalues = [\"a\", \"b\"]\n"
                            "[[axis]]\nkey = \"z\"\nvalues = [0.5]\n", "s", "/");
  const auto cases = expand(s);
  CaseResult done;
  done.status = "complete";
  done.exit_code = 0;
  done.flow.rate = 12.0;
  done.flow.samples = 11;
  done.wall_seconds = 12.5;
  write_index(out, s, cases, {done, CaseResult{}});

  const std::string csv = t::slurp(out + "/index.csv");
  EXPECT_NE(csv.find("index [1],name [text],status [text],y [toml],z [toml],packing [text],holdup_start [1],holdup_end [1],flow_rate [1/s]"),
            std::string::npos) << csv;
  EXPECT_NE(csv.find("\n0,y-a_z-0.5,complete,\"\"\"a\"\"\",0.5,,nan,nan,12,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n1,y-b_z-0.5,missing,\"\"\"b\"\"\",0.5,,nan,"), std::string::npos) << csv;

  io::File f = io::open_file(out + "/index.h5");
  EXPECT_EQ(io::read_string_attribute(f.get(), "sweep", out), "s");
  io::Group g = io::open_group(f.get(), "cases", out);
  const std::vector<double> flow = io::read_double_array(g.get(), "flow_rate", out);
  ASSERT_EQ(flow.size(), 2u);
  EXPECT_EQ(flow[0], 12.0);
  EXPECT_TRUE(std::isnan(flow[1]));
  EXPECT_EQ(io::read_double_array(g.get(), "z", out), (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(io::read_int64_array(g.get(), "index", out), (std::vector<int64_t>{0, 1}));
  H5T_cset_t cset = H5T_CSET_ASCII;
  EXPECT_EQ(read_strings(g.get(), "status", &cset), (std::vector<std::string>{"complete", "missing"}));
  EXPECT_EQ(cset, H5T_CSET_UTF8);
  EXPECT_EQ(read_strings(g.get(), "y", &cset), (std::vector<std::string>{"\"a\"", "\"b\""}));
  EXPECT_EQ(read_strings(g.get(), "packing", &cset), (std::vector<std::string>{"", ""}));
  {
    io::Dataset y = io::open_dataset(g.get(), "y", out);
    EXPECT_EQ(io::read_string_attribute(y.get(), "key", out), "x.y");
    io::Dataset rate = io::open_dataset(g.get(), "flow_rate", out);
    EXPECT_EQ(io::read_string_attribute(rate.get(), "unit", out), "1/s");
  }
}

// A full disk while the index is written: an error, the old index stays, no temporary is left.
TEST(SweepIndex, AnIndexTheDiskCannotHoldLeavesTheOldOne) {
  t::TempDir tmp("indexfull");
  t::SmallDisk disk(tmp.path / "disk", "64k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string out = disk.path.string();
  Spec small = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"x.y\"\nvalues = [1, 2]\n", "s", "/");
  write_index(out, small, expand(small), std::vector<CaseResult>(2));
  const std::string before = t::slurp(out + "/index.csv");
  Spec big = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"x.y\"\nrange = {from = 0, to = 4999, step = 1}\n", "s", "/");
  EXPECT_ANY_THROW(write_index(out, big, expand(big), std::vector<CaseResult>(5000)));
  EXPECT_EQ(t::slurp(out + "/index.csv"), before);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left " << e.path();
}

}  // namespace
}  // namespace sievedem::sweep
