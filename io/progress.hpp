#pragma once
// Progress of a dynamic run on stderr (RunControl::progress):
//   Style::Bar    (stderr is a terminal) one line redrawn in place at most every 0.1 s:
//                 "[=======>     ]  45.0 %  2729/6063 steps  5120 steps/s  ETA 0:01"
//   Style::Lines  (stderr is a file or a pipe) one plain line each time another 10 % is done:
//                 "dati: 10 % (606 of 6063 steps, 5120 steps/s, ETA 0:02)"
//   Style::None   (--quiet) nothing.
// The rate counts steps since the first update (the factorization is not in it; the first update
// is its origin, so it prints no rate); the ETA is the
// remaining steps at that rate. Cheap per step: the clock is read only when something may be
// printed (Lines: at a 10 % mark; Bar: every 64 steps and at the end). Nothing is allocated per step.

#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace dati::io {

class ProgressMeter {
 public:
  enum class Style { Bar, Lines, None };
  ProgressMeter(std::ostream& err, Style style);

  /// After step `step` of `steps` (1 .. steps), at the current time.
  void update(std::int64_t step, std::int64_t steps);
  /// The same at an explicit time: `elapsed_seconds` since the meter was made (for tests).
  void update_at(std::int64_t step, std::int64_t steps, double elapsed_seconds);
  /// Ends the bar's line (Style::Bar, once something was drawn); call once after the run.
  void finish();

  /// The style for a stderr that is / is not a terminal, and --quiet.
  static Style style_for(bool is_terminal, bool quiet);

 private:
  void draw_bar(std::int64_t step, std::int64_t steps, double elapsed);
  void print_line(std::int64_t step, std::int64_t steps, double elapsed, int percent);

  std::ostream& err_;
  Style style_;
  std::chrono::steady_clock::time_point started_;
  bool first_ = true;
  std::int64_t first_step_ = 0;
  double first_seconds_ = 0.0;
  int next_decile_ = 1;      ///< Lines: the next 10 % mark to print
  double last_draw_ = -1.0;  ///< Bar: when it was last drawn, s
  bool drawn_ = false;
};

/// "0:07", "12:05", "1:02:03" for a number of seconds (rounded up).
std::string format_duration(double seconds);
/// "H:MM:SS" always (seconds rounded up), the form Slurm's --time takes; "?" as above.
std::string format_hours_minutes_seconds(double seconds);

}  // namespace dati::io
