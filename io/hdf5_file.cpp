#include "io/hdf5_file.hpp"

#include <hdf5_hl.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <utility>

namespace dati::io::h5 {
namespace {

/// Variable-length UTF-8 string type.
Handle string_type() {
  Handle type(H5Tcopy(H5T_C_S1), "copy the string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), "make the string type variable-length");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "make the string type UTF-8");
  return type;
}

/// Links and attributes stay in the object header (compact storage) up to this many: the header's
/// checksum then covers them, where dense storage would put them in fractal heap blocks that HDF5
/// 1.10 does not checksum (and whose damage crashes it).
constexpr unsigned kMaxCompact = 4096;

/// Keeps attributes compact on an object creation property list (group, dataset or file).
void keep_attributes_compact(hid_t plist) {
  check(H5Pset_attr_phase_change(plist, kMaxCompact, kMaxCompact - 1), "keep attributes compact");
}

herr_t first_message(unsigned /*n*/, const H5E_error2_t* error, void* data) {
  auto* message = static_cast<std::string*>(data);
  if (message->empty() && error && error->desc) *message = error->desc;
  return 0;
}

void silence_library() {
  // Errors are reported by exceptions, not printed by the library (idempotent, so no state kept).
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string where(hid_t object, const std::string& name) {
  const std::string file = file_name(object);
  return name + (file.empty() ? "" : " in " + file);
}

/// Opens an attribute for writing: the existing one if it has the given type class and a
/// compatible shape, else a new one (an existing one of another kind is replaced).
Handle writable_attribute(hid_t object, const std::string& name, hid_t type, hid_t space) {
  const htri_t found = H5Aexists(object, name.c_str());
  check(found, "look up attribute " + where(object, name));
  if (found > 0) {
    Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open attribute " + where(object, name));
    Handle old_type(H5Aget_type(attribute.get()), "read the type of attribute " + name);
    Handle old_space(H5Aget_space(attribute.get()), "read the shape of attribute " + name);
    const bool same_class = H5Tget_class(old_type.get()) == H5Tget_class(type);
    const bool same_size = H5Tis_variable_str(old_type.get()) == H5Tis_variable_str(type) &&
                           (H5Tis_variable_str(type) > 0 || H5Tget_size(old_type.get()) == H5Tget_size(type));
    const bool same_shape =
        H5Sget_simple_extent_npoints(old_space.get()) == H5Sget_simple_extent_npoints(space);
    if (same_class && same_size && same_shape) return attribute;
    attribute.close();
    check(H5Adelete(object, name.c_str()), "replace attribute " + where(object, name));
  }
  return Handle(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                "create attribute " + where(object, name));
}

template <class T>
void set_numeric_attribute(hid_t object, const std::string& name, hid_t type, std::span<const T> values,
                           bool scalar) {
  const hsize_t count = values.size();
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), "create a dataspace");
  Handle attribute = writable_attribute(object, name, type, space.get());
  check(H5Awrite(attribute.get(), type, values.data()), "write attribute " + where(object, name));
}

Handle create_filtered_plist(int rank, const hsize_t* chunk) {
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), "create a dataset property list");
  check(H5Pset_chunk(plist.get(), rank, chunk), "set the chunk size");
  check(H5Pset_shuffle(plist.get()), "set the shuffle filter");
  // Level 1: on dati's time series level 4 saves about 1 % more space for ~20 % more time, and
  // deflate is most of the cost of writing (measured: docs/results-format.md).
  check(H5Pset_deflate(plist.get(), 1), "set the deflate filter");
  check(H5Pset_fletcher32(plist.get()), "set the fletcher32 checksum");
  keep_attributes_compact(plist.get());
  return plist;
}

}  // namespace

Handle::Handle(hid_t id, const std::string& what) : id_(id) {
  if (id_ < 0) throw IoError("HDF5: cannot " + what + ": " + last_error());
}

