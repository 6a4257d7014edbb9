#pragma once
// Internal to scratch/: the store's I/O engine. Performs block jobs (write or read one block through
// BlockFile) and page-cache advice, either on one background thread (threaded) or at once on the
// caller's thread, and hands errors back to the caller. Knows jobs, not buffers: whoever submits a
// job owns its bytes until the job's JobListener hears that it finished.
//
// Threading: one mutex (mutex()) guards the worker's queue and counters and, by convention, every
// piece of state the store shares with the I/O thread (the buffer pool's table): members that take
// a `std::unique_lock<std::mutex>&` must be called with it held. The background thread takes the
// lock only between jobs, never while it reads or writes, checksums or advises.
// Failure: the first error of any job is kept (failure()) and the worker stays failed: queued jobs
// are then finished without I/O, every rethrow_failure() throws that error again, on the caller's
// thread, and failed() (an atomic, readable without the lock) becomes true.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "scratch/block_file.hpp"

namespace dati::scratch::detail {

enum class IoOperation { write, read };

/// One block to move. `data` (block_bytes) belongs to the worker from submit() until the job is
/// reported finished; `tag` is the submitter's name for it (a buffer index).
struct IoJob {
  std::byte* data = nullptr;
  std::uint64_t block = 0;
  IoOperation operation = IoOperation::write;
  std::size_t tag = 0;
};

/// Told, with the worker's mutex held, that a job finished: succeeded is false after an error or
/// when the job was dropped because an earlier one failed (then `data` holds nothing useful).
class JobListener {
 public:
  virtual void job_finished(const IoJob& job, bool succeeded) = 0;

 protected:
  ~JobListener() = default;
};

class IoWorker {
 public:
  /// threaded: start the background thread (the store has two or more buffers); otherwise every
  /// job runs inside submit(). `file` and `listener` must outlive the worker.
  IoWorker(const BlockFile& file, JobListener& listener, bool threaded);
  ~IoWorker();  ///< stops and joins the thread; jobs still queued are abandoned (the store is going)
  IoWorker(const IoWorker&) = delete;
  IoWorker& operator=(const IoWorker&) = delete;

  std::mutex& mutex() const { return mutex_; }
  bool threaded() const { return worker_.joinable(); }

  /// Room for one more job in the queue: called once per buffer the submitter adds (each buffer is
  /// queued at most once, so the queue never needs more slots than there are buffers).
  void add_job_slot(std::unique_lock<std::mutex>& lock);
  /// Queues a job (threaded) or performs it now; in the synchronous case an error is recorded,
  /// reported to the listener and rethrown.
  void submit(const IoJob& job, std::unique_lock<std::mutex>& lock);
  /// Page-cache advice for runs of blocks: queued for the thread, given between its jobs (dropped
  /// beyond kMaxPendingAdvice runs), or given now without a thread, with the lock released.
  void advise(const BlockRun* runs, std::size_t count, std::unique_lock<std::mutex>& lock);

  /// Waits for any job to finish (a notification of the thread; may wake spuriously).
  void wait_for_a_job(std::unique_lock<std::mutex>& lock) { job_done_.wait(lock); }
  /// Waits until `done()` holds or the worker failed.
  template <class Predicate>
  void wait_until(std::unique_lock<std::mutex>& lock, Predicate done) {
    job_done_.wait(lock, [&] { return failure_ != nullptr || done(); });
  }
  /// Waits until no job is queued or running (also after a failure: the queue drains without I/O).
  void wait_for_all(std::unique_lock<std::mutex>& lock);
  /// Forgets the counters and the queue (clear(); call only after wait_for_all).
  void reset(std::unique_lock<std::mutex>& lock);

  bool failed() const { return failed_.load(std::memory_order_acquire); }
  /// Rethrows the first error, if any (lock held, or the worker known to be idle).
  void rethrow_failure() const {
    if (failure_) std::rethrow_exception(failure_);
  }
  std::uint64_t bytes_written(std::unique_lock<std::mutex>&) const { return bytes_written_; }
  std::uint64_t bytes_read(std::unique_lock<std::mutex>&) const { return bytes_read_; }

  static constexpr std::size_t kMaxPendingAdvice = 16;

 private:
  void run(const IoJob& job) const;
  void finish(const IoJob& job, std::exception_ptr error, bool skipped);
  void loop();

  const BlockFile& file_;
  JobListener& listener_;
  mutable std::mutex mutex_;
  std::condition_variable work_available_;  ///< caller -> I/O thread
  std::condition_variable job_done_;        ///< I/O thread -> caller
  std::vector<IoJob> queue_;                ///< ring, one slot per buffer
  std::size_t queue_head_ = 0;
  std::size_t queue_size_ = 0;
  std::size_t jobs_in_flight_ = 0;  ///< queued or being performed
  BlockRun pending_advice_[kMaxPendingAdvice];
  std::size_t pending_advice_count_ = 0;
  std::uint64_t bytes_written_ = 0;
  std::uint64_t bytes_read_ = 0;
  bool stopping_ = false;
  std::exception_ptr failure_;  ///< the first error; set once, never cleared
  std::atomic<bool> failed_{false};
  std::thread worker_;  ///< last: started when every other member exists
};

}  // namespace dati::scratch::detail
