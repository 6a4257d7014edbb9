#pragma once
// The one error the model throws for input it cannot accept: which key, the value it was given and
// what is allowed. Its what() reads "<key> = <value>: <allowed>" (the key's part is left out when
// no single key is to blame); io/ maps key() to the file and line that set it.

#include <stdexcept>
#include <string>
#include <utility>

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

  const std::string& key() const noexcept { return key_; }
  const std::string& value() const noexcept { return value_; }
  const std::string& allowed() const noexcept { return allowed_; }

 private:
  std::string key_;
  std::string value_;
  std::string allowed_;
};

}  // namespace dati::model