Handle::~Handle() {
  if (id_ >= 0) {
    // Destruction must not throw; a failure to close a file is reported by an explicit close().
    switch (H5Iget_type(id_)) {
      case H5I_FILE:
        H5Fclose(id_);
        break;
      case H5I_GROUP:
        H5Gclose(id_);
        break;
      case H5I_DATASET:
        H5Dclose(id_);
        break;
      case H5I_DATASPACE:
        H5Sclose(id_);
        break;
      case H5I_DATATYPE:
        H5Tclose(id_);
        break;
      case H5I_ATTR:
        H5Aclose(id_);
        break;
      case H5I_GENPROP_LST:
        H5Pclose(id_);
        break;
      default:
        break;
    }
  }
}

Handle::Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    Handle old(std::move(*this));  // closes the current id at the end of this scope
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
  }
  return *this;
}

void Handle::close() {
  if (id_ < 0) return;
  const hid_t id = std::exchange(id_, H5I_INVALID_HID);
  herr_t status = 0;
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      status = H5Fclose(id);
      break;
    case H5I_GROUP:
      status = H5Gclose(id);
      break;
    case H5I_DATASET:
      status = H5Dclose(id);
      break;
    case H5I_DATASPACE:
      status = H5Sclose(id);
      break;
    case H5I_DATATYPE:
      status = H5Tclose(id);
      break;
    case H5I_ATTR:
      status = H5Aclose(id);
      break;
    case H5I_GENPROP_LST:
      status = H5Pclose(id);
      break;
    default:
      status = -1;
      break;
  }
  check(status, "close an HDF5 object");
}

std::string last_error() {
  std::string message;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, first_message, &message);
  if (message.empty()) return "unknown HDF5 error";
  // A failed write(2) comes as "file write failed: time = ..., filename = ..., errno = 27, error
  // message = 'File too large', buf = ...": keep the operation and the system's message.
  const std::string system_tag = "error message = '";
  const std::size_t system = message.find(system_tag);
  const std::size_t details = message.find(": time = ");
  if (system != std::string::npos && details != std::string::npos) {
    const std::size_t begin = system + system_tag.size();
    const std::size_t end = message.find('\'', begin);
    return message.substr(0, details) + ": " + message.substr(begin, end - begin);
  }
  std::replace(message.begin(), message.end(), '\n', ' ');
  return message;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw IoError("HDF5: cannot " + what + ": " + last_error());
}

std::string library_version() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

Handle create_file(const std::string& path) {
  silence_library();
  Handle access(H5Pcreate(H5P_FILE_ACCESS), "create a file access property list");
  check(H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST),
        "ask for checksummed metadata (HDF5 1.8 format or later)");
  Handle creation(H5Pcreate(H5P_FILE_CREATE), "create a file creation property list");
  keep_attributes_compact(creation.get());
  check(H5Pset_link_phase_change(creation.get(), kMaxCompact, kMaxCompact - 1), "keep links compact");
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation.get(), access.get()), "create file " + path);
}

namespace {

/// Reads global heap collections (HDF5 file format 1.x, "GCOL" version 1) straight from the file.
class HeapReader {
 public:
  HeapReader(const std::string& path, std::string prefix)
      : prefix_(std::move(prefix)), file_(std::fopen(path.c_str(), "rb"), std::fclose) {
    if (!file_) return;
    std::fseek(file_.get(), 0, SEEK_END);
    const long end = std::ftell(file_.get());
    size_ = end > 0 ? static_cast<std::uint64_t>(end) : 0;
  }
  bool open() const { return file_ != nullptr; }
  std::uint64_t size() const { return size_; }

  bool read_at(std::uint64_t offset, unsigned char* buffer, std::size_t size) {
    return offset <= size_ && size <= size_ - offset &&
           std::fseek(file_.get(), static_cast<long>(offset), SEEK_SET) == 0 &&
           std::fread(buffer, 1, size, file_.get()) == size;
  }

  [[noreturn]] void damaged(std::uint64_t at, const std::string& why) const {
    throw IoError(prefix_ + "damaged global heap (variable-length strings) at byte " + std::to_string(at) +
                  ": " + why);
  }

