#pragma once
// A thin RAII layer over the HDF5 C API (Debian's HDF5 1.10, H5_USE_110_API). Every identifier is
// owned by a Handle that closes it with the matching H5*close; every failing call throws IoError
// naming the operation, the object, the file and HDF5's own most specific message. The library's
// automatic error printing is switched off the first time a file is opened or created.
//
// Strings are written as variable-length UTF-8 (h5py reads attributes as str, datasets as bytes:
// use .asstr()). Numeric datasets are native double or int64.

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/errors.hpp"

namespace dati::io::h5 {

/// Owns one HDF5 identifier (file, group, dataset, dataspace, datatype, attribute, property list).
class Handle {
 public:
  Handle() = default;
  /// Takes ownership of `id`; throws IoError("cannot <what>: ...") if id is negative.
  Handle(hid_t id, const std::string& what);
  ~Handle();
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; throws IoError if HDF5 reports a failure (for a file: the final write).
  void close();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// HDF5's most specific message for the last failed call (empty if none).
std::string last_error();
/// Throws IoError("cannot <what>: <last_error()>") when status < 0.
void check(herr_t status, const std::string& what);

/// The HDF5 library version, "1.10.8".
std::string library_version();

/// Creates (truncating) or opens a file.
Handle create_file(const std::string& path);
Handle open_file(const std::string& path, bool writable = false);
/// Writes every buffer of the file to disk (H5Fflush, global scope).
void flush(hid_t object);
/// The name of the file an object lives in, for messages.
std::string file_name(hid_t object);

Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
Handle open_dataset(hid_t parent, const std::string& name);
bool exists(hid_t parent, const std::string& path);
/// A second name for an object (H5MD shares step and time between observables this way).
void hard_link(hid_t object, hid_t new_parent, const std::string& new_name);

// Attributes: created, or overwritten in place when they exist with the same type and shape.
void set_attribute(hid_t object, const std::string& name, const std::string& value);
void set_attribute(hid_t object, const std::string& name, const char* value);
void set_attribute(hid_t object, const std::string& name, double value);
void set_attribute(hid_t object, const std::string& name, std::int64_t value);
void set_attribute(hid_t object, const std::string& name, std::span<const std::int64_t> values);
void set_attribute(hid_t object, const std::string& name, const std::vector<std::string>& values);
std::string string_attribute(hid_t object, const std::string& name);
double double_attribute(hid_t object, const std::string& name);
std::int64_t int_attribute(hid_t object, const std::string& name);
bool has_attribute(hid_t object, const std::string& name);

/// A scalar text dataset (long texts belong in datasets, not attributes).
void write_text(hid_t parent, const std::string& name, const std::string& text);
std::string read_text(hid_t parent, const std::string& name);

/// A 1-D double dataset written at once (chunked, shuffle + deflate + fletcher32 when not empty),
/// with a `unit` attribute when unit is not empty. Returns the open dataset.
Handle write_vector(hid_t parent, const std::string& name, std::span<const double> values,
                    const std::string& unit);
/// The whole of a 1-D or 2-D double dataset, row-major; `shape` receives its dimensions.
std::vector<double> read_doubles(hid_t parent, const std::string& name,
                                 std::vector<hsize_t>* shape = nullptr);
std::vector<std::int64_t> read_int64s(hid_t parent, const std::string& name);

/// Makes `scale` a dimension scale named `name` and attaches it to dimension `dim` of each dataset.
void attach_scale(hid_t scale, const std::string& name, std::span<const hid_t> datasets, unsigned dim);

/// An extendible dataset of rows of `width` values, chunked by `chunk_rows` rows, shuffle +
/// deflate + fletcher32. Rows are appended in whole batches. Shape::ByWidth: 1-D when width == 1,
/// else rows x width; Shape::Table: rows x width always (a per-wheel series of a one-wheel train is
/// rows x 1, so that its second dimension carries the wheel scale).
class AppendableDataset {
 public:
  enum class Type { Double, Int64 };
  enum class Shape { ByWidth, Table };
  AppendableDataset() = default;
  AppendableDataset(hid_t parent, const std::string& name, Type type, std::size_t width,
                    std::size_t chunk_rows, Shape shape = Shape::ByWidth);

  /// Appends `rows` rows from `data` (rows * width values, row-major, of the dataset's type).
  void append(const void* data, std::size_t rows);
  std::size_t rows() const { return rows_; }
  std::size_t width() const { return width_; }
  hid_t id() const { return dataset_.get(); }

 private:
  Handle dataset_;
  Type type_ = Type::Double;
  std::size_t width_ = 1;
  int rank_ = 1;
  std::size_t rows_ = 0;
  std::string name_;
};

}  // namespace dati::io::h5
