#pragma once
// A thin RAII layer over the HDF5 C API (Debian's HDF5 1.10, H5_USE_110_API). Every identifier is
// owned by a Handle that closes it with the matching H5*close; every failing call throws IoError
// naming the operation, the object, the file and HDF5's own most specific message. The library's
// automatic error printing is switched off the first time a file is opened or created.
//
// Strings are written as variable-length UTF-8 (h5py reads attributes as str, datasets as bytes:
// use .asstr()). Numeric datasets are native double or int64.
//
// Reading never trusts the file: every reader below checks, before it copies anything, the type
// class (a string, a float, an integer as asked; no silent conversion between them), the dataspace
// (scalar or simple, the rank asked for, an element count that fits in 64 bits), the number of
// elements (one for a single value) and the stored size (an attribute holds count x type size
// bytes; a dataset stores at least its logical size / kMaxCompression, and no more than the file
// holds), and throws IoError "HDF5: <object> in <file>: <what is wrong>" otherwise. So a damaged or
// foreign file is one IoError, never an overrun buffer or a huge allocation.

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

/// The largest ratio of logical to stored bytes a dataset may have (deflate's limit is about 1032:1,
/// fletcher32 and the chunk index add bytes); a dataset beyond it (plus kUnstoredBytes, for
/// datasets never written, read as fill values) is refused as damaged.
inline constexpr std::uint64_t kMaxCompression = 2048;
inline constexpr std::uint64_t kUnstoredBytes = std::uint64_t{16} << 20;

/// HDF5's most specific message for the last failed call (empty if none).
std::string last_error();
/// Throws IoError("cannot <what>: <last_error()>") when status < 0.
void check(herr_t status, const std::string& what);
/// check() with the description made only when the call failed: `describe()` returns it (it may ask
/// HDF5 for the file's name, which costs more than the calls it describes once a chunk of steps).
/// `status`: an herr_t, an htri_t or an hid_t (negative: failed), taken whole.
template <class Describe>
void check_lazily(std::int64_t status, const Describe& describe) {
  if (status >= 0) return;
  const std::string error = last_error();  // before describe() calls HDF5, which clears the stack
  throw IoError("HDF5: cannot " + describe() + ": " + error);
}

/// The HDF5 library version, "1.10.8".
std::string library_version();

/// Creates (truncating) or opens a file. Files are created with the HDF5 1.8 format as the lowest
/// bound (H5Pset_libver_bounds(V18, LATEST)): superblock version 2 and version 2 object headers,
/// both carrying checksums that HDF5 verifies when it reads them, so that damaged metadata is an
/// error ("incorrect metadata checksum") rather than garbage handed to the decoder. Groups, datasets
/// and the file keep their links and attributes in the object header (compact storage, up to 4096),
/// under that checksum, instead of fractal heaps whose blocks HDF5 1.10 does not checksum.
Handle create_file(const std::string& path);
/// A read-only open first checks the file's global heap collections (check_global_heaps).
Handle open_file(const std::string& path, bool writable = false);
/// HDF5 1.10 keeps variable-length strings in global heap collections, which carry no checksum and
/// whose object sizes its decoder trusts (a damaged size overruns a buffer inside the library).
/// This finds every collection (signature "GCOL", version 1) by scanning the file and checks that
/// it lies within the file and that its objects tile it in increasing index order, the free space
/// last; throws IoError naming the path and the byte offset otherwise. Cost: one read of the file.
void check_global_heaps(const std::string& path);
/// Whether `path` starts with an HDF5 signature (at 0, 512, 1024, ...): false for an empty or a text
/// file; throws IoError naming the path when it cannot be read.
bool is_hdf5(const std::string& path);
/// Writes every buffer of the file to disk (H5Fflush, global scope).
void flush(hid_t object);
/// The name of the file an object lives in, for messages.
std::string file_name(hid_t object);

/// `track_order`: the group remembers the order its links were made in (h5py lists them so).
/// expected_links > 0: the header is sized for that many links (at most the compact limit) up front.
Handle create_group(hid_t parent, const std::string& name, bool track_order = false,
                    unsigned expected_links = 0);
Handle open_group(hid_t parent, const std::string& name);
Handle open_dataset(hid_t parent, const std::string& name);
/// Whether every component of `path` exists; throws IoError when HDF5 cannot tell (damaged file).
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
/// A single value: a scalar attribute or one of one element, of class string, float (converted to
/// double) or integer (converted to int64) respectively; anything else is an IoError.
std::string string_attribute(hid_t object, const std::string& name);
double double_attribute(hid_t object, const std::string& name);
std::int64_t int_attribute(hid_t object, const std::string& name);
bool has_attribute(hid_t object, const std::string& name);

/// A scalar text dataset (long texts belong in datasets, not attributes). read_text accepts a string
/// dataset of one element, fixed or variable length.
void write_text(hid_t parent, const std::string& name, const std::string& text);
std::string read_text(hid_t parent, const std::string& name);

