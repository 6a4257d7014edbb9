#pragma once
// Internal to the HDF5 layer (io/hdf5_*.cpp): the pieces its translation units share. Same
// contracts as io/hdf5_file.hpp: every failure throws IoError naming the operation and the object.

#include <hdf5.h>

#include <cstdint>
#include <string>

#include "io/hdf5_file.hpp"

namespace dati::io::h5::detail {

/// Variable-length UTF-8 string type.
Handle string_type();
/// Keeps attributes compact on an object creation property list (group, dataset or file).
void keep_attributes_compact(hid_t plist);
/// Switches the library's automatic error printing off (idempotent).
void silence_library();
/// "<name> in <file>" (or just name when the object has no file name), for messages.
std::string where(hid_t object, const std::string& name);

/// Throws unless the variable-length string references of a contiguous dataset (count of them)
/// name sound global heap objects (io/hdf5_heap_check.cpp).
void check_string_references(hid_t dataset, std::uint64_t count, const std::string& what);

/// "a string", "a float", ... for messages.
std::string class_text(H5T_class_t type_class);
/// Throws unless `type` is of class `wanted` (and a sane size).
void expect_class(hid_t type, H5T_class_t wanted, const std::string& what);
/// Opens an attribute, checking its type class, that it holds one element, and its stored size;
/// its file type into *type_out.
Handle open_single_attribute(hid_t object, const std::string& name, H5T_class_t wanted, Handle* type_out);
/// Reads a one-element string attribute or dataset of file type `stored`.
std::string read_one_string(hid_t object, bool attribute, hid_t stored, const std::string& what);

}  // namespace dati::io::h5::detail
