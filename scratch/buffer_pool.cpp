// The file-mode block buffers and their LRU: see buffer_pool.hpp for the contract.
#include "scratch/buffer_pool.hpp"

namespace dati::scratch::detail {

BufferPool::BufferPool(std::size_t block_bytes, std::size_t limit)
    : block_bytes_(block_bytes), limit_(limit), arena_(block_bytes, limit) {}

std::optional<std::size_t> BufferPool::find(std::int64_t block) const {
  for (std::size_t i = 0; i < buffers_.size(); ++i) {
    const Buffer& buffer = buffers_[i];
    if (buffer.block == block &&
        (buffer.state == BufferState::ready || buffer.state == BufferState::reading)) {
      return i;
    }
  }
  return std::nullopt;
}

std::size_t BufferPool::claim(std::unique_lock<std::mutex>& lock, std::int64_t window_low,
                              std::int64_t window_high, bool wait) {
  for (;;) {
    worker_->rethrow_failure();
    for (std::size_t i = 0; i < buffers_.size(); ++i) {
      if (buffers_[i].state == BufferState::empty) return i;
    }
    if (buffers_.size() < limit_) {
      buffers_.push_back(Buffer{arena_.allocate()});
      worker_->add_job_slot(lock);
      return buffers_.size() - 1;
    }
    std::size_t best = limit_;
    for (std::size_t i = 0; i < buffers_.size(); ++i) {
      const Buffer& buffer = buffers_[i];
      const bool evictable =
          buffer.state == BufferState::ready && (buffer.block < window_low || buffer.block > window_high);
      if (evictable && (best == limit_ || buffer.last_use < buffers_[best].last_use)) best = i;
    }
    if (best != limit_ || !wait) return best;
    worker_->wait_for_a_job(lock);
  }
}

std::byte* BufferPool::start_filling(std::size_t index, std::int64_t block) {
  Buffer& buffer = buffers_[index];
  buffer.state = BufferState::filling;
  buffer.block = block;
  return buffer.bytes;
}

void BufferPool::write(std::size_t index, std::unique_lock<std::mutex>& lock) {
  buffers_[index].state = BufferState::writing;
  buffers_[index].last_use = ++use_clock_;
  submit(index, IoOperation::write, lock);
}

void BufferPool::read(std::size_t index, std::int64_t block, std::uint64_t last_use,
                      std::unique_lock<std::mutex>& lock) {
  buffers_[index].state = BufferState::reading;
  buffers_[index].block = block;
  buffers_[index].last_use = last_use;
  submit(index, IoOperation::read, lock);
}

void BufferPool::submit(std::size_t index, IoOperation operation, std::unique_lock<std::mutex>& lock) {
  const Buffer& buffer = buffers_[index];
  worker_->submit(IoJob{buffer.bytes, static_cast<std::uint64_t>(buffer.block), operation, index}, lock);
}

void BufferPool::wait_until_loaded(std::size_t index, std::unique_lock<std::mutex>& lock) {
  const Buffer& buffer = buffers_[index];
  worker_->wait_until(lock, [&] { return buffer.state != BufferState::reading; });
}

void BufferPool::reset(std::unique_lock<std::mutex>& lock) {
  static_cast<void>(lock);
  for (Buffer& buffer : buffers_) {
    buffer.state = BufferState::empty;
    buffer.block = -1;
    buffer.last_use = 0;
  }
  use_clock_ = 0;
}

void BufferPool::job_finished(const IoJob& job, bool succeeded) {
  Buffer& buffer = buffers_[job.tag];
  buffer.state = succeeded ? BufferState::ready : BufferState::empty;
  if (!succeeded) buffer.block = -1;
}

}  // namespace dati::scratch::detail
