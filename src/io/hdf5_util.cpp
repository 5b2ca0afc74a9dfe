#include "io/hdf5_util.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <mutex>

namespace sievedem::io {

namespace {

// Rows per chunk for an extendible dataset: about 16 KiB of 8-byte elements per chunk.
constexpr hsize_t kChunkElements = 2048;

herr_t collect_innermost(unsigned /*n*/, const H5E_error2_t* err, void* client) {
  auto* innermost = static_cast<std::string*>(client);
  if (err->desc != nullptr) *innermost = err->desc;  // walking downward: the last one is the deepest
  return 0;
}

Dataspace make_dataspace(const std::vector<hsize_t>& dims, const std::vector<hsize_t>* max_dims,
                         const std::string& path) {
  if (dims.empty()) return Dataspace(check(H5Screate(H5S_SCALAR), "H5Screate", path));
  return Dataspace(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(),
                                          max_dims != nullptr ? max_dims->data() : nullptr),
                         "H5Screate_simple", path));
}

Datatype make_string_type(size_t length_with_nul, const std::string& path) {
  Datatype type(check(H5Tcopy(H5T_C_S1), "H5Tcopy", path));
  check(H5Tset_size(type.get(), length_with_nul), "H5Tset_size", path);
  check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "H5Tset_strpad", path);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset", path);
  return type;
}

void check_no_nul(const std::string& text, const std::string& what, const std::string& path) {
  if (text.find('\0') != std::string::npos)
    throw IoError(
        fmt::format("{}: {} contains a NUL character, which an HDF5 string cannot hold", path, what));
}

// Reads a fixed-length string whose type is `type` from an attribute or dataset through `read`.
template <class Read>
std::string read_fixed_string(hid_t type, const std::string& what, const char* call, const std::string& path,
                              Read read) {
  if (check(H5Tget_class(type), "H5Tget_class", path) != H5T_STRING)
    throw IoError(fmt::format("{}: {} is not a string", path, what));
  if (check(H5Tis_variable_str(type), "H5Tis_variable_str", path) > 0)
    throw IoError(fmt::format("{}: {} is a variable-length string; expected fixed-length", path, what));
  const size_t size = H5Tget_size(type);
  if (size == 0) throw_hdf5_error("H5Tget_size", path);
  Datatype memory = make_string_type(size, path);
  check(H5Tset_strpad(memory.get(), H5T_STR_NULLPAD), "H5Tset_strpad", path);
  std::string buffer(size, '\0');
  check(read(memory.get(), buffer.data()), call, path);
  buffer.resize(std::min(buffer.find('\0'), buffer.size()));
  return buffer;
}

// 64-bit IEEE float (either byte order) or 64-bit two's-complement integer, checked before reading.
bool is_ieee_double(hid_t type) {
  return H5Tequal(type, H5T_IEEE_F64LE) > 0 || H5Tequal(type, H5T_IEEE_F64BE) > 0;
}
bool is_int64(hid_t type) { return H5Tequal(type, H5T_STD_I64LE) > 0 || H5Tequal(type, H5T_STD_I64BE) > 0; }

Attribute open_attribute(hid_t obj, const std::string& name, const std::string& path) {
  if (check(H5Aexists(obj, name.c_str()), "H5Aexists", path) == 0)
    throw IoError(fmt::format("{}: attribute '{}' is missing", path, name));
  return Attribute(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "H5Aopen", path));
}

