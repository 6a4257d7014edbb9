// Datasets: text, whole vectors, dimension scales and the appendable (chunked, compressed) series.
#include "io/hdf5_file.hpp"

#include <hdf5_hl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/hdf5_detail.hpp"
#include "solver/cpu_clones.hpp"

namespace dati::io::h5 {

using namespace detail;

namespace {

/// Chunked, with shuffle + deflate at `deflate_level` when it is > 0, and the fletcher32 checksum.
Handle create_filtered_plist(int rank, const hsize_t* chunk, int deflate_level) {
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), "create a dataset property list");
  check(H5Pset_chunk(plist.get(), rank, chunk), "set the chunk size");
  if (deflate_level > 0) {
    check(H5Pset_shuffle(plist.get()), "set the shuffle filter");
    check(H5Pset_deflate(plist.get(), static_cast<unsigned>(deflate_level)), "set the deflate filter");
  }
  check(H5Pset_fletcher32(plist.get()), "set the fletcher32 checksum");
  keep_attributes_compact(plist.get());
  return plist;
}

}  // namespace

void write_text(hid_t parent, const std::string& name, const std::string& text) {
  Handle type = string_type();
  Handle space(H5Screate(H5S_SCALAR), "create a dataspace");
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), "create a dataset property list");
  keep_attributes_compact(plist.get());
  Handle dataset(
      H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
      "create dataset " + where(parent, name));
  // One element to convert: a conversion buffer of 4 KiB instead of HDF5's default 1 MiB, which
  // it allocates and zeroes on every write (measured: a third of creating a result file).
  Handle transfer(H5Pcreate(H5P_DATASET_XFER), "create a transfer property list");
  check(H5Pset_buffer(transfer.get(), 4096, nullptr, nullptr), "set the conversion buffer");
  const char* value = text.c_str();
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, transfer.get(), &value),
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

namespace {

/// A dataset of dimensions `dims` (rank >= 1) of `type` from `data` (row-major), filtered when not
/// empty and `filtered` (HDF5 filters no variable-length data), in chunks of at most 65536 elements.
Handle write_nd(hid_t parent, const std::string& name, hid_t type, std::span<const hsize_t> dims,
                const void* data, bool filtered = true) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "create a dataspace");
  hsize_t count = 1;
  for (const hsize_t d : dims) count *= d;
  Handle plist;
  if (count > 0 && filtered) {
    std::vector<hsize_t> chunk(dims.begin(), dims.end());
    auto elements = [&chunk] {
      hsize_t n = 1;
      for (const hsize_t c : chunk) n *= c;
      return n;
    };
    while (elements() > 65536) {
      hsize_t& largest = *std::max_element(chunk.begin(), chunk.end());
      largest = (largest + 1) / 2;
    }
    // Level 1: on dati's data level 4 saves about 1 % more space for ~20 % more time.
    plist = create_filtered_plist(static_cast<int>(chunk.size()), chunk.data(), 1);
  } else {
    plist = Handle(H5Pcreate(H5P_DATASET_CREATE), "create a dataset property list");
    keep_attributes_compact(plist.get());
  }
  Handle dataset(H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                 "create dataset " + where(parent, name));
  if (count > 0) {
    check(H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
          "write dataset " + where(parent, name));
  }
  return dataset;
}

Handle write_1d(hid_t parent, const std::string& name, hid_t type, hsize_t count, const void* data,
                bool filtered = true) {
  return write_nd(parent, name, type, std::span<const hsize_t>(&count, 1), data, filtered);
}

}  // namespace

Handle write_vector(hid_t parent, const std::string& name, std::span<const double> values,
                    const std::string& unit) {
  Handle dataset = write_1d(parent, name, H5T_NATIVE_DOUBLE, values.size(), values.data());
  if (!unit.empty()) set_attribute(dataset.get(), "unit", unit);
  return dataset;
}

Handle write_int64_vector(hid_t parent, const std::string& name, std::span<const std::int64_t> values) {
  return write_1d(parent, name, H5T_NATIVE_INT64, values.size(), values.data());
}

Handle write_int8_vector(hid_t parent, const std::string& name, std::span<const std::int8_t> values) {
  return write_1d(parent, name, H5T_NATIVE_INT8, values.size(), values.data());
}

