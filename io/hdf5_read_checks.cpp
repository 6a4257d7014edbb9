// The checks every reader makes before it copies anything (type class, shape, element count,
// stored size) and the string readers built on them.
#include "io/hdf5_file.hpp"

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "io/hdf5_detail.hpp"

namespace dati::io::h5 {

using namespace detail;

namespace detail {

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

}  // namespace detail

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

}  // namespace dati::io::h5