  static std::uint64_t little(const unsigned char* p, int bytes) {
    std::uint64_t value = 0;
    for (int i = bytes - 1; i >= 0; --i) value = (value << 8) | p[i];
    return value;
  }

  /// The objects (index -> size in bytes) of the collection at `at`, after checking that they tile it
  /// (HDF5 compacts a collection on every removal) in increasing index order, the free space
  /// (index 0) last and to its end.
  const std::map<std::uint64_t, std::uint64_t>& collection(std::uint64_t at) {
    const auto known = collections_.find(at);
    if (known != collections_.end()) return known->second;
    constexpr std::size_t kHeader = 16;  // signature, version, reserved, collection size (8 bytes)
    unsigned char header[kHeader];
    if (!read_at(at, header, kHeader)) damaged(at, "no collection there");
    if (std::memcmp(header, "GCOL\1\0\0\0", 8) != 0) damaged(at, "no collection signature");
    const std::uint64_t size = little(header + 8, 8);
    if (size < kHeader + 16 || size > size_ - at)
      damaged(at, "collection size " + std::to_string(size) + " beyond the file");
    std::vector<unsigned char> heap(static_cast<std::size_t>(size));
    if (!read_at(at, heap.data(), heap.size())) damaged(at, "cut short");
    std::map<std::uint64_t, std::uint64_t> objects;
    std::uint64_t q = kHeader;
    std::uint64_t last_index = 0;
    while (q + 16 <= size) {
      const std::uint64_t index = little(heap.data() + q, 2);
      const std::uint64_t object = little(heap.data() + q + 8, 8);
      if (index == 0) {
        if (object != size - q) damaged(at, "free space of " + std::to_string(object) + " bytes");
        q = size;
        break;
      }
      if (index <= last_index) damaged(at, "object index " + std::to_string(index) + " out of order");
      if (object > size - q - 16 || (object + 7) / 8 * 8 > size - q - 16)
        damaged(at, "object " + std::to_string(index) + " of " + std::to_string(object) + " bytes");
      objects[index] = object;
      last_index = index;
      q += 16 + (object + 7) / 8 * 8;
    }
    if (q > size) damaged(at, "objects beyond the collection");
    return collections_[at] = std::move(objects);
  }

 private:
  std::string prefix_;  ///< of every message: "HDF5: cannot open file <path>: " or "HDF5: <path>: "
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
  std::uint64_t size_ = 0;
  std::map<std::uint64_t, std::map<std::uint64_t, std::uint64_t>> collections_;
};

/// Before HDF5 reads the variable-length strings of a contiguous dataset: each stored reference
/// (length, collection address, object index: 16 bytes) names an object of that length in a sound
/// collection. (Compact data lives in the checksummed object header; chunked variable-length data
/// is refused.)
void check_string_references(hid_t dataset, std::uint64_t count, const std::string& what) {
  Handle plist(H5Dget_create_plist(dataset), "read the creation properties of " + what);
  const H5D_layout_t layout = H5Pget_layout(plist.get());
  if (layout == H5D_COMPACT) return;
  if (layout != H5D_CONTIGUOUS)
    throw IoError("HDF5: " + what + ": variable-length strings in chunks: not read");
  const haddr_t address = H5Dget_offset(dataset);
  if (address == HADDR_UNDEF) return;  // never written: reads as empty strings
  const std::string path = file_name(dataset);
  HeapReader heaps(path, "HDF5: " + path + ": ");
  if (!heaps.open()) throw IoError("HDF5: cannot read " + what);
  constexpr std::size_t kReference = 16;
  if (count > heaps.size() / kReference)
    throw IoError("HDF5: " + what + ": more strings than its file holds");
  std::vector<unsigned char> references(static_cast<std::size_t>(count) * kReference);
  if (!heaps.read_at(address, references.data(), references.size()))
    throw IoError("HDF5: " + what + ": its data lie beyond the end of the file");
  for (std::uint64_t i = 0; i < count; ++i) {
    const unsigned char* reference = references.data() + i * kReference;
    const std::uint64_t length = HeapReader::little(reference, 4);
    const std::uint64_t collection = HeapReader::little(reference + 4, 8);
    const std::uint64_t index = HeapReader::little(reference + 12, 4);
    if (length == 0 && collection == 0) continue;  // an empty (null) string
    const auto& objects = heaps.collection(collection);
    const auto object = objects.find(index);
    if (object == objects.end() || object->second != length) {
      throw IoError("HDF5: " + what + ": string " + std::to_string(i) +
                    " refers to a missing or different object (" + std::to_string(length) +
                    " bytes, object " + std::to_string(index) + " of the collection at byte " +
                    std::to_string(collection) + ")");
    }
  }
}

}  // namespace