/// The dimensions of a dataspace (empty for a scalar one). Throws IoError "<what>: ..." for a null
/// dataspace, an unreadable one, or one whose element count does not fit in 64 bits.
std::vector<hsize_t> dimensions(hid_t space, const std::string& what);
/// The number of elements of checked dimensions (1 for a scalar).
std::uint64_t element_count(const std::vector<hsize_t>& dims);
/// Throws IoError unless the attribute's stored bytes are its element count times its type's size.
void check_attribute_size(hid_t attribute, const std::string& what);
/// Throws IoError unless the dataset's stored bytes (H5Dget_storage_size) are at most the file's
/// size and at least its logical size less kUnstoredBytes, over kMaxCompression.
void check_dataset_size(hid_t dataset, const std::string& what);
/// Every string of a string attribute (attribute = true) or dataset, fixed or variable length,
/// row-major, after the checks above; IoError when it is not of class string.
std::vector<std::string> read_strings(hid_t object, bool attribute, const std::string& what);

/// A 1-D double dataset written at once (chunked, shuffle + deflate + fletcher32 when not empty),
/// with a `unit` attribute when unit is not empty. Returns the open dataset.
Handle write_vector(hid_t parent, const std::string& name, std::span<const double> values,
                    const std::string& unit);
/// A 1-D int64 dataset, and a 1-D dataset of variable-length UTF-8 strings, written at once (filtered
/// as write_vector).
Handle write_int64_vector(hid_t parent, const std::string& name, std::span<const std::int64_t> values);
Handle write_string_vector(hid_t parent, const std::string& name, const std::vector<std::string>& values);
/// A 1-D int8 dataset (flags), written at once (filtered as write_vector); read back by read_int64s.
Handle write_int8_vector(hid_t parent, const std::string& name, std::span<const std::int8_t> values);
/// A double dataset of dimensions `dims` (rank >= 1; values row-major, as many as the dimensions
/// hold, else IoError), written at once (filtered as write_vector), with a `unit` attribute when unit
/// is not empty.
Handle write_double_array(hid_t parent, const std::string& name, std::span<const double> values,
                          std::span<const hsize_t> dims, const std::string& unit);
/// The whole of a float dataset of rank `rank` as doubles, row-major (IoError for another rank);
/// `shape` receives its dimensions.
std::vector<double> read_double_array(hid_t parent, const std::string& name, int rank,
                                      std::vector<hsize_t>* shape);
/// The whole of a 1-D or 2-D float dataset as doubles, row-major; `shape` receives its dimensions.
std::vector<double> read_doubles(hid_t parent, const std::string& name,
                                 std::vector<hsize_t>* shape = nullptr);
/// The whole of a 1-D float dataset (IoError for any other rank).
std::vector<double> read_vector(hid_t parent, const std::string& name);
/// The whole of a 1-D or 2-D integer dataset as int64, row-major.
std::vector<std::int64_t> read_int64s(hid_t parent, const std::string& name);

/// Makes `scale` a dimension scale named `name` and attaches it to dimension `dim` of each dataset.
void attach_scale(hid_t scale, const std::string& name, std::span<const hid_t> datasets, unsigned dim);

/// HDF5's Fletcher-32 checksum of `bytes` bytes (H5_checksum_fletcher32: big-endian 16-bit words,
/// sums folded every 360 words), the value the fletcher32 filter stores little-endian after a chunk.
std::uint32_t fletcher32(const void* data, std::size_t bytes);

/// An extendible dataset of rows of `width` values, chunked by `chunk_rows` rows, fletcher32, and
/// shuffle + deflate at `deflate_level` (1..9) unless it is 0. Rows are appended in whole batches.
/// Without deflate (and chunks of up to 1 MiB), an append's chunks go to the file as they are, their
/// checksum computed here (H5Dwrite_chunk: no copy through the chunk cache), the last one padded
/// with zeros; only rows that continue a chunk already stored go through H5Dwrite (which reads it
/// back and writes it again). The data read back is the same either way.
/// Shape::ByWidth: 1-D when width == 1, else rows x width; Shape::Table: rows x width always (a per-wheel
/// series of a one-wheel train is rows x 1, so that its second dimension carries the wheel scale).
class AppendableDataset {
 public:
  enum class Type { Double, Int64 };
  enum class Shape { ByWidth, Table };
  AppendableDataset() = default;
  AppendableDataset(hid_t parent, const std::string& name, Type type, std::size_t width,
                    std::size_t chunk_rows, int deflate_level, Shape shape = Shape::ByWidth);

  /// Appends `rows` rows from `data` (rows * width values, row-major, of the dataset's type).
  void append(const void* data, std::size_t rows);
  std::size_t rows() const { return rows_; }
  std::size_t width() const { return width_; }
  hid_t id() const { return dataset_.get(); }

 private:
  /// Rows [first, first + rows) from data through H5Dwrite.
  void write_rows(const unsigned char* data, std::size_t first, std::size_t rows);
  /// The chunk from row `first` (a chunk's first row): `rows` rows from data, zeros after them,
  /// checksummed, through H5Dwrite_chunk.
  void write_chunk(const unsigned char* data, std::size_t first, std::size_t rows);

  Handle dataset_;
  Type type_ = Type::Double;
  std::size_t width_ = 1;
  int rank_ = 1;
  std::size_t rows_ = 0;
  std::size_t chunk_rows_ = 1;
  bool direct_ = false;                 ///< whole chunks through write_chunk
  std::vector<unsigned char> staging_;  ///< one chunk and its checksum (direct_)
  std::string name_;
};

}  // namespace dati::io::h5
