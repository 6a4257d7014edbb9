// Whole blocks to and from the scratch file: see block_file.hpp for the contract.
#include "scratch/block_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "scratch/block_format.hpp"

namespace dati::scratch::detail {

BlockFile::BlockFile(const StoreOptions& options)
    : block_bytes_(options.block_bytes),
      corrupt_block_(options.faults.corrupt_block),
      file_(options.directory, options.name, options.allow_tmpfs, options.faults) {}

void BlockFile::write_block(std::byte* data, std::uint64_t block) const {
  BlockHeader header = load_block_header(data);
  header.checksum = block_checksum(data, header.used_bytes);
  store_block_header(data, header);
  const std::uint64_t offset = block * block_bytes_;
  if (static_cast<std::int64_t>(block) == corrupt_block_) {
    // Test hook: the file gets one flipped byte in the middle of the records; the buffer keeps the
    // good copy.
    const std::size_t victim = (kBlockHeaderBytes + header.used_bytes) / 2;
    data[victim] ^= std::byte{0x5a};
    try {
      file_.write_exactly(data, block_bytes_, offset, block);
    } catch (...) {
      data[victim] ^= std::byte{0x5a};
      throw;
    }
    data[victim] ^= std::byte{0x5a};
    return;
  }
  file_.write_exactly(data, block_bytes_, offset, block);
}

void BlockFile::read_block(std::byte* data, std::uint64_t block) const {
  const std::uint64_t offset = block * block_bytes_;
  file_.read_exactly(data, block_bytes_, offset, block);
  const BlockHeader header = load_block_header(data);
  // The error context is built only on failure: a successful read allocates nothing.
  const auto where = [&] {
    return "block " + std::to_string(block) + " at offset " + std::to_string(offset) + " of " +
           file_.path().string();
  };
  const bool header_sane =
      header.magic == kBlockMagic && header.block_index == block && header.used_bytes >= kBlockHeaderBytes &&
      header.used_bytes <= block_bytes_ && header.used_bytes % 8 == 0 && header.record_count >= 1 &&
      header.last_record >= kBlockHeaderBytes && header.last_record + kRecordHeaderBytes <= header.used_bytes;
  if (!header_sane) {
    throw ScratchError("scratch: corrupt header in " + where() + " (magic " + std::to_string(header.magic) +
                           ", block index " + std::to_string(header.block_index) + ", used bytes " +
                           std::to_string(header.used_bytes) + "): " + std::strerror(EIO),
                       file_.path(), offset, EIO);
  }
  const std::uint64_t computed = block_checksum(data, header.used_bytes);
  if (computed != header.checksum) {
    char values[80];
    std::snprintf(values, sizeof values,
                  " (stored %016llx, computed %016llx): ", static_cast<unsigned long long>(header.checksum),
                  static_cast<unsigned long long>(computed));
    throw ScratchError("scratch: checksum mismatch in " + where() + values + std::strerror(EIO), file_.path(),
                       offset, EIO);
  }
}

void BlockFile::advise(const BlockRun* runs, std::size_t count) const noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    file_.advise_will_need(static_cast<std::uint64_t>(runs[i].first) * block_bytes_,
                           static_cast<std::uint64_t>(runs[i].count) * block_bytes_);
  }
}

void BlockFile::truncate_to(std::uint64_t blocks) const {
  file_.truncate(blocks * block_bytes_);
}

}  // namespace dati::scratch::detail