void check_global_heaps(const std::string& path) {
  HeapReader heaps(path, "HDF5: cannot open file " + path + ": ");
  if (!heaps.open() || heaps.size() == 0) return;  // H5Fopen names the failure
  // Scans for the signature "GCOL", version 1, three zero bytes, in overlapping blocks.
  constexpr std::size_t kBlock = std::size_t{1} << 20;
  std::vector<unsigned char> block(kBlock + 8);
  for (std::uint64_t base = 0; base < heaps.size(); base += kBlock) {
    const auto size = static_cast<std::size_t>(std::min<std::uint64_t>(kBlock + 8, heaps.size() - base));
    if (!heaps.read_at(base, block.data(), size)) return;
    for (std::size_t i = 0; i + 8 <= size && i < kBlock; ++i) {
      if (block[i] == 'G' && std::memcmp(block.data() + i, "GCOL\1\0\0\0", 8) == 0)
        (void)heaps.collection(base + i);
    }
  }
}

Handle open_file(const std::string& path, bool writable) {
  silence_library();
  if (!writable) check_global_heaps(path);
  return Handle(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT),
                "open file " + path);
}

bool is_hdf5(const std::string& path) {
  silence_library();
  const htri_t found = H5Fis_hdf5(path.c_str());
  if (found < 0) throw IoError("HDF5: cannot read file " + path + ": " + last_error());
  return found > 0;
}

void flush(hid_t object) {
  check(H5Fflush(object, H5F_SCOPE_GLOBAL), "flush " + file_name(object));
}

std::string file_name(hid_t object) {
  const ssize_t size = H5Fget_name(object, nullptr, 0);
  if (size <= 0) return "";
  std::string name(static_cast<std::size_t>(size) + 1, '\0');
  H5Fget_name(object, name.data(), name.size());
  name.resize(static_cast<std::size_t>(size));
  return name;
}

Handle create_group(hid_t parent, const std::string& name) {
  Handle plist(H5Pcreate(H5P_GROUP_CREATE), "create a group creation property list");
  keep_attributes_compact(plist.get());
  check(H5Pset_link_phase_change(plist.get(), kMaxCompact, kMaxCompact - 1), "keep links compact");
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                "create group " + where(parent, name));
}

Handle open_group(hid_t parent, const std::string& name) {
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), "open group " + where(parent, name));
}

Handle open_dataset(hid_t parent, const std::string& name) {
  return Handle(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "open dataset " + where(parent, name));
}

bool exists(hid_t parent, const std::string& path) {
  // Checks each component, as H5Lexists requires for nested paths.
  if (path.empty()) return false;
  std::size_t begin = path.front() == '/' ? 1 : 0;
  std::string prefix = path.front() == '/' ? "/" : "";
  while (begin <= path.size()) {
    const std::size_t slash = path.find('/', begin);
    const std::string component =
        path.substr(begin, slash == std::string::npos ? std::string::npos : slash - begin);
    if (component.empty()) break;
    prefix += component;
    const htri_t found = H5Lexists(parent, prefix.c_str(), H5P_DEFAULT);
    check(found, "look up " + where(parent, prefix));
    if (found == 0) return false;
    if (slash == std::string::npos) break;
    prefix += "/";
    begin = slash + 1;
  }
  return true;
}