void write_scalar_attribute(hid_t obj, const std::string& name, hid_t file_type, hid_t memory_type,
                            const void* value, const std::string& path) {
  if (check(H5Aexists(obj, name.c_str()), "H5Aexists", path) > 0)
    check(H5Adelete(obj, name.c_str()), "H5Adelete", path);
  Dataspace space = make_dataspace({}, nullptr, path);
  Attribute attr(check(H5Acreate2(obj, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                       "H5Acreate2", path));
  check(H5Awrite(attr.get(), memory_type, value), "H5Awrite", path);
}

template <class T>
T read_scalar_attribute(hid_t obj, const std::string& name, hid_t memory_type, bool (*type_ok)(hid_t),
                        const char* expected, const std::string& path) {
  Attribute attr = open_attribute(obj, name, path);
  Datatype type(check(H5Aget_type(attr.get()), "H5Aget_type", path));
  Dataspace space(check(H5Aget_space(attr.get()), "H5Aget_space", path));
  if (!type_ok(type.get()) ||
      check(H5Sget_simple_extent_npoints(space.get()), "H5Sget_simple_extent_npoints", path) != 1)
    throw IoError(fmt::format("{}: attribute '{}' is not a single {}", path, name, expected));
  T value{};
  check(H5Aread(attr.get(), memory_type, &value), "H5Aread", path);
  return value;
}

bool is_integer_class(hid_t type) { return H5Tget_class(type) == H5T_INTEGER; }
bool is_float_class(hid_t type) { return H5Tget_class(type) == H5T_FLOAT; }
bool is_uint64(hid_t type) { return H5Tequal(type, H5T_STD_U64LE) > 0 || H5Tequal(type, H5T_STD_U64BE) > 0; }

Dataset write_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, hid_t file_type,
                    hid_t memory_type, const void* data, const std::string& path) {
  check_link_name(name, "dataset name", path);
  Dataspace space = make_dataspace(dims, nullptr, path);
  Dataset dataset(
      check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            "H5Dcreate2", path));
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count > 0) {
    if (data == nullptr) throw IoError(fmt::format("{}: no data given for dataset '{}'", path, name));
    check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite", path);
  }
  return dataset;
}

template <class T>
std::vector<T> read_array(hid_t loc, const std::string& name, hid_t memory_type, bool (*type_ok)(hid_t),
                          const char* expected, const std::string& path, std::vector<hsize_t>* dims_out) {
  Dataset dataset = open_dataset(loc, name, path);
  Datatype type(check(H5Dget_type(dataset.get()), "H5Dget_type", path));
  if (!type_ok(type.get()))
    throw IoError(fmt::format("{}: dataset '{}' is not of type {}", path, name, expected));
  Dataspace space(check(H5Dget_space(dataset.get()), "H5Dget_space", path));
  const int rank = check(H5Sget_simple_extent_ndims(space.get()), "H5Sget_simple_extent_ndims", path);
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0)
    check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), "H5Sget_simple_extent_dims", path);
  const hssize_t count =
      check(H5Sget_simple_extent_npoints(space.get()), "H5Sget_simple_extent_npoints", path);
  std::vector<T> values(static_cast<size_t>(count));
  if (count > 0)
    check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "H5Dread", path);
  if (dims_out != nullptr) *dims_out = std::move(dims);
  return values;
}

}  // namespace

void silence_hdf5_errors() {
  static std::once_flag once;
  std::call_once(once, [] {
    // No H5_term_library at exit: a file whose H5Fclose failed (a full disk: the close flushes)
    // stays registered in the library, and closing it again from the exit handler crashed
    // (SIGSEGV in H5F__close_cb). Every file is closed by its Handle before main returns; what
    // a failed close leaves behind the process's exit releases. Only possible before the library
    // is initialised: this is called before our first HDF5 call.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

void throw_hdf5_error(const char* call, const std::string& path) {
  std::string innermost;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_innermost, &innermost);
  H5Eclear2(H5E_DEFAULT);
  // HDF5's file-driver messages carry ctime()'s line break: the error is one line.
  for (char& c : innermost)
    if (c == '\n' || c == '\r') c = ' ';
  if (innermost.empty()) throw IoError(fmt::format("{}: {} failed", path, call));
  throw IoError(fmt::format("{}: {} failed: {}", path, call, innermost));
}

void check_link_name(const std::string& name, const std::string& what, const std::string& path) {
  if (name.empty() || name == "." || name.find('/') != std::string::npos ||
      name.find('\0') != std::string::npos)
    throw IoError(
        fmt::format("{}: {} '{}' is not a valid HDF5 name (empty, '.', or contains '/')", path, what, name));
}

Group create_group(hid_t loc, const std::string& name, const std::string& path) {
  check_link_name(name, "group name", path);
  return Group(
      check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2", path));
}

// Opens the object linked as `name` and checks it is of the wanted kind before handing it out.
template <class Object>
Object open_object(hid_t loc, const std::string& name, H5I_type_t kind, const char* what,
                   const std::string& path) {
  if (!link_exists(loc, name, path)) throw IoError(fmt::format("{}: {} '{}' is missing", path, what, name));
  Handle<H5Oclose> object(check(H5Oopen(loc, name.c_str(), H5P_DEFAULT), "H5Oopen", path));
  if (check(H5Iget_type(object.get()), "H5Iget_type", path) != kind)
    throw IoError(fmt::format("{}: '{}' is not a {}", path, name, what));
  return Object(object.release());
}

File create_file(const std::string& path, hid_t create_plist, hid_t access_plist) {
  silence_hdf5_errors();
  return File(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, create_plist, access_plist), "H5Fcreate", path));
}

File open_file(const std::string& path, hid_t access_plist) {
  silence_hdf5_errors();
  return File(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, access_plist), "H5Fopen", path));
}

