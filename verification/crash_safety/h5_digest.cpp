// h5_digest FILE: one line per dataset and attribute of an HDF5 file, in name order:
//   <object path>[@<attribute>] <type class> dims=<d0>x<d1>... fnv1a64=<hash of the values' bytes>
// Numbers are read in their native type, so two files' lines are equal exactly when every value is equal
// bit for bit (the file layout, chunking and free space aside). Strings are hashed as text. The
// group /provenance is skipped (it names the writing process, which a restart changes). The crash
// test compares a restarted run's run.h5 with the uninterrupted run's with it (no h5dump or h5py needed).
#include <fmt/format.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "io/seal.hpp"

namespace io = sievedem::io;

namespace {

std::map<std::string, std::string> g_lines;
std::string g_path;

std::string hash_bytes(const void* p, std::size_t n) {
  io::Fnv1a64 h;
  h.bytes(p, n);
  return fmt::format("{:016x}", h.value());
}

std::string dims_of(hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  std::string s = "dims=";
  for (std::size_t k = 0; k < d.size(); ++k) s += (k ? "x" : "") + std::to_string(d[k]);
  return rank == 0 ? "dims=scalar" : s;
}

// Reads n elements with read(memory type, buffer) and hashes them; strings as text.
template <class Read>
std::string digest(hid_t type, hssize_t n, const Read& read) {
  const H5T_class_t cls = H5Tget_class(type);
  if (cls == H5T_STRING) {
    if (H5Tis_variable_str(type) > 0) {
      std::vector<char*> text(static_cast<std::size_t>(n));
      io::Datatype memory(H5Tcopy(H5T_C_S1));
      H5Tset_size(memory.get(), H5T_VARIABLE);
      read(memory.get(), text.data());
      std::string all;
      for (char* t : text) all += std::string(t ? t : "") + '\0';
      for (char* t : text) H5free_memory(t);
      return "string fnv1a64=" + hash_bytes(all.data(), all.size());
    }
    const std::size_t size = H5Tget_size(type);
    std::vector<char> buffer(size * static_cast<std::size_t>(n));
    read(type, buffer.data());
    return "string fnv1a64=" + hash_bytes(buffer.data(), buffer.size());
  }
  io::Datatype native(H5Tget_native_type(type, H5T_DIR_ASCEND));
  const std::size_t size = H5Tget_size(native.get());
  std::vector<unsigned char> buffer(size * static_cast<std::size_t>(n));
  read(native.get(), buffer.data());
  const char* name = cls == H5T_FLOAT ? "float" : cls == H5T_INTEGER ? "integer" : "other";
  return fmt::format("{}{} fnv1a64={}", name, 8 * size, hash_bytes(buffer.data(), buffer.size()));
}

herr_t on_attribute(hid_t obj, const char* name, const H5A_info_t*, void* data) {
  const std::string& where = *static_cast<const std::string*>(data);
  io::Attribute attr(H5Aopen(obj, name, H5P_DEFAULT));
  io::Datatype type(H5Aget_type(attr.get()));
  io::Dataspace space(H5Aget_space(attr.get()));
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  g_lines[where + "@" + name] =
      dims_of(space.get()) + " " + digest(type.get(), n, [&](hid_t m, void* b) { H5Aread(attr.get(), m, b); });
  return 0;
}

herr_t on_object(hid_t root, const char* name, const H5O_info_t* info, void*) {
  const std::string where = std::string("/") + (std::string(name) == "." ? "" : name);
  // /provenance (command line, start date, host of the run that wrote the file) differs between an
  // uninterrupted and a restarted run by design: not an output to compare.
  if (where == "/provenance" || where.rfind("/provenance/", 0) == 0) return 0;
  io::Handle<H5Oclose> obj(H5Oopen(root, name, H5P_DEFAULT));
  std::string w = where;
  H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, on_attribute, &w);
  if (info->type == H5O_TYPE_DATASET) {
    io::Datatype type(H5Dget_type(obj.get()));
    io::Dataspace space(H5Dget_space(obj.get()));
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    g_lines[where] = dims_of(space.get()) + " " +
                     digest(type.get(), n, [&](hid_t m, void* b) { H5Dread(obj.get(), m, H5S_ALL, H5S_ALL, H5P_DEFAULT, b); });
  } else {
    g_lines[where] = "group";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: h5_digest FILE.h5\n");
    return 2;
  }
  g_path = argv[1];
  try {
    io::File file = io::open_file(g_path);
    if (H5Ovisit(file.get(), H5_INDEX_NAME, H5_ITER_INC, on_object, nullptr) < 0)
      io::throw_hdf5_error("H5Ovisit", g_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  for (const auto& [name, line] : g_lines) fmt::print("{} {}\n", name, line);
  return 0;
}