void hard_link(hid_t object, hid_t new_parent, const std::string& new_name) {
  check(H5Lcreate_hard(object, ".", new_parent, new_name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        "link " + where(new_parent, new_name));
}

void set_attribute(hid_t object, const std::string& name, const std::string& value) {
  set_attribute(object, name, value.c_str());
}

void set_attribute(hid_t object, const std::string& name, const char* value) {
  Handle type = string_type();
  Handle space(H5Screate(H5S_SCALAR), "create a dataspace");
  Handle attribute = writable_attribute(object, name, type.get(), space.get());
  check(H5Awrite(attribute.get(), type.get(), &value), "write attribute " + where(object, name));
}

void set_attribute(hid_t object, const std::string& name, double value) {
  set_numeric_attribute<double>(object, name, H5T_NATIVE_DOUBLE, std::span<const double>(&value, 1), true);
}

void set_attribute(hid_t object, const std::string& name, std::int64_t value) {
  set_numeric_attribute<std::int64_t>(object, name, H5T_NATIVE_INT64,
                                      std::span<const std::int64_t>(&value, 1), true);
}

void set_attribute(hid_t object, const std::string& name, std::span<const std::int64_t> values) {
  set_numeric_attribute<std::int64_t>(object, name, H5T_NATIVE_INT64, values, false);
}

void set_attribute(hid_t object, const std::string& name, const std::vector<std::string>& values) {
  Handle type = string_type();
  const hsize_t count = values.size();
  Handle space(H5Screate_simple(1, &count, nullptr), "create a dataspace");
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const auto& value : values) pointers.push_back(value.c_str());
  Handle attribute = writable_attribute(object, name, type.get(), space.get());
  check(H5Awrite(attribute.get(), type.get(), pointers.data()), "write attribute " + where(object, name));
}

bool has_attribute(hid_t object, const std::string& name) {
  const htri_t found = H5Aexists(object, name.c_str());
  check(found, "look up attribute " + where(object, name));
  return found > 0;
}

