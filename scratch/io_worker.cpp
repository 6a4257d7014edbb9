// The store's I/O engine: see io_worker.hpp for the contract.
#include "scratch/io_worker.hpp"

#include <algorithm>
#include <iterator>

namespace dati::scratch::detail {

IoWorker::IoWorker(const BlockFile& file, JobListener& listener, bool threaded)
    : file_(file), listener_(listener) {
  if (threaded) worker_ = std::thread([this] { loop(); });
}

IoWorker::~IoWorker() {
  if (!worker_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_available_.notify_all();
  worker_.join();
}

void IoWorker::add_job_slot(std::unique_lock<std::mutex>& lock) {
  static_cast<void>(lock);
  // The waiting entries move, in order, to the front of the longer ring.
  std::rotate(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_), queue_.end());
  queue_head_ = 0;
  queue_.push_back(IoJob{});
}

void IoWorker::submit(const IoJob& job, std::unique_lock<std::mutex>& lock) {
  static_cast<void>(lock);
  if (threaded()) {
    queue_[(queue_head_ + queue_size_) % queue_.size()] = job;
    ++queue_size_;
    ++jobs_in_flight_;
    work_available_.notify_one();
    return;
  }
  try {
    run(job);
  } catch (...) {
    finish(job, std::current_exception(), false);
    throw;
  }
  finish(job, nullptr, false);
}

void IoWorker::advise(const BlockRun* runs, std::size_t count, std::unique_lock<std::mutex>& lock) {
  if (count == 0) return;
  if (threaded()) {
    for (std::size_t i = 0; i < count && pending_advice_count_ < std::size(pending_advice_); ++i) {
      pending_advice_[pending_advice_count_++] = runs[i];
    }
    work_available_.notify_one();
    return;
  }
  lock.unlock();
  file_.advise(runs, count);
  lock.lock();
}

void IoWorker::wait_for_all(std::unique_lock<std::mutex>& lock) {
  job_done_.wait(lock, [&] { return jobs_in_flight_ == 0; });
}

void IoWorker::reset(std::unique_lock<std::mutex>& lock) {
  static_cast<void>(lock);
  queue_head_ = 0;
  queue_size_ = 0;
  bytes_written_ = 0;
  bytes_read_ = 0;
}

void IoWorker::run(const IoJob& job) const {
  if (job.operation == IoOperation::write) {
    file_.write_block(job.data, job.block);
  } else {
    file_.read_block(job.data, job.block);
  }
}

// With the lock held: records the first error, counts the bytes moved, tells the listener.
void IoWorker::finish(const IoJob& job, std::exception_ptr error, bool skipped) {
  if (error && !failure_) {
    failure_ = error;
    failed_.store(true, std::memory_order_release);
  }
  const bool succeeded = !error && !skipped;
  if (succeeded) (job.operation == IoOperation::write ? bytes_written_ : bytes_read_) += file_.block_bytes();
  listener_.job_finished(job, succeeded);
}

void IoWorker::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    work_available_.wait(lock, [&] { return stopping_ || queue_size_ > 0 || pending_advice_count_ > 0; });
    if (stopping_) return;
    if (queue_size_ == 0) {  // advice only, after the jobs (a job may be what the caller waits for)
      BlockRun runs[kMaxPendingAdvice];
      const std::size_t count = pending_advice_count_;
      std::copy(pending_advice_, pending_advice_ + count, runs);
      pending_advice_count_ = 0;
      const bool skip = failure_ != nullptr;
      lock.unlock();
      if (!skip) file_.advise(runs, count);
      lock.lock();
      continue;
    }
    const IoJob job = queue_[queue_head_];
    queue_head_ = (queue_head_ + 1) % queue_.size();
    --queue_size_;
    const bool skip = failure_ != nullptr;  // after a failure, drain the queue without I/O
    lock.unlock();
    std::exception_ptr error;
    if (!skip) {
      try {
        run(job);
      } catch (...) {
        error = std::current_exception();
      }
    }
    lock.lock();
    finish(job, error, skip);
    --jobs_in_flight_;
    job_done_.notify_all();
  }
}

}  // namespace dati::scratch::detail
