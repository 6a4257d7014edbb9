#pragma once
// The one error the model throws for input it cannot accept: which key, the value it was given and
// what is allowed. Its what() reads "<key> = <value>: <allowed>" (the key's part is left out when
// no single key is to blame); io/ maps key() to the file and line that set it.

#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dati::model {

class InputError : public std::invalid_argument {
 public:
  /// `key`: the input key in its dotted form ("track.sleepers", "irregularity.2.depth"), or "" when
  /// the input as a whole is refused. `value`: as the model received it, printed. `allowed`: what
  /// would be accepted, and why, in words ("expected >= 3 (sleepers)").
  InputError(std::string key, std::string value, std::string allowed)
      : std::invalid_argument(key.empty() ? allowed : key + " = " + value + ": " + allowed),
        key_(std::move(key)),
        value_(std::move(value)),
        allowed_(std::move(allowed)) {}
  /// For a message that names its key in its own words ("sleeper.heights has 3 values: ..."): what()
  /// is `message` as given; key(), value() and allowed() as above.
  InputError(std::string key, std::string value, std::string allowed, const std::string& message)
      : std::invalid_argument(message),
        key_(std::move(key)),
        value_(std::move(value)),
        allowed_(std::move(allowed)),
        own_words_(true) {}

  const std::string& key() const noexcept { return key_; }
  const std::string& value() const noexcept { return value_; }
  const std::string& allowed() const noexcept { return allowed_; }
  /// True when what() is a message of its own (the four-argument form), not "key = value: allowed".
  bool in_own_words() const noexcept { return own_words_; }

 private:
  std::string key_;
  std::string value_;
  std::string allowed_;
  bool own_words_ = false;
};

/// A real as the input files print it: the shortest text that reads back to the same double
/// (std::to_chars; "0.25", "1e-05", "inf"). The same text as io's format_real.
inline std::string shown_real(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (error != std::errc{}) return "nan";
  return std::string(buffer, end);
}

/// A list of reals as the input files print it: shown_real of each, joined by ", " ("" when empty).
inline std::string shown_reals(const std::vector<double>& values) {
  std::string joined;
  for (const double x : values) joined += (joined.empty() ? "" : ", ") + shown_real(x);
  return joined;
}

/// A value as std::ostream prints it by default (6 significant digits: "0.0142", "1e+06"), the
/// form of the model's messages that compute the value they show.
template <class T>
std::string shown_default(const T& value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

}  // namespace dati::model