namespace {

std::string class_text(H5T_class_t type_class) {
  switch (type_class) {
    case H5T_INTEGER:
      return "an integer";
    case H5T_FLOAT:
      return "a float";
    case H5T_STRING:
      return "a string";
    case H5T_COMPOUND:
      return "a compound";
    case H5T_REFERENCE:
      return "a reference";
    case H5T_ENUM:
      return "an enum";
    case H5T_VLEN:
      return "a variable-length sequence";
    case H5T_ARRAY:
      return "an array type";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_BITFIELD:
      return "a bitfield";
    case H5T_TIME:
      return "a time";
    default:
      return "of no known type class";
  }
}

/// Throws unless `type` is of class `wanted` (and a sane size).
void expect_class(hid_t type, H5T_class_t wanted, const std::string& what) {
  const H5T_class_t found = H5Tget_class(type);
  if (found != wanted)
    throw IoError("HDF5: " + what + " is " + class_text(found) + ", expected " + class_text(wanted));
  const std::size_t size = H5Tget_size(type);
  if (size == 0) throw IoError("HDF5: " + what + ": unreadable type size");
  if (wanted != H5T_STRING && size > 16)
    throw IoError("HDF5: " + what + ": a " + std::to_string(size) + "-byte number");
}

/// Opens an attribute, checking its type class, that it holds one element, and its stored size.
Handle open_single_attribute(hid_t object, const std::string& name, H5T_class_t wanted, Handle* type_out) {
  const std::string what = "attribute " + where(object, name);
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open " + what);
  Handle type(H5Aget_type(attribute.get()), "read the type of " + what);
  expect_class(type.get(), wanted, what);
  Handle space(H5Aget_space(attribute.get()), "read the shape of " + what);
  const std::uint64_t count = element_count(dimensions(space.get(), what));
  if (count != 1)
    throw IoError("HDF5: " + what + " holds " + std::to_string(count) + " values, expected one");
  check_attribute_size(attribute.get(), what);
  if (type_out) *type_out = std::move(type);
  return attribute;
}

/// Reads a one-element string attribute or dataset of file type `stored`.
std::string read_one_string(hid_t object, bool attribute, hid_t stored, const std::string& what) {
  if (H5Tis_variable_str(stored) > 0) {
    if (!attribute) check_string_references(object, 1, what);
    Handle type = string_type();
    char* value = nullptr;
    check(attribute ? H5Aread(object, type.get(), &value)
                    : H5Dread(object, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
          "read " + what);
    std::string text = value ? value : "";
    H5free_memory(value);
    return text;
  }
  const std::size_t size = H5Tget_size(stored);
  std::string text(size + 1, '\0');
  check(attribute ? H5Aread(object, stored, text.data())
                  : H5Dread(object, stored, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()),
        "read " + what);
  text.resize(strnlen(text.c_str(), size));
  return text;
}

}  // namespace

std::vector<hsize_t> dimensions(hid_t space, const std::string& what) {
  const H5S_class_t kind = H5Sget_simple_extent_type(space);
  if (kind == H5S_SCALAR) return {};
  if (kind == H5S_NULL) throw IoError("HDF5: " + what + " has an empty (null) dataspace");
  if (kind != H5S_SIMPLE) throw IoError("HDF5: " + what + ": unreadable dataspace: " + last_error());
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0 || rank > H5S_MAX_RANK) throw IoError("HDF5: " + what + ": unreadable rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), "read the shape of " + what);
  std::uint64_t count = 1;
  for (const hsize_t d : dims) {
    if (d != 0 && count > std::numeric_limits<std::uint64_t>::max() / d)
      throw IoError("HDF5: " + what + ": its dimensions overflow 64 bits");
    count *= d;
  }
  return dims;
}

std::uint64_t element_count(const std::vector<hsize_t>& dims) {
  std::uint64_t count = 1;
  for (const hsize_t d : dims) count *= d;
  return count;
}

void check_attribute_size(hid_t attribute, const std::string& what) {
  Handle type(H5Aget_type(attribute), "read the type of " + what);
  Handle space(H5Aget_space(attribute), "read the shape of " + what);
  const std::uint64_t count = element_count(dimensions(space.get(), what));
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0) throw IoError("HDF5: " + what + ": unreadable type size");
  if (count > std::numeric_limits<std::uint64_t>::max() / size)
    throw IoError("HDF5: " + what + ": its size overflows 64 bits");
  const hsize_t stored = H5Aget_storage_size(attribute);
  // A variable-length element is a global heap reference in the file (16 bytes with 8-byte
  // addresses), whatever the memory type's size says.
  const bool variable = H5Tis_variable_str(type.get()) > 0 || H5Tget_class(type.get()) == H5T_VLEN;
  if (variable ? (stored < count || stored / 64 > count) : stored != count * size) {
    throw IoError("HDF5: " + what + ": stores " + std::to_string(stored) + " bytes for " +
                  std::to_string(count) + " values of " + std::to_string(size) + " bytes");
  }
}

void check_dataset_size(hid_t dataset, const std::string& what) {
  Handle type(H5Dget_type(dataset), "read the type of " + what);
  Handle space(H5Dget_space(dataset), "read the shape of " + what);
  const std::uint64_t count = element_count(dimensions(space.get(), what));
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0) throw IoError("HDF5: " + what + ": unreadable type size");
  if (count > std::numeric_limits<std::uint64_t>::max() / size)
    throw IoError("HDF5: " + what + ": its size overflows 64 bits");
  const std::uint64_t logical = count * size;
  const hsize_t stored = H5Dget_storage_size(dataset);
  hsize_t file_size = 0;
  Handle file(H5Iget_file_id(dataset), "find the file of " + what);
  check(H5Fget_filesize(file.get(), &file_size), "read the size of the file of " + what);
  if (stored > file_size) {
    throw IoError("HDF5: " + what + ": stores " + std::to_string(stored) + " bytes, more than its file (" +
                  std::to_string(file_size) + ")");
  }
  if (logical > kUnstoredBytes && (logical - kUnstoredBytes) / kMaxCompression > stored) {
    throw IoError("HDF5: " + what + ": " + std::to_string(count) + " values of " + std::to_string(size) +
                  " bytes in " + std::to_string(stored) + " stored bytes (damaged dimensions?)");
  }
}

