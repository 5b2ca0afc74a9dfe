// io/hdf5_util: the helpers added for the sweep index and the run-file reader (string arrays, the
// attribute query); the others are exercised through run_file and checkpoint.
#include "io/hdf5_util.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../cli/cli_test_util.hpp"

namespace sievedem::io {
namespace {

// The strings of a 1-D dataset read back as variable-length UTF-8 C strings.
std::vector<std::string> read_strings(hid_t loc, const char* name) {
  Dataset d(check(H5Dopen2(loc, name, H5P_DEFAULT), "H5Dopen2", name));
  Datatype memory(check(H5Tcopy(H5T_C_S1), "H5Tcopy", name));
  check(H5Tset_size(memory.get(), H5T_VARIABLE), "H5Tset_size", name);
  check(H5Tset_cset(memory.get(), H5T_CSET_UTF8), "H5Tset_cset", name);
  Dataspace space(check(H5Dget_space(d.get()), "H5Dget_space", name));
  std::vector<char*> text(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!text.empty()) check(H5Dread(d.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), "H5Dread", name);
  std::vector<std::string> out(text.begin(), text.end());
  if (!text.empty()) H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, text.data());
  return out;
}

TEST(Hdf5Util, StringArraysAreVariableLengthUtf8AndAttributesCanBeQueried) {
  testing_cli::TempDir tmp("hdf5-util");
  const std::string path = (tmp.path / "f.h5").string();
  {
    File f = create_file(path);
    const std::vector<std::string> v = {"", "ab", "\xce\xbc=0.8", std::string(300, 'x')};
    Dataset d = write_string_array(f.get(), "s", v, path);
    Datatype type(check(H5Dget_type(d.get()), "H5Dget_type", path));
    EXPECT_GT(H5Tis_variable_str(type.get()), 0);
    EXPECT_EQ(H5Tget_cset(type.get()), H5T_CSET_UTF8);
    EXPECT_EQ(H5Tget_strpad(type.get()), H5T_STR_NULLTERM);
    write_string_array(f.get(), "empty", {}, path);
    EXPECT_FALSE(attribute_exists(d.get(), "key", path));
    write_string_attribute(d.get(), "key", "x.y", path);
    EXPECT_TRUE(attribute_exists(d.get(), "key", path));
    EXPECT_THROW(write_string_array(f.get(), "a/b", v, path), IoError);  // not a link name
    f.close("H5Fclose", path);
  }
  File f = open_file(path);
  EXPECT_EQ(read_strings(f.get(), "s"), (std::vector<std::string>{"", "ab", "\xce\xbc=0.8", std::string(300, 'x')}));
  EXPECT_TRUE(read_strings(f.get(), "empty").empty());
}

}  // namespace
}  // namespace sievedem::io
