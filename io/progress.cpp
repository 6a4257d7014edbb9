#include "io/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

namespace dati::io {

ProgressMeter::ProgressMeter(std::ostream& err, Style style)
    : err_(err), style_(style), started_(std::chrono::steady_clock::now()) {}

ProgressMeter::Style ProgressMeter::style_for(bool is_terminal, bool quiet) {
  if (quiet) return Style::None;
  return is_terminal ? Style::Bar : Style::Lines;
}

void ProgressMeter::update(std::int64_t step, std::int64_t steps) {
  if (style_ == Style::None || steps <= 0) return;
  if (style_ == Style::Lines && !first_ && step * 10 < next_decile_ * steps) return;
  if (style_ == Style::Bar && !first_ && step % 64 != 0 && step != steps) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  update_at(step, steps, elapsed);
}

void ProgressMeter::update_at(std::int64_t step, std::int64_t steps, double elapsed_seconds) {
  if (style_ == Style::None || steps <= 0) return;
  if (first_) {
    first_ = false;
    first_step_ = step;
    first_seconds_ = elapsed_seconds;
  }
  if (style_ == Style::Lines) {
    // One line per 10 % mark reached (several marks at once print the last one only).
    const std::int64_t decile = std::min<std::int64_t>(10, step * 10 / steps);
    if (decile >= next_decile_) {
      print_line(step, steps, elapsed_seconds, static_cast<int>(decile) * 10);
      next_decile_ = static_cast<int>(decile) + 1;
    }
    return;
  }
  if (step == steps || last_draw_ < 0.0 || elapsed_seconds - last_draw_ >= 0.1) {
    draw_bar(step, steps, elapsed_seconds);
    last_draw_ = elapsed_seconds;
  }
}

namespace {
/// Steps per second since the first update, 0 before any time has passed.
double rate_of(std::int64_t steps_done, double seconds) {
  return seconds > 0.0 ? static_cast<double>(steps_done) / seconds : 0.0;
}
}  // namespace

void ProgressMeter::draw_bar(std::int64_t step, std::int64_t steps, double elapsed) {
  constexpr int kWidth = 30;
  const double fraction = std::clamp(static_cast<double>(step) / static_cast<double>(steps), 0.0, 1.0);
  const int filled = static_cast<int>(fraction * kWidth);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '=' : (i == filled ? '>' : ' ');
  bar[kWidth] = '\0';
  const double rate = rate_of(step - first_step_, elapsed - first_seconds_);
  const std::string eta =
      rate > 0.0 ? format_duration(static_cast<double>(steps - step) / rate) : std::string("?");
  char line[160];
  std::snprintf(line, sizeof line, "\r[%s] %5.1f %%  %lld/%lld steps  %.0f steps/s  ETA %s ", bar,
                100.0 * fraction, static_cast<long long>(step), static_cast<long long>(steps), rate,
                eta.c_str());
  err_ << line << std::flush;
  drawn_ = true;
}

void ProgressMeter::print_line(std::int64_t step, std::int64_t steps, double elapsed, int percent) {
  const double rate = rate_of(step - first_step_, elapsed - first_seconds_);
  char line[160];
  if (rate > 0.0) {
    std::snprintf(line, sizeof line, "dati: %d %% (%lld of %lld steps, %.0f steps/s, ETA %s)\n", percent,
                  static_cast<long long>(step), static_cast<long long>(steps), rate,
                  format_duration(static_cast<double>(steps - step) / rate).c_str());
  } else {
    std::snprintf(line, sizeof line, "dati: %d %% (%lld of %lld steps)\n", percent,
                  static_cast<long long>(step), static_cast<long long>(steps));
  }
  err_ << line << std::flush;
}

void ProgressMeter::finish() {
  if (style_ == Style::Bar && drawn_) err_ << '\n' << std::flush;
  drawn_ = false;
}

std::string format_hours_minutes_seconds(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const auto total = static_cast<long long>(std::ceil(seconds));
  char text[48];
  std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60, total % 60);
  return text;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const auto total = static_cast<long long>(std::ceil(seconds));
  const long long hours = total / 3600, minutes = total / 60 % 60, secs = total % 60;
  char text[48];
  if (hours > 0) {
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", hours, minutes, secs);
  } else {
    std::snprintf(text, sizeof text, "%lld:%02lld", minutes, secs);
  }
  return text;
}

}  // namespace dati::io