std::vector<std::string> read_strings(hid_t object, bool attribute, const std::string& what) {
  Handle stored(attribute ? H5Aget_type(object) : H5Dget_type(object), "read the type of " + what);
  expect_class(stored.get(), H5T_STRING, what);
  Handle space(attribute ? H5Aget_space(object) : H5Dget_space(object), "read the shape of " + what);
  const std::uint64_t count = element_count(dimensions(space.get(), what));
  if (attribute) {
    check_attribute_size(object, what);
  } else {
    check_dataset_size(object, what);
  }
  std::vector<std::string> values;
  if (count == 0) return values;
  values.reserve(count);
  if (H5Tis_variable_str(stored.get()) > 0) {
    if (!attribute) check_string_references(object, count, what);
    Handle type = string_type();
    std::vector<char*> pointers(count, nullptr);
    check(attribute ? H5Aread(object, type.get(), pointers.data())
                    : H5Dread(object, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()),
          "read " + what);
    for (char* pointer : pointers) values.emplace_back(pointer ? pointer : "");
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, pointers.data());
    return values;
  }
  const std::size_t size = H5Tget_size(stored.get());
  std::vector<char> buffer(size * count + 1, '\0');
  check(attribute ? H5Aread(object, stored.get(), buffer.data())
                  : H5Dread(object, stored.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
        "read " + what);
  for (std::uint64_t i = 0; i < count; ++i) {
    const char* begin = buffer.data() + i * size;
    values.emplace_back(begin, strnlen(begin, size));
  }
  return values;
}

std::string string_attribute(hid_t object, const std::string& name) {
  Handle type;
  Handle attribute = open_single_attribute(object, name, H5T_STRING, &type);
  return read_one_string(attribute.get(), true, type.get(), "attribute " + where(object, name));
}

double double_attribute(hid_t object, const std::string& name) {
  Handle attribute = open_single_attribute(object, name, H5T_FLOAT, nullptr);
  double value = 0.0;
  check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), "read attribute " + where(object, name));
  return value;
}

std::int64_t int_attribute(hid_t object, const std::string& name) {
  Handle attribute = open_single_attribute(object, name, H5T_INTEGER, nullptr);
  std::int64_t value = 0;
  check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), "read attribute " + where(object, name));
  return value;
}

void write_text(hid_t parent, const std::string& name, const std::string& text) {
  Handle type = string_type();
  Handle space(H5Screate(H5S_SCALAR), "create a dataspace");
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), "create a dataset property list");
  keep_attributes_compact(plist.get());
  Handle dataset(
      H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
      "create dataset " + where(parent, name));
  const char* value = text.c_str();
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
        "write dataset " + where(parent, name));
}

std::string read_text(hid_t parent, const std::string& name) {
  const std::string what = "dataset " + where(parent, name);
  Handle dataset = open_dataset(parent, name);
  Handle stored(H5Dget_type(dataset.get()), "read the type of " + what);
  expect_class(stored.get(), H5T_STRING, what);
  Handle space(H5Dget_space(dataset.get()), "read the shape of " + what);
  const std::uint64_t count = element_count(dimensions(space.get(), what));
  if (count != 1) throw IoError("HDF5: " + what + " holds " + std::to_string(count) + " texts, expected one");
  check_dataset_size(dataset.get(), what);
  return read_one_string(dataset.get(), false, stored.get(), what);
}

Handle write_vector(hid_t parent, const std::string& name, std::span<const double> values,
                    const std::string& unit) {
  const hsize_t count = values.size();
  Handle space(H5Screate_simple(1, &count, nullptr), "create a dataspace");
  Handle plist;
  if (count > 0) {
    const hsize_t chunk = std::min<hsize_t>(count, 65536);
    plist = create_filtered_plist(1, &chunk);
  } else {
    plist = Handle(H5Pcreate(H5P_DATASET_CREATE), "create a dataset property list");
    keep_attributes_compact(plist.get());
  }
  Handle dataset(
      H5Dcreate2(parent, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
      "create dataset " + where(parent, name));
  if (count > 0) {
    check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "write dataset " + where(parent, name));
  }
  if (!unit.empty()) set_attribute(dataset.get(), "unit", unit);
  return dataset;
}

