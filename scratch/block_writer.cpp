// The writing side of the store: see block_writer.hpp for the contract.
#include "scratch/block_writer.hpp"

#include <algorithm>
#include <cstring>
#include <mutex>

#include "scratch/block_format.hpp"

namespace dati::scratch::detail {

BlockWriter::BlockWriter(std::size_t block_bytes, MemoryBlocks& memory)
    : block_bytes_(block_bytes), memory_(&memory) {}

BlockWriter::BlockWriter(std::size_t block_bytes, BufferPool& pool, IoWorker& worker, const BlockFile& file)
    : block_bytes_(block_bytes), pool_(&pool), worker_(&worker), file_(&file) {}

std::byte* BlockWriter::place_record(std::size_t size) {
  const std::size_t footprint = kRecordHeaderBytes + padded_to_8(size);
  if (!fill_ || fill_used_ + footprint > block_bytes_) {
    if (fill_) finish_block();
    start_block();
  }
  const RecordHeader header{static_cast<std::uint32_t>(size), fill_last_};
  std::memcpy(fill_ + fill_used_, &header, sizeof header);
  fill_last_ = fill_used_;
  const std::uint32_t payload = fill_used_ + static_cast<std::uint32_t>(kRecordHeaderBytes);
  std::memset(fill_ + payload + size, 0, padded_to_8(size) - size);  // deterministic padding
  fill_used_ += static_cast<std::uint32_t>(footprint);
  ++fill_count_;
  ++records_;
  payload_bytes_ += size;
  last_location_ = RecordLocation{blocks_ - 1, payload};
  return fill_ + payload;
}

void BlockWriter::start_block() {
  if (memory_) {
    fill_ = memory_->provide(blocks_);  // a block kept by clear() when there is one
  } else {
    std::unique_lock lock(worker_->mutex());
    fill_buffer_ = pool_->claim(lock, -1, -1, true);
    fill_ = pool_->start_filling(fill_buffer_, static_cast<std::int64_t>(blocks_));
  }
  fill_used_ = static_cast<std::uint32_t>(kBlockHeaderBytes);
  fill_count_ = 0;
  fill_last_ = 0;
  ++blocks_;
}

void BlockWriter::finish_block() {
  BlockHeader header;
  header.record_count = fill_count_;
  header.used_bytes = fill_used_;
  header.last_record = fill_last_;
  header.block_index = blocks_ - 1;
  store_block_header(fill_, header);  // checksum 0: memory mode computes none
  if (pool_) {
    std::unique_lock lock(worker_->mutex());
    pool_->write(fill_buffer_, lock);  // the checksum is computed by whoever writes the block
  }
  fill_ = nullptr;
}

void BlockWriter::seal() {
  if (fill_) finish_block();
  if (!pool_) return;
  std::unique_lock lock(worker_->mutex());
  worker_->wait_for_all(lock);
  worker_->rethrow_failure();
  // Every block [0, blocks) is now in the file. A cleared store refilled with fewer blocks drops
  // the stale ones beyond (truncating never extends: the file holds at least `blocks` blocks).
  if (file_blocks_ > blocks_) file_->truncate_to(blocks_);
  file_blocks_ = blocks_;
}

void BlockWriter::clear() {
  file_blocks_ = std::max(file_blocks_, blocks_);  // blocks [0, blocks) may have been written
  blocks_ = 0;
  records_ = 0;
  payload_bytes_ = 0;
  fill_ = nullptr;
  fill_buffer_ = 0;
  fill_used_ = 0;
  fill_count_ = 0;
  fill_last_ = 0;
  last_location_ = RecordLocation{};
}

}  // namespace dati::scratch::detail
