// Attribute writers and single-value attribute readers.
#include "io/hdf5_file.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/hdf5_detail.hpp"

namespace dati::io::h5 {

using namespace detail;

namespace {

/// Opens an attribute for writing: the existing one if it has the given type class and a
/// compatible shape, else a new one (an existing one of another kind is replaced).
Handle writable_attribute(hid_t object, const std::string& name, hid_t type, hid_t space) {
  const htri_t found = H5Aexists(object, name.c_str());
  check_lazily(found, [&] { return "look up attribute " + where(object, name); });
  if (found > 0) {
    const hid_t opened = H5Aopen(object, name.c_str(), H5P_DEFAULT);
    check_lazily(opened, [&] { return "open attribute " + where(object, name); });
    Handle attribute(opened, "open attribute " + name);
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
  check_lazily(H5Awrite(attribute.get(), type, values.data()),
               [&] { return "write attribute " + where(object, name); });
}

}  // namespace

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

}  // namespace dati::io::h5