Group open_group(hid_t loc, const std::string& name, const std::string& path) {
  return open_object<Group>(loc, name, H5I_GROUP, "group", path);
}

Dataset open_dataset(hid_t loc, const std::string& name, const std::string& path) {
  return open_object<Dataset>(loc, name, H5I_DATASET, "dataset", path);
}

bool link_exists(hid_t loc, const std::string& name, const std::string& path) {
  check_link_name(name, "name", path);
  return check(H5Lexists(loc, name.c_str(), H5P_DEFAULT), "H5Lexists", path) > 0;
}

std::vector<std::string> link_names(hid_t group, const std::string& path) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* client) -> herr_t {
    static_cast<std::vector<std::string>*>(client)->emplace_back(name);
    return 0;
  };
  hsize_t index = 0;
  check(H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, collect, &names), "H5Literate", path);
  std::sort(names.begin(), names.end());
  return names;
}

bool attribute_exists(hid_t obj, const std::string& name, const std::string& path) {
  return check(H5Aexists(obj, name.c_str()), "H5Aexists", path) > 0;
}

void write_string_attribute(hid_t obj, const std::string& name, const std::string& value,
                            const std::string& path) {
  check_no_nul(value, fmt::format("attribute '{}'", name), path);
  Datatype type = make_string_type(H5T_VARIABLE, path);
  const char* text = value.c_str();
  write_scalar_attribute(obj, name, type.get(), type.get(), &text, path);
}

void write_int64_attribute(hid_t obj, const std::string& name, int64_t value, const std::string& path) {
  write_scalar_attribute(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value, path);
}

void write_uint64_attribute(hid_t obj, const std::string& name, uint64_t value, const std::string& path) {
  write_scalar_attribute(obj, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value, path);
}

void write_double_attribute(hid_t obj, const std::string& name, double value, const std::string& path) {
  write_scalar_attribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, path);
}

std::string read_string_attribute(hid_t obj, const std::string& name, const std::string& path) {
  Attribute attr = open_attribute(obj, name, path);
  Datatype type(check(H5Aget_type(attr.get()), "H5Aget_type", path));
  Dataspace space(check(H5Aget_space(attr.get()), "H5Aget_space", path));
  if (check(H5Sget_simple_extent_npoints(space.get()), "H5Sget_simple_extent_npoints", path) != 1)
    throw IoError(fmt::format("{}: attribute '{}' is not a single string", path, name));
  const std::string what = fmt::format("attribute '{}'", name);
  if (check(H5Tget_class(type.get()), "H5Tget_class", path) == H5T_STRING &&
      check(H5Tis_variable_str(type.get()), "H5Tis_variable_str", path) > 0) {
    Datatype memory = make_string_type(H5T_VARIABLE, path);
    char* text = nullptr;
    check(H5Aread(attr.get(), memory.get(), &text), "H5Aread", path);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  return read_fixed_string(type.get(), what, "H5Aread", path,
                           [&](hid_t memory, char* buffer) { return H5Aread(attr.get(), memory, buffer); });
}

int64_t read_int64_attribute(hid_t obj, const std::string& name, const std::string& path) {
  return read_scalar_attribute<int64_t>(obj, name, H5T_NATIVE_INT64, is_integer_class, "integer", path);
}

uint64_t read_uint64_attribute(hid_t obj, const std::string& name, const std::string& path) {
  return read_scalar_attribute<uint64_t>(obj, name, H5T_NATIVE_UINT64, is_uint64, "unsigned 64-bit integer",
                                         path);
}

double read_double_attribute(hid_t obj, const std::string& name, const std::string& path) {
  return read_scalar_attribute<double>(obj, name, H5T_NATIVE_DOUBLE, is_float_class, "float", path);
}

void write_string_dataset(hid_t loc, const std::string& name, const std::string& text,
                          const std::string& path) {
  check_link_name(name, "dataset name", path);
  check_no_nul(text, fmt::format("text '{}'", name), path);
  Datatype type = make_string_type(text.size() + 1, path);
  Dataspace space = make_dataspace({}, nullptr, path);
  Dataset dataset(
      check(H5Dcreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            "H5Dcreate2", path));
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.c_str()), "H5Dwrite", path);
}