namespace {
template <class T>
std::vector<T> read_all(hid_t parent, const std::string& name, hid_t type, H5T_class_t wanted, int min_rank,
                        int max_rank, std::vector<hsize_t>* shape) {
  const std::string what = "dataset " + where(parent, name);
  Handle dataset = open_dataset(parent, name);
  Handle stored(H5Dget_type(dataset.get()), "read the type of " + what);
  expect_class(stored.get(), wanted, what);
  Handle space(H5Dget_space(dataset.get()), "read the shape of " + what);
  const std::vector<hsize_t> dims = dimensions(space.get(), what);
  const int rank = static_cast<int>(dims.size());
  if (rank < min_rank || rank > max_rank) {
    throw IoError("HDF5: " + what + " has rank " + std::to_string(rank) + ", expected " +
                  (min_rank == max_rank ? std::to_string(min_rank)
                                        : std::to_string(min_rank) + " to " + std::to_string(max_rank)));
  }
  check_dataset_size(dataset.get(), what);
  const std::uint64_t count = element_count(dims);
  std::vector<T> values(count);
  if (count > 0) {
    check(H5Dread(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "read " + what);
  }
  if (shape) *shape = dims;
  return values;
}
}  // namespace

std::vector<double> read_doubles(hid_t parent, const std::string& name, std::vector<hsize_t>* shape) {
  return read_all<double>(parent, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, 1, 2, shape);
}

std::vector<double> read_vector(hid_t parent, const std::string& name) {
  return read_all<double>(parent, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, 1, 1, nullptr);
}

std::vector<std::int64_t> read_int64s(hid_t parent, const std::string& name) {
  return read_all<std::int64_t>(parent, name, H5T_NATIVE_INT64, H5T_INTEGER, 1, 2, nullptr);
}

void attach_scale(hid_t scale, const std::string& name, std::span<const hid_t> datasets, unsigned dim) {
  check(H5DSset_scale(scale, name.c_str()), "make " + name + " a dimension scale");
  for (const hid_t dataset : datasets)
    check(H5DSattach_scale(dataset, scale, dim), "attach dimension scale " + name);
}

AppendableDataset::AppendableDataset(hid_t parent, const std::string& name, Type type, std::size_t width,
                                     std::size_t chunk_rows, Shape shape)
    : type_(type), width_(width), rank_(shape == Shape::Table || width != 1 ? 2 : 1), name_(name) {
  const int rank = rank_;
  const std::array<hsize_t, 2> initial{0, width};
  const std::array<hsize_t, 2> maximum{H5S_UNLIMITED, width};
  const std::array<hsize_t, 2> chunk{std::max<std::size_t>(chunk_rows, 1), std::max<std::size_t>(width, 1)};
  Handle space(H5Screate_simple(rank, initial.data(), maximum.data()), "create a dataspace for " + name);
  Handle plist = create_filtered_plist(rank, chunk.data());
  const hid_t file_type = type == Type::Double ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  dataset_ =
      Handle(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
             "create dataset " + where(parent, name));
}

void AppendableDataset::append(const void* data, std::size_t rows) {
  if (rows == 0) return;
  const int rank = rank_;
  const std::array<hsize_t, 2> extent{rows_ + rows, width_};
  check(H5Dset_extent(dataset_.get(), extent.data()), "extend dataset " + where(dataset_.get(), name_));
  Handle file_space(H5Dget_space(dataset_.get()), "read the shape of " + name_);
  const std::array<hsize_t, 2> start{rows_, 0};
  const std::array<hsize_t, 2> count{rows, width_};
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "select rows of " + name_);
  Handle memory_space(H5Screate_simple(rank, count.data(), nullptr), "create a dataspace for " + name_);
  const hid_t memory_type = type_ == Type::Double ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  check(H5Dwrite(dataset_.get(), memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data),
        "write rows of dataset " + where(dataset_.get(), name_));
  rows_ += rows;
}

}  // namespace dati::io::h5
