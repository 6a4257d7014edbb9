#include "io/hdf5_file.hpp"

#include <hdf5_hl.h>

#include <algorithm>
#include <array>
#include <cstring>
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
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create file " + path);
}

Handle open_file(const std::string& path, bool writable) {
  silence_library();
  return Handle(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT),
                "open file " + path);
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
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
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
  std::size_t begin = path.front() == '/' ? 1 : 0;
  std::string prefix = path.front() == '/' ? "/" : "";
  while (begin <= path.size()) {
    const std::size_t slash = path.find('/', begin);
    const std::string component =
        path.substr(begin, slash == std::string::npos ? std::string::npos : slash - begin);
    if (component.empty()) break;
    prefix += component;
    const htri_t found = H5Lexists(parent, prefix.c_str(), H5P_DEFAULT);
    if (found <= 0) return false;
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

std::string string_attribute(hid_t object, const std::string& name) {
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open attribute " + where(object, name));
  Handle stored(H5Aget_type(attribute.get()), "read the type of attribute " + name);
  if (H5Tget_class(stored.get()) != H5T_STRING)
    throw IoError("HDF5: attribute " + where(object, name) + " is not a string");
  if (H5Tis_variable_str(stored.get()) > 0) {
    Handle type = string_type();
    char* value = nullptr;
    check(H5Aread(attribute.get(), type.get(), &value), "read attribute " + where(object, name));
    std::string text = value ? value : "";
    H5free_memory(value);
    return text;
  }
  const std::size_t size = H5Tget_size(stored.get());
  std::string text(size, '\0');
  check(H5Aread(attribute.get(), stored.get(), text.data()), "read attribute " + where(object, name));
  text.resize(std::strlen(text.c_str()));
  return text;
}

double double_attribute(hid_t object, const std::string& name) {
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open attribute " + where(object, name));
  double value = 0.0;
  check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), "read attribute " + where(object, name));
  return value;
}

std::int64_t int_attribute(hid_t object, const std::string& name) {
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), "open attribute " + where(object, name));
  std::int64_t value = 0;
  check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), "read attribute " + where(object, name));
  return value;
}

void write_text(hid_t parent, const std::string& name, const std::string& text) {
  Handle type = string_type();
  Handle space(H5Screate(H5S_SCALAR), "create a dataspace");
  Handle dataset(
      H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "create dataset " + where(parent, name));
  const char* value = text.c_str();
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
        "write dataset " + where(parent, name));
}

std::string read_text(hid_t parent, const std::string& name) {
  Handle dataset = open_dataset(parent, name);
  Handle type = string_type();
  char* value = nullptr;
  check(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
        "read dataset " + where(parent, name));
  std::string text = value ? value : "";
  H5free_memory(value);
  return text;
}

Handle write_vector(hid_t parent, const std::string& name, std::span<const double> values,
                    const std::string& unit) {
  const hsize_t count = values.size();
  Handle space(H5Screate_simple(1, &count, nullptr), "create a dataspace");
  Handle plist;
  if (count > 0) {
    const hsize_t chunk = std::min<hsize_t>(count, 65536);
    plist = create_filtered_plist(1, &chunk);
  }
  Handle dataset(H5Dcreate2(parent, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT,
                            plist.valid() ? plist.get() : H5P_DEFAULT, H5P_DEFAULT),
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
std::vector<T> read_all(hid_t parent, const std::string& name, hid_t type, std::vector<hsize_t>* shape) {
  Handle dataset = open_dataset(parent, name);
  Handle space(H5Dget_space(dataset.get()), "read the shape of " + name);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  check(rank, "read the rank of " + name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  std::size_t count = 1;
  for (const hsize_t d : dims) count *= d;
  std::vector<T> values(count);
  if (count > 0) {
    check(H5Dread(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "read dataset " + where(parent, name));
  }
  if (shape) *shape = dims;
  return values;
}
}  // namespace

std::vector<double> read_doubles(hid_t parent, const std::string& name, std::vector<hsize_t>* shape) {
  return read_all<double>(parent, name, H5T_NATIVE_DOUBLE, shape);
}

std::vector<std::int64_t> read_int64s(hid_t parent, const std::string& name) {
  return read_all<std::int64_t>(parent, name, H5T_NATIVE_INT64, nullptr);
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
