#include "io/compare.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/result_check.hpp"

namespace dati::io {
namespace {

using h5::Handle;

constexpr std::uint64_t kBlockValues = std::uint64_t{4} << 20;  // values read at a time per file

/// Objects excluded as a whole (and everything under them).
const std::vector<std::string> kExcludedObjects = {"/provenance", "/h5md/author", "/input/effective_config"};
/// Attributes excluded on one object ("<object>@<name>"), or on every object ("*@<name>").
const std::vector<std::string> kExcludedAttributes = {"/h5md/creator@version",
                                                      "/input@name",
                                                      "/run@wall_seconds",
                                                      "/run@analyze_seconds",
                                                      "/run@factorize_seconds",
                                                      "/run@solve_seconds",
                                                      "/run@scratch_bytes_written",
                                                      "/run@scratch_bytes_read",
                                                      "/run@flush_interval_steps",
                                                      "/run@solver",
                                                      "/run@max_front",
                                                      "/run@predicted_factor_bytes",
                                                      "/run@factor_bytes",
                                                      "/run@solves",
                                                      "/run@window_mean_dofs",
                                                      "/run@window_largest_dofs",
                                                      "/run@window_largest_dropped",
                                                      "*@DIMENSION_LIST",
                                                      "*@REFERENCE_LIST",
                                                      "*@CLASS",
                                                      "*@NAME"};

bool excluded_object(const std::string& path) {
  for (const auto& prefix : kExcludedObjects) {
    if (path == prefix || path.rfind(prefix + "/", 0) == 0) return true;
  }
  return false;
}

bool excluded_attribute(const std::string& object, const std::string& name) {
  for (const auto& entry : kExcludedAttributes) {
    if (entry == object + "@" + name || entry == "*@" + name) return true;
  }
  return false;
}

struct Object {
  H5O_type_t type = H5O_TYPE_UNKNOWN;
  haddr_t address = 0;
};

herr_t collect_link(hid_t group, const char* name, const H5L_info_t* info, void* data) {
  if (info->type != H5L_TYPE_HARD) return 0;
  H5O_info_t object{};
  if (H5Oget_info_by_name2(group, name, &object, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return -1;
  auto& objects = *static_cast<std::map<std::string, Object>*>(data);
  std::string path = "/";  // (appended: g++ 12 warns on "literal" + std::string&&, a false positive)
  path += name;
  objects[path] = {object.type, object.addr};
  return 0;
}

std::map<std::string, Object> objects_of(hid_t file, const std::string& path) {
  std::map<std::string, Object> objects;
  H5O_info_t root{};
  h5::check(H5Oget_info2(file, &root, H5O_INFO_BASIC), "read the root group of " + path);
  objects["/"] = {root.type, root.addr};
  h5::check(H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_link, &objects),
            "list the objects of " + path);
  return objects;
}

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

std::vector<std::string> attributes_of(hid_t object, const std::string& path) {
  std::vector<std::string> names;
  h5::check(H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names),
            "list the attributes of " + path);
  return names;
}

enum class Kind { Float, Integer, String, Other };

Kind kind_of(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_FLOAT:
      return Kind::Float;
    case H5T_INTEGER:
      return Kind::Integer;
    case H5T_STRING:
      return Kind::String;
    default:
      return Kind::Other;
  }
}

std::uint64_t count_of(const std::vector<hsize_t>& dims) {
  return h5::element_count(dims);
}

std::string shape_text(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string text;
  for (const hsize_t d : dims) text += (text.empty() ? "" : " x ") + std::to_string(d);
  return text;
}

std::string index_text(std::uint64_t flat, const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "";
  std::vector<std::uint64_t> index(dims.size());
  for (std::size_t k = dims.size(); k-- > 0;) {
    index[k] = dims[k] > 0 ? flat % dims[k] : 0;
    flat = dims[k] > 0 ? flat / dims[k] : 0;
  }
  std::string text = " at [";
  for (std::size_t k = 0; k < index.size(); ++k) text += (k ? ", " : "") + std::to_string(index[k]);
  return text + "]";
}

std::string number(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string brief(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

/// Accumulates the value-by-value comparison of one object.
class NumberTally {
 public:
  NumberTally(const CompareOptions& options) : options_(options) {}

  void add(double a, double b, std::uint64_t index) {
    ++compared_;
    if (a == b || (std::isnan(a) && std::isnan(b))) return;
    const double difference = std::abs(a - b);
    const double magnitude = std::max(std::abs(a), std::abs(b));
    const double relative =
        magnitude > 0.0 ? difference / magnitude : std::numeric_limits<double>::infinity();
    const double tolerance = options_.atol + options_.rtol * magnitude;
    const bool beyond = !(difference <= tolerance);  // NaN against a number is beyond
    const double excess = tolerance > 0.0 && std::isfinite(difference)
                              ? difference / tolerance
                              : std::numeric_limits<double>::infinity();
    if (beyond) ++differing_;
    // The worst value: largest excess, then largest relative difference.
    const bool worse = !found_ || (beyond && !worst_beyond_) ||
                       (beyond == worst_beyond_ &&
                        (excess > worst_excess_ || (excess == worst_excess_ && relative > worst_relative_)));
    if (worse) {
      found_ = true;
      worst_beyond_ = beyond;
      worst_excess_ = excess;
      worst_relative_ = relative;
      worst_index_ = index;
      worst_a_ = a;
      worst_b_ = b;
    }
    if (!(difference <= largest_difference_)) largest_difference_ = difference;
  }

  std::uint64_t compared() const { return compared_; }
  std::uint64_t differing() const { return differing_; }
  bool any_change() const { return found_; }
  double worst_excess() const { return worst_excess_; }
  double worst_relative() const { return worst_relative_; }
  double largest_difference() const { return largest_difference_; }

  std::string worst_text(const std::vector<hsize_t>& dims) const {
    return "worst" + index_text(worst_index_, dims) + ": a = " + number(worst_a_) +
           ", b = " + number(worst_b_) + " (|a-b| = " + brief(std::abs(worst_a_ - worst_b_)) + ", relative " +
           brief(worst_relative_) + ")";
  }

 private:
  const CompareOptions& options_;
  std::uint64_t compared_ = 0;
  std::uint64_t differing_ = 0;
  bool found_ = false;
  bool worst_beyond_ = false;
  double worst_excess_ = 0.0;
  double worst_relative_ = 0.0;
  double largest_difference_ = 0.0;
  std::uint64_t worst_index_ = 0;
  double worst_a_ = 0.0, worst_b_ = 0.0;
};

class Comparison {
 public:
  Comparison(const std::string& a, const std::string& b, const CompareOptions& options)
      : name_a_(a),
        name_b_(b),
        options_(options),
        file_a_(open_result_file(a)),
        file_b_(open_result_file(b)) {
    refuse_unfinished(file_a_.get(), name_a_);
    refuse_unfinished(file_b_.get(), name_b_);
  }

  CompareResult run() {
    const auto objects_a = objects_of(file_a_.get(), name_a_);
    const auto objects_b = objects_of(file_b_.get(), name_b_);
    std::set<std::string> names;
    for (const auto& entry : objects_a) names.insert(entry.first);
    for (const auto& entry : objects_b) names.insert(entry.first);
    std::set<std::pair<haddr_t, haddr_t>> seen;
    for (const auto& path : names) {
      if (excluded_object(path)) {
        note_excluded(path);
        continue;
      }
      const auto a = objects_a.find(path);
      const auto b = objects_b.find(path);
      if (a == objects_a.end() || b == objects_b.end()) {
        structural(path, std::string("only in ") + (a == objects_a.end() ? name_b_ : name_a_));
        continue;
      }
      if (a->second.type != b->second.type) {
        structural(path, "a group in one file, a dataset in the other");
        continue;
      }
      // The same object under a second name (hard links: H5MD's shared step and time) once only.
      if (!seen.insert({a->second.address, b->second.address}).second) continue;
      Handle object_a(H5Oopen(file_a_.get(), path.c_str(), H5P_DEFAULT), "open " + path + " in " + name_a_);
      Handle object_b(H5Oopen(file_b_.get(), path.c_str(), H5P_DEFAULT), "open " + path + " in " + name_b_);
      compare_attributes(path, object_a.get(), object_b.get());
      if (a->second.type == H5O_TYPE_DATASET) compare_dataset(path, object_a.get(), object_b.get());
    }
    name_support_differences(objects_a, objects_b);
    std::sort(result_.differences.begin(), result_.differences.end(),
              [](const Difference& x, const Difference& y) { return x.excess > y.excess; });
    return std::move(result_);
  }

 private:
  /// A dati result file whose run did not end (killed: rows beyond steps_written are not to be
  /// trusted) is refused, after check_result_file said whether it is readable at all. Other HDF5
  /// files (no /run) are compared as they are.
  static void refuse_unfinished(hid_t file, const std::string& path) {
    const ResultFileState state = check_result_file(file, path);
    if (!state.ended) {
      throw IoError(path + ": the run did not end (status running: killed, or still going); readable up to " +
                    std::to_string(state.steps_written) +
                    " rows, but compare needs the file of a run that ended");
    }
  }

  /// The key of a per-sleeper support dataset /track/<name> (attribute key), "" for any other object.
  static std::string support_key(hid_t file, const std::string& path,
                                 const std::map<std::string, Object>& objects) {
    const auto found = objects.find(path);
    if (found == objects.end() || found->second.type != H5O_TYPE_DATASET || path.rfind("/track/", 0) != 0)
      return "";
    Handle object(H5Oopen(file, path.c_str(), H5P_DEFAULT), "open " + path);
    return h5::has_attribute(object.get(), "key") ? h5::string_attribute(object.get(), "key") : "";
  }

  /// A difference in the per-sleeper support values (or one file having a key the other lacks)
  /// says so: the two runs were made on different tracks, and every response may differ for it.
  void name_support_differences(const std::map<std::string, Object>& objects_a,
                                const std::map<std::string, Object>& objects_b) {
    for (Difference& difference : result_.differences) {
      const std::string& object = difference.object;
      if (object.find('@') != std::string::npos) continue;
      std::string key = support_key(file_a_.get(), object, objects_a);
      if (key.empty()) key = support_key(file_b_.get(), object, objects_b);
      if (key.empty()) continue;
      difference.what += " (support values of " + key.substr(0, 40) + ": the runs' tracks differ)";
    }
  }

  void note_excluded(const std::string& what) {
    // Only the top-level exclusions are listed (not everything under /provenance).
    for (const auto& prefix : kExcludedObjects) {
      if (what == prefix) result_.excluded.push_back(what);
    }
  }

  void structural(const std::string& object, const std::string& why) {
    result_.differences.push_back({object, why, std::numeric_limits<double>::infinity(), 0});
  }

  void compare_attributes(const std::string& path, hid_t a, hid_t b) {
    const std::vector<std::string> names_a = attributes_of(a, path + " in " + name_a_);
    const std::vector<std::string> names_b = attributes_of(b, path + " in " + name_b_);
    std::set<std::string> names(names_a.begin(), names_a.end());
    names.insert(names_b.begin(), names_b.end());
    for (const auto& name : names) {
      const std::string label = path + "@" + name;
      if (excluded_attribute(path, name)) {
        if (std::find(kExcludedAttributes.begin(), kExcludedAttributes.end(), label) !=
            kExcludedAttributes.end())
          result_.excluded.push_back(label);
        continue;
      }
      const bool in_a = std::find(names_a.begin(), names_a.end(), name) != names_a.end();
      const bool in_b = std::find(names_b.begin(), names_b.end(), name) != names_b.end();
      if (!in_a || !in_b) {
        structural(label, std::string("only in ") + (in_a ? name_a_ : name_b_));
        continue;
      }
      ++result_.attributes_compared;
      Handle attribute_a(H5Aopen(a, name.c_str(), H5P_DEFAULT), "open attribute " + label);
      Handle attribute_b(H5Aopen(b, name.c_str(), H5P_DEFAULT), "open attribute " + label);
      compare_values(label, attribute_a.get(), attribute_b.get(), true);
    }
  }

  void compare_dataset(const std::string& path, hid_t a, hid_t b) {
    ++result_.datasets_compared;
    compare_values(path, a, b, false);
  }

  /// Compares the values of two attributes or two datasets.
  void compare_values(const std::string& label, hid_t a, hid_t b, bool attribute) {
    Handle type_a(attribute ? H5Aget_type(a) : H5Dget_type(a), "read the type of " + label);
    Handle type_b(attribute ? H5Aget_type(b) : H5Dget_type(b), "read the type of " + label);
    Handle space_a(attribute ? H5Aget_space(a) : H5Dget_space(a), "read the shape of " + label);
    Handle space_b(attribute ? H5Aget_space(b) : H5Dget_space(b), "read the shape of " + label);
    const std::vector<hsize_t> dims_a = h5::dimensions(space_a.get(), label + " in " + name_a_);
    const std::vector<hsize_t> dims_b = h5::dimensions(space_b.get(), label + " in " + name_b_);
    if (dims_a != dims_b) {
      structural(label, "shape " + shape_text(dims_a) + " in " + name_a_ + ", " + shape_text(dims_b) +
                            " in " + name_b_);
      return;
    }
    const Kind kind_a = kind_of(type_a.get()), kind_b = kind_of(type_b.get());
    const bool numeric_a = kind_a == Kind::Float || kind_a == Kind::Integer;
    const bool numeric_b = kind_b == Kind::Float || kind_b == Kind::Integer;
    if (kind_a == Kind::String && kind_b == Kind::String) {
      const auto text_a = h5::read_strings(a, attribute, label + " in " + name_a_);
      const auto text_b = h5::read_strings(b, attribute, label + " in " + name_b_);
      for (std::size_t i = 0; i < text_a.size() && i < text_b.size(); ++i) {
        if (text_a[i] != text_b[i]) {
          structural(label,
                     "text differs" + index_text(i, dims_a) + ": \"" + excerpt(text_a[i], text_b[i]) + "\"");
          return;
        }
      }
      return;
    }
    if (!numeric_a || !numeric_b) {
      if (kind_a != kind_b) structural(label, "a number in one file, a string or other type in the other");
      return;  // another type (references, compounds): not compared
    }
    // The stored sizes vouch for the shapes before anything is allocated or read.
    if (attribute) {
      h5::check_attribute_size(a, label + " in " + name_a_);
      h5::check_attribute_size(b, label + " in " + name_b_);
    } else {
      h5::check_dataset_size(a, label + " in " + name_a_);
      h5::check_dataset_size(b, label + " in " + name_b_);
    }
    NumberTally tally(options_);
    const bool integers = kind_a == Kind::Integer && kind_b == Kind::Integer;
    if (attribute || dims_a.empty()) {
      const std::uint64_t count = count_of(dims_a);
      read_and_tally(a, b, attribute, integers, count, H5S_ALL, H5S_ALL, 0, tally, label);
    } else {
      // Blocks of whole rows along the first dimension.
      const std::uint64_t row = count_of(std::vector<hsize_t>(dims_a.begin() + 1, dims_a.end()));
      const std::uint64_t rows_per_block =
          std::max<std::uint64_t>(1, kBlockValues / std::max<std::uint64_t>(row, 1));
      for (hsize_t first = 0; first < dims_a[0]; first += rows_per_block) {
        std::vector<hsize_t> start(dims_a.size(), 0), count = dims_a;
        start[0] = first;
        count[0] = std::min<hsize_t>(rows_per_block, dims_a[0] - first);
        Handle memory(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                      "create a dataspace for " + label);
        Handle file_a(H5Scopy(space_a.get()), "copy a dataspace");
        Handle file_b(H5Scopy(space_b.get()), "copy a dataspace");
        h5::check(
            H5Sselect_hyperslab(file_a.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
            "select rows of " + label);
        h5::check(
            H5Sselect_hyperslab(file_b.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
            "select rows of " + label);
        read_and_tally(a, b, false, integers, count_of(count), memory.get(), file_a.get(), first * row, tally,
                       label, file_b.get());
      }
    }
    result_.values_compared += tally.compared();
    if (tally.any_change()) {
      if (!(tally.largest_difference() <= largest_.difference))
        largest_ = {tally.largest_difference(), label};
      if (tally.worst_relative() > most_relative_.difference)
        most_relative_ = {tally.worst_relative(), label};
    }
    if (tally.differing() > 0) {
      result_.differences.push_back({label,
                                     std::to_string(tally.differing()) + " of " +
                                         std::to_string(tally.compared()) + " values differ; " +
                                         tally.worst_text(dims_a),
                                     tally.worst_excess(), tally.differing()});
    }
  }

  void read_and_tally(hid_t a, hid_t b, bool attribute, bool integers, std::uint64_t count, hid_t memory,
                      hid_t file_space_a, std::uint64_t offset, NumberTally& tally, const std::string& label,
                      hid_t file_space_b = H5S_ALL) {
    if (file_space_b == H5S_ALL) file_space_b = file_space_a;
    auto read = [&](hid_t object, hid_t type, void* data, hid_t file_space, const std::string& name) {
      const herr_t status = attribute ? H5Aread(object, type, data)
                                      : H5Dread(object, type, memory, file_space, H5P_DEFAULT, data);
      h5::check(status, "read " + label + " in " + name);
    };
    if (integers) {
      integers_a_.resize(count);
      integers_b_.resize(count);
      read(a, H5T_NATIVE_INT64, integers_a_.data(), file_space_a, name_a_);
      read(b, H5T_NATIVE_INT64, integers_b_.data(), file_space_b, name_b_);
      for (std::uint64_t i = 0; i < count; ++i) {
        const std::int64_t x = integers_a_[i], y = integers_b_[i];
        // Equal integers agree exactly; others are compared as numbers.
        tally.add(x == y ? 0.0 : static_cast<double>(x), x == y ? 0.0 : static_cast<double>(y), offset + i);
      }
      return;
    }
    doubles_a_.resize(count);
    doubles_b_.resize(count);
    read(a, H5T_NATIVE_DOUBLE, doubles_a_.data(), file_space_a, name_a_);
    read(b, H5T_NATIVE_DOUBLE, doubles_b_.data(), file_space_b, name_b_);
    for (std::uint64_t i = 0; i < count; ++i) tally.add(doubles_a_[i], doubles_b_[i], offset + i);
  }

  static std::string excerpt(const std::string& a, const std::string& b) {
    std::size_t first = 0;
    while (first < a.size() && first < b.size() && a[first] == b[first]) ++first;
    const std::size_t begin = first > 20 ? first - 20 : 0;
    auto cut = [begin](const std::string& text) {
      std::string part = text.substr(begin, 50);
      std::replace(part.begin(), part.end(), '\n', ' ');
      return part;
    };
    return cut(a) + "\" vs \"" + cut(b);
  }

 public:
  struct Largest {
    double difference = 0.0;
    std::string where;
  };
  Largest largest_, most_relative_;

 private:
  std::string name_a_, name_b_;
  const CompareOptions& options_;
  Handle file_a_, file_b_;
  CompareResult result_;
  std::vector<double> doubles_a_, doubles_b_;
  std::vector<std::int64_t> integers_a_, integers_b_;
};

}  // namespace

const std::vector<std::string>& compare_exclusions() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> list = kExcludedObjects;
    list.insert(list.end(), kExcludedAttributes.begin(), kExcludedAttributes.end());
    return list;
  }();
  return all;
}

CompareResult compare_files(const std::string& a, const std::string& b, const CompareOptions& options) {
  if (!(options.rtol >= 0.0) || !(options.atol >= 0.0)) {
    throw ConfigError("compare: --rtol " + number(options.rtol) + " --atol " + number(options.atol) +
                      ": expected tolerances >= 0");
  }
  Comparison comparison(a, b, options);
  CompareResult result = comparison.run();
  if (result.same() && comparison.largest_.difference > 0.0) {
    result.excluded.push_back("largest difference |a-b| = " + brief(comparison.largest_.difference) + " in " +
                              comparison.largest_.where);
  }
  return result;
}

std::string format_compare_report(const std::string& a, const std::string& b, const CompareOptions& options,
                                  const CompareResult& result) {
  const std::string tolerance = "rtol = " + brief(options.rtol) + ", atol = " + brief(options.atol);
  const std::string counts = std::to_string(result.datasets_compared) + " datasets, " +
                             std::to_string(result.attributes_compared) + " attributes, " +
                             std::to_string(result.values_compared) + " values compared";
  std::string text;
  std::vector<std::string> notes;
  std::vector<std::string> skipped;
  for (const auto& entry : result.excluded) {
    (entry.rfind("largest difference", 0) == 0 ? notes : skipped).push_back(entry);
  }
  if (result.same()) {
    text = "dati compare: " + a + " and " + b + " agree within " + tolerance + " (" + counts + ")\n";
  } else {
    text = "dati compare: " + a + " and " + b + " differ: " + std::to_string(result.differences.size()) +
           " datasets or attributes beyond " + tolerance + " (" + counts + ")\n";
    const std::size_t shown = std::min(result.differences.size(), options.max_reported);
    for (std::size_t i = 0; i < shown; ++i) {
      text += "  " + result.differences[i].object + ": " + result.differences[i].what + "\n";
    }
    if (shown < result.differences.size()) {
      text += "  ... and " + std::to_string(result.differences.size() - shown) + " more\n";
    }
  }
  for (const auto& note : notes) text += "  " + note + "\n";
  if (!skipped.empty()) {
    text += "  not compared (they differ between runs by design):";
    for (std::size_t i = 0; i < skipped.size(); ++i) text += (i ? ", " : " ") + skipped[i];
    text += "\n";
  }
  return text;
}

}  // namespace dati::io