Handle write_double_array(hid_t parent, const std::string& name, std::span<const double> values,
                          std::span<const hsize_t> dims, const std::string& unit) {
  hsize_t count = 1;
  for (const hsize_t d : dims) count *= d;
  if (dims.empty() || count != values.size()) {
    throw IoError("HDF5: dataset " + where(parent, name) + ": " + std::to_string(values.size()) +
                  " values for a shape of " + std::to_string(count));
  }
  Handle dataset = write_nd(parent, name, H5T_NATIVE_DOUBLE, dims, values.data());
  if (!unit.empty()) set_attribute(dataset.get(), "unit", unit);
  return dataset;
}

Handle write_string_vector(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const auto& value : values) pointers.push_back(value.c_str());
  Handle type = string_type();
  return write_1d(parent, name, type.get(), values.size(), pointers.data(), false);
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

std::vector<double> read_double_array(hid_t parent, const std::string& name, int rank,
                                      std::vector<hsize_t>* shape) {
  return read_all<double>(parent, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, rank, rank, shape);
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

namespace {

/// Over n big-endian 16-bit words w_0 .. w_{n-1}: S = sum w_i and T = sum (n - i) w_i, modulo
/// 2^32. Eight lanes l take the words 8 g + l; per lane s_l = sum_g w and t_l = sum_g (G - g) w
/// (t += s after each group of eight), so that T = sum_l (8 t_l + (n - 8 G - l) s_l) plus the last
/// n - 8 G words' terms: adds only, in a loop the compiler vectorizes.
DATI_CPU_CLONES void fletcher_block(const unsigned char* data, std::uint32_t n, std::uint32_t& sum,
                                    std::uint32_t& weighted) {
  constexpr std::uint32_t kLanes = 8;
  const std::uint32_t groups = n / kLanes;
  std::array<std::uint32_t, kLanes> s{}, t{};
  for (std::uint32_t g = 0; g < groups; ++g) {
    const unsigned char* group = data + 2 * kLanes * g;
    for (std::uint32_t l = 0; l < kLanes; ++l) {
      s[l] += (static_cast<std::uint32_t>(group[2 * l]) << 8) | group[2 * l + 1];
      t[l] += s[l];
    }
  }
  std::uint32_t total = 0, weights = 0;
  for (std::uint32_t l = 0; l < kLanes; ++l) {
    total += s[l];
    weights += kLanes * t[l] + (n - kLanes * groups - l) * s[l];
  }
  for (std::uint32_t i = kLanes * groups; i < n; ++i) {
    const std::uint32_t w = (static_cast<std::uint32_t>(data[2 * i]) << 8) | data[2 * i + 1];
    total += w;
    weights += (n - i) * w;
  }
  sum = total;
  weighted = weights;
}

}  // namespace

std::uint32_t fletcher32(const void* data, std::size_t bytes) {
  // H5_checksum_fletcher32 block by block: over a block of n words its loop (sum1 += w_i;
  // sum2 += sum1) adds S = sum w_i to sum1 and n sum1 + T, T = sum (n - i) w_i, to sum2. Unsigned
  // 32-bit arithmetic wraps modulo 2^32 whatever the grouping, so the two sums are the loop's to
  // the bit.
  const auto* bytes_in = static_cast<const unsigned char*>(data);
  std::size_t words = bytes / 2;
  std::uint32_t sum1 = 0, sum2 = 0;
  while (words > 0) {
    const std::uint32_t block = words > 360 ? 360u : static_cast<std::uint32_t>(words);
    words -= block;
    std::uint32_t s = 0, t = 0;
    fletcher_block(bytes_in, block, s, t);
    bytes_in += 2 * block;
    sum2 += block * sum1 + t;
    sum1 += s;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  if (bytes % 2 != 0) {
    sum1 += static_cast<std::uint32_t>(*bytes_in) << 8;
    sum2 += sum1;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  sum1 = (sum1 & 0xffff) + (sum1 >> 16);
  sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  return (sum2 << 16) | sum1;
}

AppendableDataset::AppendableDataset(hid_t parent, const std::string& name, Type type, std::size_t width,
                                     std::size_t chunk_rows, int deflate_level, Shape shape)
    : type_(type),
      width_(width),
      rank_(shape == Shape::Table || width != 1 ? 2 : 1),
      chunk_rows_(std::max<std::size_t>(chunk_rows, 1)),
      name_(name) {
  constexpr std::size_t kDirectChunkBytes = std::size_t{1} << 20;
  const std::size_t chunk_bytes = chunk_rows_ * width * 8;
  direct_ = deflate_level <= 0 && width >= 1 && chunk_bytes <= kDirectChunkBytes;
  if (direct_) staging_.resize(chunk_bytes + 4);
  const int rank = rank_;
  const std::array<hsize_t, 2> initial{0, width};
  const std::array<hsize_t, 2> maximum{H5S_UNLIMITED, width};
  const std::array<hsize_t, 2> chunk{std::max<std::size_t>(chunk_rows, 1), std::max<std::size_t>(width, 1)};
  Handle space(H5Screate_simple(rank, initial.data(), maximum.data()), "create a dataspace for " + name);
  Handle plist = create_filtered_plist(rank, chunk.data(), deflate_level);
  const hid_t file_type = type == Type::Double ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  dataset_ =
      Handle(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
             "create dataset " + where(parent, name));
}

void AppendableDataset::append(const void* data, std::size_t rows) {
  if (rows == 0) return;
  const std::array<hsize_t, 2> extent{rows_ + rows, width_};
  check_lazily(H5Dset_extent(dataset_.get(), extent.data()),
               [&] { return "extend dataset " + where(dataset_.get(), name_); });
  const auto* bytes = static_cast<const unsigned char*>(data);
  const std::size_t row_bytes = width_ * 8;  // native double or int64
  if (!direct_) {
    write_rows(bytes, rows_, rows);
    rows_ += rows;
    return;
  }
  // The rows up to the next chunk's start (into the chunk already stored: through H5Dwrite, which
  // reads it back), then chunk by chunk from its start, the last one padded with zeros.
  const std::size_t head = std::min(rows, (chunk_rows_ - rows_ % chunk_rows_) % chunk_rows_);
  if (head > 0) write_rows(bytes, rows_, head);
  for (std::size_t done = head; done < rows; done += chunk_rows_)
    write_chunk(bytes + done * row_bytes, rows_ + done, std::min(chunk_rows_, rows - done));
  rows_ += rows;
}

void AppendableDataset::write_rows(const unsigned char* data, std::size_t first, std::size_t rows) {
  Handle file_space(H5Dget_space(dataset_.get()), "read the shape of " + name_);
  const std::array<hsize_t, 2> start{first, 0};
  const std::array<hsize_t, 2> count{rows, width_};
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "select rows of " + name_);
  Handle memory_space(H5Screate_simple(rank_, count.data(), nullptr), "create a dataspace for " + name_);
  const hid_t memory_type = type_ == Type::Double ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  check_lazily(H5Dwrite(dataset_.get(), memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data),
               [&] { return "write rows of dataset " + where(dataset_.get(), name_); });
}

void AppendableDataset::write_chunk(const unsigned char* data, std::size_t first, std::size_t rows) {
  // The chunk as the fletcher32 filter leaves it: its bytes (the rows past `rows` zero), then their
  // checksum little-endian.
  const std::size_t chunk_bytes = staging_.size() - 4;
  const std::size_t row_bytes = width_ * 8;
  std::copy(data, data + rows * row_bytes, staging_.begin());
  std::fill(staging_.begin() + static_cast<std::ptrdiff_t>(rows * row_bytes),
            staging_.begin() + static_cast<std::ptrdiff_t>(chunk_bytes), static_cast<unsigned char>(0));
  const std::uint32_t checksum = fletcher32(staging_.data(), chunk_bytes);
  for (std::size_t k = 0; k < 4; ++k)
    staging_[chunk_bytes + k] = static_cast<unsigned char>((checksum >> (8 * k)) & 0xffu);
  const std::array<hsize_t, 2> offset{first, 0};
  check_lazily(
      H5Dwrite_chunk(dataset_.get(), H5P_DEFAULT, 0, offset.data(), staging_.size(), staging_.data()),
      [&] { return "write rows of dataset " + where(dataset_.get(), name_); });
}

}  // namespace dati::io::h5
