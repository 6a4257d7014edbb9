#include "io/signals.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "io/cli.hpp"
#include "scratch/record_store.hpp"

namespace dati::io {
namespace {

static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

// The handler's state (see the header: the one process-wide state of io/).
std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_signals_received{0};
std::atomic<int> g_first_signal{0};
std::atomic<bool> g_guard_active{false};

struct sigaction g_previous_int {};
struct sigaction g_previous_term {};
struct sigaction g_previous_hup {};
struct sigaction g_previous_pipe {};

void say(const char* text) noexcept {
  const std::size_t length = std::strlen(text);
  // Nothing to do if stderr is gone; the result is ignored on purpose.
  const ssize_t written = ::write(STDERR_FILENO, text, length);
  static_cast<void>(written);
}

extern "C" void on_interrupt(int number) {
  const int saved_errno = errno;
  if (g_signals_received.fetch_add(1) == 0) {
    g_first_signal.store(number);
    g_stop_requested.store(true);
    say(number == SIGTERM  ? "\ndati: SIGTERM: finishing the current step and writing the results (a "
                             "second signal stops at once)\n"
        : number == SIGHUP ? "\ndati: SIGHUP (the terminal closed): finishing the current step and "
                             "writing the results (a second signal stops at once)\n"
                           : "\ndati: interrupted: finishing the current step and writing the results "
                             "(a second Ctrl-C stops at once)\n");
    errno = saved_errno;
    return;
  }
  scratch::remove_all_scratch_files();
  say("\ndati: second signal: stopped at once; scratch files removed, this run's results stay "
      "incomplete under their .partial names, earlier results are untouched\n");
  _exit(kExitInterrupted);
}

void install(int number, struct sigaction* previous) {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // an interrupted read/write resumes; the run polls the flag
  if (sigaction(number, &action, previous) != 0) {
    throw std::runtime_error(std::string("cannot install the signal handler: ") + std::strerror(errno));
  }
}

}  // namespace

InterruptGuard::InterruptGuard() {
  if (g_guard_active.exchange(true)) throw std::logic_error("InterruptGuard: one guard at a time");
  g_stop_requested.store(false);
  g_signals_received.store(0);
  g_first_signal.store(0);
  install(SIGINT, &g_previous_int);
  install(SIGTERM, &g_previous_term);
  install(SIGHUP, &g_previous_hup);
  // A closed terminal or pipe must not kill the run half-written: writes to it fail (EPIPE), and
  // are ignored, instead.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  if (sigaction(SIGPIPE, &ignore, &g_previous_pipe) != 0) {
    throw std::runtime_error(std::string("cannot ignore SIGPIPE: ") + std::strerror(errno));
  }
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  sigaction(SIGHUP, &g_previous_hup, nullptr);
  sigaction(SIGPIPE, &g_previous_pipe, nullptr);
  g_guard_active.store(false);
}

const std::atomic<bool>* InterruptGuard::stop_flag() const {
  return &g_stop_requested;
}

int InterruptGuard::signal_number() const {
  return g_first_signal.load();
}

}  // namespace dati::io
