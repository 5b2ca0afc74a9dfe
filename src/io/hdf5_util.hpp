// RAII over the HDF5 C API (serial build, 1.10): one handle type per kind of identifier, one status
// checker that throws IoError naming the call and the file, and the few typed reads and writes the run
// file and the checkpoint share. HDF5's automatic error printing is switched off the first time any
// of these is used, so each error is reported once, by the IoError.
//
// The library is not thread-safe (Debian's serial build): use these from one thread at a time.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sievedem::io {

// Every failure of the io layer: HDF5 call failures, unreadable or foreign files, misuse (wrong row
// size, unknown name). The message names the file and what is wrong.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Switches off HDF5's automatic error printing (H5Eset_auto2), once per process, and (when it comes
// before any other HDF5 call, as in the sievedem command) HDF5's exit handler (H5dont_atexit): files are
// closed by their handles, never from atexit, where a file a full disk kept from closing crashed.
void silence_hdf5_errors();

// Throws IoError "<path>: <call> failed: <HDF5's innermost error messages>", clearing HDF5's error stack.
[[noreturn]] void throw_hdf5_error(const char* call, const std::string& path);

// The one status checker: HDF5 calls report failure by a negative hid_t, herr_t, htri_t or ssize_t.
// Returns the status unchanged otherwise (an identifier, or 0/1 for an htri_t).
template <class Status>
Status check(Status status, const char* call, const std::string& path) {
  if (status < 0) throw_hdf5_error(call, path);
  return status;
}

// Owns one HDF5 identifier and closes it with Close (H5Fclose, H5Dclose, ...) when destroyed.
template <herr_t (*Close)(hid_t)>
class Handle {
 public:
  Handle() = default;
  // Takes ownership of id, which must be valid: pass it through check() first.
  explicit Handle(hid_t id) : id_(id) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  ~Handle() { reset(); }

  hid_t get() const { return id_; }
  // Gives up ownership: the caller closes the identifier.
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }
  explicit operator bool() const { return id_ >= 0; }

  // Closes now and reports a failure (a destructor cannot): used for files, where closing writes.
  void close(const char* call, const std::string& path) {
    const hid_t id = std::exchange(id_, H5I_INVALID_HID);
    if (id >= 0) check(Close(id), call, path);
  }

 private:
  // The error path: closes and swallows a failure (the error that brought us here is being reported).
  // A file whose close failed stays registered in HDF5 and is never touched again (H5dont_atexit).
  void reset() noexcept {
    if (id_ >= 0) {
      Close(id_);
      H5Eclear2(H5E_DEFAULT);
    }
    id_ = H5I_INVALID_HID;
  }
  hid_t id_ = H5I_INVALID_HID;
};

using File = Handle<H5Fclose>;
using Group = Handle<H5Gclose>;
using Dataset = Handle<H5Dclose>;
using Dataspace = Handle<H5Sclose>;
using Attribute = Handle<H5Aclose>;
using Datatype = Handle<H5Tclose>;
using PropertyList = Handle<H5Pclose>;

// H5Fcreate (truncating) and read-only H5Fopen; both silence HDF5's error printing first.
File create_file(const std::string& path, hid_t create_plist = H5P_DEFAULT, hid_t access_plist = H5P_DEFAULT);
File open_file(const std::string& path, hid_t access_plist = H5P_DEFAULT);

// A link name we create: not empty, no '/', not "." (HDF5 would read these as paths).
void check_link_name(const std::string& name, const std::string& what, const std::string& path);

Group create_group(hid_t loc, const std::string& name, const std::string& path);
Group open_group(hid_t loc, const std::string& name, const std::string& path);
Dataset open_dataset(hid_t loc, const std::string& name, const std::string& path);
bool link_exists(hid_t loc, const std::string& name, const std::string& path);
// Names of the links directly in a group, in byte order.
std::vector<std::string> link_names(hid_t group, const std::string& path);

// Whether obj has an attribute of that name.
bool attribute_exists(hid_t obj, const std::string& name, const std::string& path);
// Attributes on any object. Strings are written variable-length UTF-8 (h5py reads them as str) and read
// in either form.
void write_string_attribute(hid_t obj, const std::string& name, const std::string& value,
                            const std::string& path);
void write_int64_attribute(hid_t obj, const std::string& name, int64_t value, const std::string& path);
void write_uint64_attribute(hid_t obj, const std::string& name, uint64_t value, const std::string& path);
void write_double_attribute(hid_t obj, const std::string& name, double value, const std::string& path);
// Reads throw IoError if the attribute is missing or not of the expected class (string, integer, float).
std::string read_string_attribute(hid_t obj, const std::string& name, const std::string& path);
int64_t read_int64_attribute(hid_t obj, const std::string& name, const std::string& path);
uint64_t read_uint64_attribute(hid_t obj, const std::string& name, const std::string& path);
double read_double_attribute(hid_t obj, const std::string& name, const std::string& path);

// A scalar string dataset (fixed-length, UTF-8). The text may not contain NUL characters.
void write_string_dataset(hid_t loc, const std::string& name, const std::string& text,
                          const std::string& path);
std::string read_string_dataset(hid_t loc, const std::string& name, const std::string& path);

// A fixed-size dataset of IEEE 64-bit doubles or 64-bit signed integers with the given dimensions
// (row-major data of prod(dims) elements; an empty dims vector makes a scalar dataset). Doubles are
// stored as H5T_IEEE_F64LE, integers as H5T_STD_I64LE, so values round-trip bit for bit.
Dataset write_double_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                           const double* data, const std::string& path);
Dataset write_int64_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                          const int64_t* data, const std::string& path);

// A 1-D dataset of variable-length UTF-8 strings, one element per value (h5py reads them as str;
// each is stored up to its first NUL, as C strings are).
Dataset write_string_array(hid_t loc, const std::string& name, const std::vector<std::string>& values,
                           const std::string& path);

// Whole-dataset reads that first check the stored type (64-bit IEEE float, 64-bit signed integer) and
// return the dimensions (empty for a scalar). Any other type throws IoError.
std::vector<double> read_double_array(hid_t loc, const std::string& name, const std::string& path,
                                      std::vector<hsize_t>* dims = nullptr);
std::vector<int64_t> read_int64_array(hid_t loc, const std::string& name, const std::string& path,
                                      std::vector<hsize_t>* dims = nullptr);

// A chunked dataset that grows along its first dimension: rank 1 (row_width 0) or rank 2
// (n_rows × row_width). It starts with 0 rows.
class ExtendibleDataset {
 public:
  enum class Element { Double, Int64 };

  ExtendibleDataset() = default;
  ExtendibleDataset(hid_t loc, const std::string& name, Element element, hsize_t row_width,
                    const std::string& path);

  // Appends n_rows rows of (row_width, or 1) elements each, of this dataset's element type.
  void append(const void* rows, hsize_t n_rows);
  hsize_t rows() const { return rows_; }
  hid_t id() const { return dataset_.get(); }
  void close() { dataset_.close("H5Dclose", path_); }

 private:
  Dataset dataset_;
  Element element_ = Element::Double;
  hsize_t row_width_ = 0;
  hsize_t rows_ = 0;
  std::string path_;
};

}  // namespace sievedem::io