std::string read_string_dataset(hid_t loc, const std::string& name, const std::string& path) {
  Dataset dataset = open_dataset(loc, name, path);
  Datatype type(check(H5Dget_type(dataset.get()), "H5Dget_type", path));
  if (check(H5Tget_class(type.get()), "H5Tget_class", path) != H5T_STRING)
    throw IoError(fmt::format("{}: dataset '{}' is not a string", path, name));
  Dataspace space(check(H5Dget_space(dataset.get()), "H5Dget_space", path));
  if (check(H5Sget_simple_extent_type(space.get()), "H5Sget_simple_extent_type", path) != H5S_SCALAR)
    throw IoError(fmt::format("{}: dataset '{}' is not a single string", path, name));
  return read_fixed_string(type.get(), fmt::format("dataset '{}'", name), "H5Dread", path,
                           [&](hid_t memory, char* buffer) {
                             return H5Dread(dataset.get(), memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
                           });
}

Dataset write_double_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                           const double* data, const std::string& path) {
  return write_array(loc, name, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, path);
}

Dataset write_int64_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                          const int64_t* data, const std::string& path) {
  return write_array(loc, name, dims, H5T_STD_I64LE, H5T_NATIVE_INT64, data, path);
}

Dataset write_string_array(hid_t loc, const std::string& name, const std::vector<std::string>& values,
                           const std::string& path) {
  Datatype type = make_string_type(H5T_VARIABLE, path);
  std::vector<const char*> text;
  for (const std::string& v : values) text.push_back(v.c_str());
  return write_array(loc, name, {static_cast<hsize_t>(values.size())}, type.get(), type.get(), text.data(), path);
}

std::vector<double> read_double_array(hid_t loc, const std::string& name, const std::string& path,
                                      std::vector<hsize_t>* dims) {
  return read_array<double>(loc, name, H5T_NATIVE_DOUBLE, is_ieee_double, "64-bit IEEE float", path, dims);
}

std::vector<int64_t> read_int64_array(hid_t loc, const std::string& name, const std::string& path,
                                      std::vector<hsize_t>* dims) {
  return read_array<int64_t>(loc, name, H5T_NATIVE_INT64, is_int64, "64-bit signed integer", path, dims);
}

ExtendibleDataset::ExtendibleDataset(hid_t loc, const std::string& name, Element element, hsize_t row_width,
                                     const std::string& path)
    : element_(element), row_width_(row_width), path_(path) {
  check_link_name(name, "dataset name", path);
  const hsize_t width = std::max<hsize_t>(row_width, 1);
  const hsize_t chunk_rows = std::max<hsize_t>(kChunkElements / width, 1);
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{chunk_rows};
  if (row_width > 0) {
    dims.push_back(row_width);
    max_dims.push_back(row_width);
    chunk.push_back(row_width);
  }
  Dataspace space = make_dataspace(dims, &max_dims, path);
  PropertyList create(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate", path));
  check(H5Pset_chunk(create.get(), static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk", path);
  const hid_t file_type = element == Element::Double ? H5T_IEEE_F64LE : H5T_STD_I64LE;
  dataset_ = Dataset(
      check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, create.get(), H5P_DEFAULT),
            "H5Dcreate2", path));
}

void ExtendibleDataset::append(const void* rows, hsize_t n_rows) {
  if (!dataset_) throw IoError(fmt::format("{}: append to a closed dataset", path_));
  if (n_rows == 0) return;
  const hid_t memory_type = element_ == Element::Double ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  std::vector<hsize_t> extent{rows_ + n_rows}, start{rows_}, count{n_rows};
  if (row_width_ > 0) {
    extent.push_back(row_width_);
    start.push_back(0);
    count.push_back(row_width_);
  }
  check(H5Dset_extent(dataset_.get(), extent.data()), "H5Dset_extent", path_);
  Dataspace file_space(check(H5Dget_space(dataset_.get()), "H5Dget_space", path_));
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "H5Sselect_hyperslab", path_);
  Dataspace memory_space = make_dataspace(count, nullptr, path_);
  check(H5Dwrite(dataset_.get(), memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, rows),
        "H5Dwrite", path_);
  rows_ += n_rows;
}

}  // namespace sievedem::io
