// Handles and errors, files, groups and links (the shared pieces of io/hdf5_detail.hpp too).
#include "io/hdf5_file.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "io/hdf5_detail.hpp"

namespace dati::io::h5 {

namespace detail {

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

void silence_library() {
  // Errors are reported by exceptions, not printed by the library (idempotent, so no state kept).
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string where(hid_t object, const std::string& name) {
  const std::string file = file_name(object);
  return name + (file.empty() ? "" : " in " + file);
}

}  // namespace detail

namespace {

herr_t first_message(unsigned /*n*/, const H5E_error2_t* error, void* data) {
  auto* message = static_cast<std::string*>(data);
  if (message->empty() && error && error->desc) *message = error->desc;
  return 0;
}

}  // namespace

using namespace detail;

Handle::Handle(hid_t id, const std::string& what) : id_(id) {
  check_lazily(id_, [&] { return what; });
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
  check_lazily(status, [&] { return what; });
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
  check_lazily(H5Fflush(object, H5F_SCOPE_GLOBAL), [&] { return "flush " + file_name(object); });
}

std::string file_name(hid_t object) {
  const ssize_t size = H5Fget_name(object, nullptr, 0);
  if (size <= 0) return "";
  std::string name(static_cast<std::size_t>(size) + 1, '\0');
  H5Fget_name(object, name.data(), name.size());
  name.resize(static_cast<std::size_t>(size));
  return name;
}

Handle create_group(hid_t parent, const std::string& name, bool track_order, unsigned expected_links) {
  Handle plist(H5Pcreate(H5P_GROUP_CREATE), "create a group creation property list");
  keep_attributes_compact(plist.get());
  check(H5Pset_link_phase_change(plist.get(), kMaxCompact, kMaxCompact - 1), "keep links compact");
  if (expected_links > 0)
    check(H5Pset_est_link_info(plist.get(), std::min(expected_links, kMaxCompact), 8),
          "size the group's header for its links");
  if (track_order)
    check(H5Pset_link_creation_order(plist.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
          "track the links' creation order");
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

}  // namespace dati::io::h5
