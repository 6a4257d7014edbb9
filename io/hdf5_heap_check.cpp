// The global-heap check of variable-length string data (check_global_heaps and the per-dataset
// reference check), read straight from the file before HDF5 follows any reference.
#include "io/hdf5_file.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "io/hdf5_detail.hpp"

namespace dati::io::h5 {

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

}  // namespace

namespace detail {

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

}  // namespace detail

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

}  // namespace dati::io::h5
