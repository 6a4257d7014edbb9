#include "io/config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include <boost/program_options.hpp>

#include "io/profile_csv.hpp"
#include "io/version.hpp"
#include "model/irregularity.hpp"
#include "model/rail_irregularities.hpp"
#include "model/random_profile.hpp"
#include "model/track.hpp"
#include "model/track_defects.hpp"
#include "model/train.hpp"
#include "model/wheel_defects.hpp"
#include "solver/dynamic_analysis.hpp"

namespace dati::io {
namespace {

namespace po = boost::program_options;
using model::Config;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

/// The length of the valid, visible UTF-8 sequence of 2 to 4 bytes at text[i], or 0 when there is
/// none.
std::size_t utf8_sequence(const std::string& text, std::size_t i) {
  const auto lead = static_cast<unsigned char>(text[i]);
  const std::size_t length = lead >= 0xC2 && lead <= 0xDF   ? 2
                             : lead >= 0xE0 && lead <= 0xEF ? 3
                             : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                            : 0;
  if (length == 0 || i + length > text.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return 0;
  }
  // Invisible ones are escaped too: the C1 controls U+0080 .. U+009F and the byte-order mark U+FEFF.
  const auto second = static_cast<unsigned char>(text[i + 1]);
  if (lead == 0xC2 && second < 0xA0) return 0;
  if (lead == 0xEF && second == 0xBB && static_cast<unsigned char>(text[i + 2]) == 0xBF) return 0;
  return length;
}

/// Values are shown as written, with three exceptions that keep the message one readable line: an
/// empty value is shown as "", control characters and bytes that are not UTF-8 are escaped (\n,
/// \r, \t, \xNN), and a value longer than kShownValueBytes bytes is cut there and followed by
/// "... (N bytes)".
constexpr std::size_t kShownValueBytes = 60;

std::string shown(const std::string& value) {
  if (value.empty()) return "\"\"";
  std::string out;
  std::size_t i = 0;
  while (i < value.size() && i < kShownValueBytes) {
    const auto c = static_cast<unsigned char>(value[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
    } else if (const std::size_t length = c >= 0x80 ? utf8_sequence(value, i) : 0; length > 0) {
      out.append(value, i, length);
      i += length;
      continue;
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    }
    ++i;
  }
  if (i < value.size()) out += "... (" + std::to_string(value.size()) + " bytes)";
  return out;
}

// ----------------------------------------------------------------------------------------------
// Values: how one kind of value is read, checked and written back.

/// Reads a finite double from the whole of `text` (an optional leading '+' is accepted).
std::optional<double> read_real(std::string_view text) {
  const bool plus = !text.empty() && text.front() == '+';
  if (plus) text.remove_prefix(1);
  if (text.empty() || (plus && text.front() == '-')) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

/// An integer read from text: its value, or why there is none. A run of digits beyond the range
/// of int64 is `too_large` / `too_small` (not "not an integer").
struct IntegerText {
  std::optional<std::int64_t> value;
  bool too_large = false;
  bool too_small = false;
};

IntegerText read_integer_text(std::string_view text) {
  const bool plus = !text.empty() && text.front() == '+';
  if (plus) text.remove_prefix(1);
  if (text.empty() || (plus && text.front() == '-')) return {};
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (end != text.data() + text.size()) return {};
  if (error == std::errc::result_out_of_range) {
    IntegerText out;
    (text.front() == '-' ? out.too_small : out.too_large) = true;
    return out;
  }
  if (error != std::errc{}) return {};
  return {value};
}

std::optional<std::int64_t> read_integer(std::string_view text) {
  return read_integer_text(text).value;
}

/// Why an integer text is refused against [minimum, maximum], or "" when it is accepted;
/// `words` is the allowed range in words.
std::string integer_refusal(const IntegerText& read, std::int64_t minimum, std::int64_t maximum,
                            const std::string& words) {
  if (read.too_large || (read.value && *read.value > maximum)) {
    return "too large: at most " + std::to_string(maximum) + "; expected " + words;
  }
  if (read.too_small || (read.value && *read.value < minimum)) return "out of range; expected " + words;
  if (!read.value) return "not an integer; expected " + words;
  return "";
}

/// An interval of the reals; infinite ends are open.
struct Range {
  double min = -kInf;
  bool min_closed = false;
  double max = kInf;
  bool max_closed = false;

  bool contains(double x) const {
    const bool above = min_closed ? x >= min : x > min;
    const bool below = max_closed ? x <= max : x < max;
    return above && below;
  }
  std::string describe() const {
    const bool has_min = std::isfinite(min);
    const bool has_max = std::isfinite(max);
    if (!has_min && !has_max) return "";
    if (has_min && !has_max) return std::string(min_closed ? ">= " : "> ") + format_real(min);
    if (!has_min) return std::string(max_closed ? "<= " : "< ") + format_real(max);
    return std::string("in ") + (min_closed ? "[" : "(") + format_real(min) + ", " + format_real(max) +
           (max_closed ? "]" : ")");
  }
};

constexpr Range kPositive{0.0, false, kInf, false};
constexpr Range kNonNegative{0.0, true, kInf, false};
constexpr Range kAnyReal{};
constexpr Range kRatio{0.0, true, 1.0, false};             // a damping ratio, [0, 1)
constexpr Range kShearCoefficient{0.0, false, 1.0, true};  // kappa, (0, 1]
constexpr Range kUnitInterval{0.0, false, 1.0, true};      // a reducing factor, (0, 1]
constexpr Range kNewmarkGamma{0.5, true, kInf, false};     // unconditional stability needs gamma >= 1/2
constexpr Range kRhoInfinity{0.0, true, 1.0, true};        // generalized-alpha's spectral radius

std::string real_words(const Range& range) {
  const std::string bound = range.describe();
  return bound.empty() ? "a real number" : "a real number " + bound;
}

/// How a value of type T is read from and written to text. `parse` returns "" or the reason for
/// refusing (without the unit, which the key adds).
template <class T>
struct Codec {
  std::string allowed;
  std::function<std::string(std::string_view, T&)> parse;
  std::function<std::string(const T&)> print;
};

Codec<double> real(Range range) {
  const std::string words = real_words(range);
  return {words,
          [range, words](std::string_view text, double& out) -> std::string {
            const auto value = read_real(text);
            if (!value) return "not a real number; expected " + words;
            if (!range.contains(*value)) return "out of range; expected " + words;
            out = *value;
            return "";
          },
          [](const double& value) { return format_real(value); }};
}

template <class Int>
Codec<Int> integer(std::int64_t minimum, std::int64_t maximum = std::numeric_limits<Int>::max()) {
  const bool bounded = maximum < std::numeric_limits<Int>::max();
  const std::string words =
      bounded ? "an integer in [" + std::to_string(minimum) + ", " + std::to_string(maximum) + "]"
              : "an integer >= " + std::to_string(minimum);
  return {words,
          [minimum, maximum, words](std::string_view text, Int& out) -> std::string {
            const IntegerText read = read_integer_text(text);
            if (std::string refusal = integer_refusal(read, minimum, maximum, words); !refusal.empty()) {
              return refusal;
            }
            out = static_cast<Int>(*read.value);
            return "";
          },
          [](const Int& value) { return std::to_string(value); }};
}

template <class E>
Codec<E> words(std::vector<std::pair<std::string, E>> table) {
  std::string allowed;
  for (const auto& [word, value] : table) allowed += (allowed.empty() ? "" : " | ") + word;
  return {allowed,
          [table, allowed](std::string_view text, E& out) -> std::string {
            for (const auto& [word, value] : table) {
              if (text == word) {
                out = value;
                return "";
              }
            }
            return "unknown word; expected one of " + allowed;
          },
          [table](const E& value) -> std::string {
            for (const auto& [word, candidate] : table) {
              if (candidate == value) return word;
            }
            return "?";
          }};
}

/// A string restricted to a list of words (the irregularity types, which model/ owns).
Codec<std::string> word_string(const std::vector<std::string>& list) {
  std::string allowed;
  for (const auto& word : list) allowed += (allowed.empty() ? "" : " | ") + word;
  return {allowed,
          [list, allowed](std::string_view text, std::string& out) -> std::string {
            if (std::find(list.begin(), list.end(), text) == list.end()) {
              return "unknown word; expected one of " + allowed;
            }
            out = std::string(text);
            return "";
          },
          [](const std::string& value) { return value; }};
}

Codec<std::string> text(bool allow_empty) {
  const std::string allowed = allow_empty ? "any text (may be empty)" : "any non-empty text";
  return {allowed,
          [allow_empty, allowed](std::string_view value, std::string& out) -> std::string {
            if (!allow_empty && value.empty()) return "empty; expected " + allowed;
            out = std::string(value);
            return "";
          },
          [](const std::string& value) { return value; }};
}

/// Splits a comma-separated value into its trimmed items and calls visit(item, position) on each
/// ("item 1", "item 2", ...); an empty value has no items. The first non-empty message visit returns
/// stops the split and is returned.
template <typename Visit>
std::string for_each_list_item(std::string_view value, Visit&& visit) {
  if (value.empty()) return "";
  for (std::size_t begin = 0, index = 1;; ++index) {
    const std::size_t comma = value.find(',', begin);
    const std::string_view item =
        trim(value.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin));
    std::string message = visit(item, "item " + std::to_string(index));
    if (!message.empty()) return message;
    if (comma == std::string_view::npos) return "";
    begin = comma + 1;
  }
}

Codec<std::vector<double>> real_list(Range range) {
  const std::string bound = range.describe();
  const std::string allowed =
      "a comma-separated list of real numbers" + (bound.empty() ? "" : " " + bound) + " (may be empty)";
  return {allowed,
          [range, allowed](std::string_view value, std::vector<double>& out) -> std::string {
            std::vector<double> list;
            const std::string message = for_each_list_item(
                value, [&](std::string_view item, const std::string& position) -> std::string {
                  const auto number = read_real(item);
                  if (!number)
                    return position + " '" + shown(std::string(item)) + "' is not a real number; expected " +
                           allowed;
                  if (!range.contains(*number)) return position + " is out of range; expected " + allowed;
                  list.push_back(*number);
                  return "";
                });
            if (!message.empty()) return message;
            out = std::move(list);
            return "";
          },
          [](const std::vector<double>& list) {
            std::string joined;
            for (const double x : list) joined += (joined.empty() ? "" : ", ") + format_real(x);
            return joined;
          }};
}

/// A comma-separated list of integers >= minimum; empty is allowed and means `empty_means`.
Codec<std::vector<int>> integer_list(int minimum, const std::string& empty_means) {
  const std::string allowed =
      "a comma-separated list of integers >= " + std::to_string(minimum) + " (empty: " + empty_means + ")";
  return {allowed,
          [minimum, allowed](std::string_view value, std::vector<int>& out) -> std::string {
            std::vector<int> list;
            const std::string message = for_each_list_item(
                value, [&](std::string_view item, const std::string& position) -> std::string {
                  const IntegerText read = read_integer_text(item);
                  if (!read.value && !read.too_large && !read.too_small)
                    return position + " '" + shown(std::string(item)) + "' is not an integer; expected " +
                           allowed;
                  if (const std::string refusal =
                          integer_refusal(read, minimum, std::numeric_limits<int>::max(), allowed);
                      !refusal.empty())
                    return position + " is " + refusal;
                  list.push_back(static_cast<int>(*read.value));
                  return "";
                });
            if (!message.empty()) return message;
            out = std::move(list);
            return "";
          },
          [](const std::vector<int>& list) {
            std::string joined;
            for (const int n : list) joined += (joined.empty() ? "" : ", ") + std::to_string(n);
            return joined;
          }};
}

/// "auto" (an empty optional: the value is derived) or a real number in `range`.
Codec<std::optional<double>> real_or_auto(Range range = kAnyReal) {
  const std::string allowed = "auto | " + real_words(range);
  return {
      allowed,
      [range, allowed](std::string_view text, std::optional<double>& out) -> std::string {
        if (text == "auto") {
          out.reset();
          return "";
        }
        const auto value = read_real(text);
        if (!value) return "not a real number nor auto; expected " + allowed;
        if (!range.contains(*value)) return "out of range; expected " + allowed;
        out = *value;
        return "";
      },
      [](const std::optional<double>& value) { return value ? format_real(*value) : std::string("auto"); }};
}

/// An optional real: empty = not set.
Codec<std::optional<double>> optional_real(Range range) {
  const std::string allowed = "empty (not set) | " + real_words(range);
  return {allowed,
          [range, allowed](std::string_view text, std::optional<double>& out) -> std::string {
            if (text.empty()) {
              out.reset();
              return "";
            }
            const auto value = read_real(text);
            if (!value) return "not a real number; expected " + allowed;
            if (!range.contains(*value)) return "out of range; expected " + allowed;
            out = *value;
            return "";
          },
          [](const std::optional<double>& value) { return value ? format_real(*value) : std::string(); }};
}

/// An optional integer >= minimum: empty = not set.
Codec<std::optional<std::int64_t>> optional_integer(std::int64_t minimum) {
  const std::string allowed = "empty (not set) | an integer >= " + std::to_string(minimum);
  return {allowed,
          [minimum, allowed](std::string_view text, std::optional<std::int64_t>& out) -> std::string {
            if (text.empty()) {
              out.reset();
              return "";
            }
            const IntegerText read = read_integer_text(text);
            if (const std::string refusal =
                    integer_refusal(read, minimum, std::numeric_limits<std::int64_t>::max(), allowed);
                !refusal.empty()) {
              return refusal;
            }
            out = *read.value;
            return "";
          },
          [](const std::optional<std::int64_t>& value) {
            return value ? std::to_string(*value) : std::string();
          }};
}

/// Bytes: a non-negative integer with an optional K, M or G suffix (powers of 1024).
Codec<std::uint64_t> bytes() {
  const std::string allowed =
      "a non-negative integer with an optional K, M or G suffix (x 1024, 1024^2, 1024^3)";
  return {allowed,
          [allowed](std::string_view text, std::uint64_t& out) -> std::string {
            std::uint64_t multiplier = 1;
            if (!text.empty()) {
              switch (text.back()) {
                case 'K':
                case 'k':
                  multiplier = std::uint64_t{1} << 10;
                  break;
                case 'M':
                case 'm':
                  multiplier = std::uint64_t{1} << 20;
                  break;
                case 'G':
                case 'g':
                  multiplier = std::uint64_t{1} << 30;
                  break;
                default:
                  break;
              }
              if (multiplier != 1) text.remove_suffix(1);
            }
            std::uint64_t value = 0;
            if (!text.empty() && text.front() == '+') text.remove_prefix(1);
            const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
            if (text.empty() || error == std::errc::invalid_argument || end != text.data() + text.size()) {
              return "not a byte count; expected " + allowed;
            }
            if (error == std::errc::result_out_of_range ||
                value > std::numeric_limits<std::uint64_t>::max() / multiplier) {
              return "too large; expected " + allowed;
            }
            out = value * multiplier;
            return "";
          },
          [](const std::uint64_t& value) {
            // The largest exact suffix, so that 64M prints as 64M.
            const char* suffix[] = {"", "K", "M", "G"};
            std::uint64_t shown = value;
            int level = 0;
            while (level < 3 && shown != 0 && shown % 1024 == 0) {
              shown /= 1024;
              ++level;
            }
            return std::to_string(shown) + suffix[level];
          }};
}

// ----------------------------------------------------------------------------------------------
// Bindings: where a key's value lives in the Config.

template <class T>
struct Binding {
  std::function<T&(Config&, std::size_t)> get;
  std::function<const T&(const Config&, std::size_t)> get_const;
};

template <class Section, class T>
Binding<T> field(Section Config::*section, T Section::*member) {
  return {[section, member](Config& c, std::size_t) -> T& { return (c.*section).*member; },
          [section, member](const Config& c, std::size_t) -> const T& { return (c.*section).*member; }};
}

/// A field of the i-th section of a numbered family ([irregularity.N], [defect.N]).
template <class Section, class T>
Binding<T> numbered_field(std::vector<Section> Config::*list, T Section::*member) {
  return {[list, member](Config& c, std::size_t i) -> T& { return (c.*list).at(i).*member; },
          [list, member](const Config& c, std::size_t i) -> const T& { return (c.*list).at(i).*member; }};
}

// ----------------------------------------------------------------------------------------------
// Numbered section families: [irregularity.N], [defect.N], ... Each section is one element of a
// vector of Config, named "<family>.<N>" (N an integer >= 1); elements are ordered by N.

struct Family {
  std::string name;                                              ///< "irregularity"
  std::function<void(Config&, const std::string& section)> add;  ///< appends a default element
  std::function<std::size_t(const Config&)> size;
  std::function<std::string(const Config&, std::size_t)> section;  ///< the element's section name
};

template <class Section>
Family family(const char* name, std::vector<Section> Config::*list) {
  return {name,
          [list](Config& c, const std::string& section) {
            Section element;
            element.name = section;
            (c.*list).push_back(element);
          },
          [list](const Config& c) { return (c.*list).size(); },
          [list](const Config& c, std::size_t i) { return (c.*list)[i].name; }};
}

/// Adding a family: one line here, and its keys in make_schema with section "<family>.N".
const std::vector<Family>& families() {
  static const std::vector<Family> all = {family("irregularity", &Config::irregularities),
                                          family("defect", &Config::defects),
                                          family("wheel_defect", &Config::wheel_defects)};
  return all;
}

const Family* family_named(std::string_view name) {
  for (const auto& f : families()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

template <class T>
KeySpec key(const char* section, const char* name, const char* unit, Binding<T> binding, Codec<T> codec,
            const char* help) {
  KeySpec spec;
  spec.section = section;
  spec.key = name;
  spec.unit = unit;
  spec.allowed = codec.allowed;
  spec.help = help;
  spec.parse = [binding, parse = codec.parse, unit = std::string(unit)](Config& c, std::size_t i,
                                                                        const std::string& value) {
    T parsed = binding.get_const(c, i);
    std::string refusal = parse(value, parsed);
    if (!refusal.empty()) return unit.empty() ? refusal : refusal + " (" + unit + ")";
    binding.get(c, i) = std::move(parsed);
    return std::string();
  };
  spec.print = [binding, print = codec.print](const Config& c, std::size_t i) {
    return print(binding.get_const(c, i));
  };
  return spec;
}

std::vector<KeySpec> make_schema() {
  using namespace model;
  const char* irr = "irregularity.N";
  const char* defect = "defect.N";
  const char* wheel = "wheel_defect.N";
  // One line per key. The default of every key is the member initialiser in model/parameters.hpp.
  return {
      key("analysis", "type", "", field(&Config::analysis, &AnalysisParams::type),
          words<AnalysisType>({{"dynamic", AnalysisType::Dynamic}, {"static", AnalysisType::Static}}),
          "dynamic: the train runs over the track (Newmark); static: its static wheel loads at their start "
          "positions"),
      key("analysis", "start", "", field(&Config::analysis, &AnalysisParams::start),
          words<StartState>({{"static", StartState::Static}, {"rest", StartState::Rest}}),
          "dynamic runs: start from static equilibrium under the train's weight, or at rest with the load "
          "dropped on"),

      key("track", "sleepers", "", field(&Config::track, &TrackParams::sleepers), integer<std::int64_t>(3),
          "number of supports (sleepers) in the finite track; sleeper i is at x = i * sleeper_spacing"),
      key("track", "sleeper_spacing", "m", field(&Config::track, &TrackParams::sleeper_spacing),
          real(kPositive), "distance between consecutive sleepers"),
      key("track", "elements_per_bay", "", field(&Config::track, &TrackParams::elements_per_bay),
          integer<int>(1), "rail beam elements between two supports"),
      key("track", "ends", "", field(&Config::track, &TrackParams::ends),
          words<TrackEnds>({{"semi-infinite", TrackEnds::SemiInfinite},
                            {"clamped", TrackEnds::Clamped},
                            {"free", TrackEnds::Free}}),
          "boundary of the rail at both ends: semi-infinite boundary elements, clamped (w = theta = 0) or "
          "free"),

      key("rail", "beam", "", field(&Config::rail, &RailParams::beam),
          words<BeamTheory>(
              {{"timoshenko", BeamTheory::Timoshenko}, {"euler-bernoulli", BeamTheory::EulerBernoulli}}),
          "rail beam theory: timoshenko (shear deformation + rotary inertia) or euler-bernoulli"),
      key("rail", "youngs_modulus", "Pa", field(&Config::rail, &RailParams::youngs_modulus), real(kPositive),
          "Young's modulus E of the rail steel"),
      key("rail", "shear_modulus", "Pa", field(&Config::rail, &RailParams::shear_modulus), real(kPositive),
          "shear modulus G of the rail steel"),
      key("rail", "area", "m^2", field(&Config::rail, &RailParams::area), real(kPositive),
          "cross-section area A of the rail"),
      key("rail", "second_moment", "m^4", field(&Config::rail, &RailParams::second_moment), real(kPositive),
          "second moment of area I of the rail (vertical bending)"),
      key("rail", "shear_coefficient", "", field(&Config::rail, &RailParams::shear_coefficient),
          real(kShearCoefficient), "Timoshenko shear coefficient kappa (shear area = kappa A)"),
      key("rail", "mass_per_length", "kg/m", field(&Config::rail, &RailParams::mass_per_length),
          real(kPositive), "rail mass per unit length"),
      key("rail", "damping_ratio_1", "", field(&Config::rail, &RailParams::damping_ratio_1), real(kRatio),
          "Rayleigh damping of the rail: modal damping ratio at damping_frequency_1 (paper eq. 2-4)"),
      key("rail", "damping_frequency_1", "Hz", field(&Config::rail, &RailParams::damping_frequency_1),
          real(kPositive), "frequency of the first Rayleigh damping ratio"),
      key("rail", "damping_ratio_2", "", field(&Config::rail, &RailParams::damping_ratio_2), real(kRatio),
          "Rayleigh damping of the rail: modal damping ratio at damping_frequency_2"),
      key("rail", "damping_frequency_2", "Hz", field(&Config::rail, &RailParams::damping_frequency_2),
          real(kPositive), "frequency of the second Rayleigh damping ratio (> damping_frequency_1)"),

      key("pad", "stiffness", "N/m", field(&Config::pad, &PadParams::stiffness), real(kPositive),
          "rail pad stiffness per rail seat"),
      key("pad", "damping", "N s/m", field(&Config::pad, &PadParams::damping), real(kNonNegative),
          "rail pad damping per rail seat"),

      key("sleeper", "model", "", field(&Config::sleeper, &SleeperParams::model),
          words<SleeperModel>({{"rigid", SleeperModel::Rigid}, {"beam", SleeperModel::Beam}}),
          "rigid: lumped sleeper mass; beam: half sleeper as a Timoshenko beam on a visco-elastic "
          "foundation"),
      key("sleeper", "mass", "kg", field(&Config::sleeper, &SleeperParams::mass), real(kPositive),
          "model = rigid: sleeper mass per rail seat (half a sleeper)"),
      // model = beam: the half sleeper, y from its end (0) to the track centre (length).
      key("sleeper", "length", "m", field(&Config::sleeper, &SleeperParams::length), real(kPositive),
          "model = beam: half sleeper length, end to track centre"),
      key("sleeper", "rail_seat", "m", field(&Config::sleeper, &SleeperParams::rail_seat), real(kNonNegative),
          "model = beam: y of the rail seat from the sleeper end (<= length - centre_length)"),
      key("sleeper", "elements", "", field(&Config::sleeper, &SleeperParams::elements), integer<int>(1, 200),
          "model = beam: beam elements of the half sleeper (at least the mesh's 2 or 3 segments)"),
      key("sleeper", "youngs_modulus", "Pa", field(&Config::sleeper, &SleeperParams::youngs_modulus),
          real(kPositive), "model = beam: Young's modulus of the sleeper concrete"),
      key("sleeper", "shear_modulus", "Pa", field(&Config::sleeper, &SleeperParams::shear_modulus),
          real(kPositive), "model = beam: shear modulus of the sleeper concrete"),
      key("sleeper", "shear_coefficient", "", field(&Config::sleeper, &SleeperParams::shear_coefficient),
          real(kShearCoefficient), "model = beam: Timoshenko shear coefficient of the sleeper section"),
      key("sleeper", "density", "kg/m^3", field(&Config::sleeper, &SleeperParams::density),
          real(kNonNegative), "model = beam: density of the sleeper"),
      key("sleeper", "height", "m", field(&Config::sleeper, &SleeperParams::height), real(kPositive),
          "model = beam: section height outside the centre part"),
      key("sleeper", "width", "m", field(&Config::sleeper, &SleeperParams::width), real(kPositive),
          "model = beam: mean section width outside the centre part"),
      key("sleeper", "centre_length", "m", field(&Config::sleeper, &SleeperParams::centre_length),
          real(kNonNegative), "model = beam: length of the centre part, from the track centre"),
      key("sleeper", "centre_height", "m", field(&Config::sleeper, &SleeperParams::centre_height),
          real(kPositive), "model = beam: section height in the centre part"),
      key("sleeper", "centre_width", "m", field(&Config::sleeper, &SleeperParams::centre_width),
          real(kPositive), "model = beam: mean section width in the centre part"),
      key("sleeper", "heights", "m", field(&Config::sleeper, &SleeperParams::heights), real_list(kPositive),
          "model = beam: per-element section heights, end to centre (empty or one per element; replaces "
          "height and centre_height)"),
      key("sleeper", "widths", "m", field(&Config::sleeper, &SleeperParams::widths), real_list(kPositive),
          "model = beam: per-element section widths, end to centre (empty or one per element; replaces width "
          "and centre_width)"),
      key("sleeper", "foundation_stiffness", "N/m^2",
          field(&Config::sleeper, &SleeperParams::foundation_stiffness), real_or_auto(kNonNegative),
          "model = beam: foundation modulus under the sleeper outside the centre part; auto: the value that "
          "makes the whole foundation equal ballast.stiffness"),
      key("sleeper", "foundation_damping", "N s/m^2",
          field(&Config::sleeper, &SleeperParams::foundation_damping), real_or_auto(kNonNegative),
          "model = beam: foundation damping per length; auto: from ballast.damping likewise"),
      key("sleeper", "centre_factor", "", field(&Config::sleeper, &SleeperParams::centre_factor),
          real(kNonNegative),
          "model = beam: factor of the foundation stiffness and damping under the centre part"),

      key("ballast", "mass", "kg", field(&Config::ballast, &BallastParams::mass), real(kPositive),
          "vibrating ballast mass per rail seat"),
      key("ballast", "stiffness", "N/m", field(&Config::ballast, &BallastParams::stiffness), real(kPositive),
          "ballast stiffness, sleeper to ballast mass, per rail seat"),
      key("ballast", "damping", "N s/m", field(&Config::ballast, &BallastParams::damping), real(kNonNegative),
          "ballast damping, sleeper to ballast mass, per rail seat"),
      key("ballast", "shear_stiffness", "N/m", field(&Config::ballast, &BallastParams::shear_stiffness),
          real(kNonNegative),
          "shear (interlocking) stiffness between neighbouring ballast masses (paper eq. 7)"),
      key("ballast", "shear_damping", "N s/m", field(&Config::ballast, &BallastParams::shear_damping),
          real(kNonNegative), "shear damping between neighbouring ballast masses"),

      key("formation", "stiffness", "N/m", field(&Config::formation, &FormationParams::stiffness),
          real(kPositive), "formation (subgrade) stiffness, ballast mass to ground, per rail seat"),
      key("formation", "damping", "N s/m", field(&Config::formation, &FormationParams::damping),
          real(kNonNegative), "formation damping, ballast mass to ground, per rail seat"),

      key("vehicle", "model", "", field(&Config::vehicle, &VehicleParams::model),
          words<VehicleModel>(
              {{"half-car", VehicleModel::HalfCar}, {"moving-force", VehicleModel::MovingForce}}),
          "half-car: 10-DOF vehicles of the paper; moving-force: constant wheel loads (validation)"),
      key("vehicle", "wheel_loads", "N", field(&Config::vehicle, &VehicleParams::wheel_loads),
          real_list(kPositive), "moving-force only: the load of each wheel on the single rail"),
      key("vehicle", "wheel_offsets", "m", field(&Config::vehicle, &VehicleParams::wheel_offsets),
          real_list(kNonNegative),
          "moving-force only: distance of each wheel behind the leading wheel, one per load"),
      key("vehicle", "count", "", field(&Config::vehicle, &VehicleParams::count), integer<int>(1, 10000),
          "number of half-car vehicles in the train (the contact solve holds a matrix of wheels x wheels)"),
      key("vehicle", "length", "m", field(&Config::vehicle, &VehicleParams::length), real(kPositive),
          "distance between the centres of consecutive vehicles"),
      key("vehicle", "carbody_mass", "kg", field(&Config::vehicle, &VehicleParams::carbody_mass),
          real(kPositive), "carbody mass, whole vehicle"),
      key("vehicle", "carbody_pitch_inertia", "kg m^2",
          field(&Config::vehicle, &VehicleParams::carbody_pitch_inertia), real(kPositive),
          "carbody pitch moment of inertia, whole vehicle"),
      key("vehicle", "bogie_mass", "kg", field(&Config::vehicle, &VehicleParams::bogie_mass), real(kPositive),
          "mass of one bogie frame"),
      key("vehicle", "bogie_pitch_inertia", "kg m^2",
          field(&Config::vehicle, &VehicleParams::bogie_pitch_inertia), real(kPositive),
          "pitch moment of inertia of one bogie frame"),
      key("vehicle", "wheelset_mass", "kg", field(&Config::vehicle, &VehicleParams::wheelset_mass),
          real(kPositive), "mass of one wheelset (both wheels)"),
      key("vehicle", "primary_stiffness", "N/m", field(&Config::vehicle, &VehicleParams::primary_stiffness),
          real(kPositive), "primary suspension stiffness per wheelset (both sides)"),
      key("vehicle", "primary_damping", "N s/m", field(&Config::vehicle, &VehicleParams::primary_damping),
          real(kNonNegative), "primary suspension damping per wheelset (both sides)"),
      key("vehicle", "secondary_stiffness", "N/m",
          field(&Config::vehicle, &VehicleParams::secondary_stiffness), real(kPositive),
          "secondary suspension stiffness per bogie (both sides)"),
      key("vehicle", "secondary_damping", "N s/m", field(&Config::vehicle, &VehicleParams::secondary_damping),
          real(kNonNegative), "secondary suspension damping per bogie (both sides)"),
      key("vehicle", "bogie_spacing", "m", field(&Config::vehicle, &VehicleParams::bogie_spacing),
          real(kPositive), "distance between the two bogie centres of a vehicle"),
      key("vehicle", "wheelbase", "m", field(&Config::vehicle, &VehicleParams::wheelbase), real(kPositive),
          "distance between the two axles of a bogie"),
      key("vehicle", "speed", "m/s", field(&Config::vehicle, &VehicleParams::speed), real(kNonNegative),
          "train speed, towards +x"),
      key("vehicle", "start_position", "m", field(&Config::vehicle, &VehicleParams::start_position),
          real_or_auto(),
          "x of the leading wheel at t = 0; auto: the last wheel two sleeper spacings into the track"),

      key("contact", "model", "", field(&Config::contact, &ContactParams::model),
          words<ContactModel>({{"hertz", ContactModel::Hertz}, {"linear", ContactModel::Linear}}),
          "wheel-rail contact law: hertz f = C_H d^1.5 or linear f = K_H d (both zero when d <= 0)"),
      key("contact", "hertz_coefficient", "N/m^1.5",
          field(&Config::contact, &ContactParams::hertz_coefficient), real(kNonNegative),
          "Hertz coefficient C_H; 0: derived from wheel_radius (Zhai: G = 4.57 R^-0.149 1e-8)"),
      key("contact", "wheel_radius", "m", field(&Config::contact, &ContactParams::wheel_radius),
          real(kPositive), "wheel rolling radius"),
      key("contact", "linear_stiffness", "N/m", field(&Config::contact, &ContactParams::linear_stiffness),
          real(kPositive), "contact stiffness K_H of the linear contact law"),
      key("contact", "patch_length", "m", field(&Config::contact, &ContactParams::patch_length),
          real_or_auto(kNonNegative),
          "length of rail over which a wheel's force is spread uniformly (at most one rail element); auto: "
          "the Hertz chord 2 sqrt(R delta) under the mean static wheel load (14 mm for the ICE2); 0: a point "
          "load"),

      key("time", "step", "s", field(&Config::time, &TimeParams::step), real(kPositive), "time step"),
      key("time", "duration", "s", field(&Config::time, &TimeParams::duration), real(kNonNegative),
          "simulated time; 0: until the last wheel is two sleeper spacings past the middle sleeper"),
      key("time", "newmark_beta", "", field(&Config::time, &TimeParams::newmark_beta), real(kPositive),
          "Newmark beta; unconditionally stable for beta >= (1/2 + gamma)^2 / 4"),
      key("time", "newmark_gamma", "", field(&Config::time, &TimeParams::newmark_gamma), real(kNewmarkGamma),
          "Newmark gamma; 1/2 (with beta = 1/4: average acceleration, no numerical damping)"),
      key("time", "integrator", "", field(&Config::time, &TimeParams::integrator),
          words<TimeIntegratorType>({{"newmark", TimeIntegratorType::Newmark},
                                     {"generalized-alpha", TimeIntegratorType::GeneralizedAlpha}}),
          "newmark (newmark_beta, newmark_gamma) or generalized-alpha (Chung-Hulbert, from rho_infinity; "
          "the Newmark keys are then not used)"),
      key("time", "rho_infinity", "", field(&Config::time, &TimeParams::rho_infinity), real(kRhoInfinity),
          "generalized-alpha: spectral radius at infinite frequency; 1: no numerical damping (average "
          "acceleration), 0: the high modes annihilated in one step"),

      key("solver", "type", "", field(&Config::solver, &SolverParams::type),
          words<SolverType>({{"frontal", SolverType::Frontal},
                             {"band", SolverType::Band},
                             {"cholmod", SolverType::Cholmod}}),
          "linear solver: frontal (out-of-core capable), band (in-core variable band) or cholmod "
          "(reference)"),
      key("solver", "scratch_dir", "", field(&Config::solver, &SolverParams::scratch_dir), text(true),
          "directory of the frontal solver's scratch file; empty: the system temp directory"),
      key("solver", "memory_budget", "bytes", field(&Config::solver, &SolverParams::memory_budget), bytes(),
          "bytes of factor buffers the frontal solver may hold; 0: keep the whole factor in memory"),
      key("solver", "window_tolerance", "", field(&Config::solver, &SolverParams::window_tolerance),
          real(kNonNegative), "active-window time steps on long tracks; 0: a full solve every step"),

      key("output", "file", "", field(&Config::output, &OutputParams::file), text(false),
          "HDF5 result file (overwritten)"),
      key("output", "summary", "", field(&Config::output, &OutputParams::summary), text(true),
          "JSON summary file written at the end of the run; empty: none"),
      key("output", "snapshot_interval", "", field(&Config::output, &OutputParams::snapshot_interval),
          integer<std::int64_t>(0),
          "steps between whole-track snapshots (/snapshots and the .xmf file for ParaView); 0: none"),
      key("output", "record_interval", "", field(&Config::output, &OutputParams::record_interval),
          integer<std::int64_t>(1),
          "the time series in /observables keep every N-th step (and step 0 and the last step); maxima, "
          "envelopes and the JSON summary still cover every step"),

      key(irr, "type", "", numbered_field(&Config::irregularities, &IrregularityParams::type),
          word_string(irregularity_types()),
          "shape of the rail irregularity; each type reads its own keys below and ignores the others "
          "(docs/irregularities.md)"),
      key(irr, "start", "m", numbered_field(&Config::irregularities, &IrregularityParams::start),
          real(kAnyReal), "x where the irregularity begins"),
      key(irr, "length", "m", numbered_field(&Config::irregularities, &IrregularityParams::length),
          real(kPositive), "length of the irregularity along the track"),
      key(irr, "depth", "m", numbered_field(&Config::irregularities, &IrregularityParams::depth),
          real(kAnyReal),
          "v-shape, cosine-dip, bad-weld: depth, > 0 lowers the rail surface (a dip), < 0 a bump; "
          "rail-joint-step: the step height, > 0 steps down"),
      key(irr, "angle", "rad", numbered_field(&Config::irregularities, &IrregularityParams::angle),
          real(Range{0.0, false, std::numbers::pi, false}),
          "dipped-joint: the total angle 2 alpha between the rail ends; depth (length/2) tan alpha (linear) "
          "or (length/pi) tan alpha (cosine)"),
      key(irr, "shape", "", numbered_field(&Config::irregularities, &IrregularityParams::shape),
          word_string(ramp_shape_names()),
          "dipped-joint: linear (a V) or cosine arms; rail-joint-step: linear or cosine ramp"),
      key(irr, "end", "m", numbered_field(&Config::irregularities, &IrregularityParams::end),
          optional_real(kAnyReal),
          "corrugation, random: x where it ends (> start); empty: the track's end, (sleepers - 1) * "
          "sleeper_spacing"),
      key(irr, "wavelength", "m", numbered_field(&Config::irregularities, &IrregularityParams::wavelength),
          real(kPositive), "corrugation: wavelength"),
      key(irr, "amplitude", "m", numbered_field(&Config::irregularities, &IrregularityParams::amplitude),
          real(kAnyReal), "corrugation: amplitude of the sine (its sign sets the phase)"),
      key(irr, "taper", "m", numbered_field(&Config::irregularities, &IrregularityParams::taper),
          optional_real(kPositive),
          "corrugation, random: cosine taper at both ends (<= (end - start)/2); empty: corrugation one "
          "wavelength, random 5 m (or (end - start)/4 if shorter)"),
      key(irr, "spectrum", "", numbered_field(&Config::irregularities, &IrregularityParams::spectrum),
          word_string(track_spectrum_names()),
          "random: FRA class 1-6 (6 the best track) or German (ERRI) low / high interference spectrum"),
      key(irr, "wavelength_min", "m",
          numbered_field(&Config::irregularities, &IrregularityParams::wavelength_min),
          optional_real(kPositive), "random: shortest wavelength of the band; empty: FRA 1.524, German 1"),
      key(irr, "wavelength_max", "m",
          numbered_field(&Config::irregularities, &IrregularityParams::wavelength_max),
          optional_real(kPositive),
          "random: longest wavelength of the band (> wavelength_min); empty: FRA 304.8, German 80"),
      key(irr, "harmonics", "", numbered_field(&Config::irregularities, &IrregularityParams::harmonics),
          integer<int>(1, 1000000),
          "random: number of harmonics, equally spaced in wavenumber over the band"),
      key(irr, "seed", "", numbered_field(&Config::irregularities, &IrregularityParams::seed),
          integer<std::int64_t>(0),
          "random: seed of the phases (SplitMix64); same keys and seed, same profile bit for bit"),
      key(irr, "file", "", numbered_field(&Config::irregularities, &IrregularityParams::file), text(true),
          "measured: CSV file of x,r rows (m), linearly interpolated; a relative path is taken from the "
          "directory of the INI file (of the working directory on the command line)"),

      key(wheel, "type", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::type),
          word_string(wheel_defect_types()),
          "the wheel defect: a wheel flat or out-of-roundness (one harmonic), repeating every revolution"),
      key(wheel, "shape", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::shape),
          word_string(wheel_flat_shape_names()), "flat: new (the chord) or rounded (haversine)"),
      key(wheel, "length", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::length),
          real(kPositive), "flat: the chord length L (< 2 wheel_radius)"),
      key(wheel, "depth", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::depth),
          optional_real(kPositive),
          "rounded flat: depth (< wheel_radius); empty: the new flat's R - sqrt(R^2 - L^2/4); an error for "
          "new flats"),
      key(wheel, "wheel_radius", "m",
          numbered_field(&Config::wheel_defects, &WheelDefectParams::wheel_radius), optional_real(kPositive),
          "radius R of the defective wheel; empty: contact.wheel_radius"),
      key(wheel, "order", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::order),
          integer<int>(1), "out-of-round: harmonic order n, waves per revolution"),
      key(wheel, "amplitude", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::amplitude),
          real(kNonNegative), "out-of-round: amplitude of r_w = amplitude cos(n s / R + phase)"),
      key(wheel, "phase", "rad", numbered_field(&Config::wheel_defects, &WheelDefectParams::phase),
          real(kAnyReal), "out-of-round: phase"),
      key(wheel, "position", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::position),
          real(kAnyReal),
          "x at which the defect's origin (a flat's leading edge) is under the wheel; repeats every 2 pi R"),
      key(wheel, "wheels", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::wheels),
          integer_list(1, "every wheel"),
          "the wheels that carry it, numbered from 1 = the leading wheel in train order (half-car vehicle v: "
          "4v - 3 .. 4v)"),

      key(defect, "type", "", numbered_field(&Config::defects, &TrackDefectParams::type),
          words<TrackDefectType>(
              {{track_defect_type_name(TrackDefectType::HangingSleeper), TrackDefectType::HangingSleeper},
               {track_defect_type_name(TrackDefectType::Fastening), TrackDefectType::Fastening},
               {track_defect_type_name(TrackDefectType::Ballast), TrackDefectType::Ballast},
               {track_defect_type_name(TrackDefectType::Formation), TrackDefectType::Formation},
               {track_defect_type_name(TrackDefectType::RailJoint), TrackDefectType::RailJoint}}),
          "the track defect: hanging-sleeper (gap under it), fastening (pad factors), ballast, formation "
          "(support factors) or rail-joint (rail bending stiffness factor)"),
      key(defect, "sleeper", "", numbered_field(&Config::defects, &TrackDefectParams::sleeper),
          optional_integer(0),
          "the sleeper it is at (index from 0); or give start and end, or for a rail joint x"),
      key(defect, "start", "m", numbered_field(&Config::defects, &TrackDefectParams::start),
          optional_real(kAnyReal), "with end: the defect is at every sleeper with start <= x <= end"),
      key(defect, "end", "m", numbered_field(&Config::defects, &TrackDefectParams::end),
          optional_real(kAnyReal), "with start: the end of the range of sleepers (>= start)"),
      key(defect, "x", "m", numbered_field(&Config::defects, &TrackDefectParams::x), optional_real(kAnyReal),
          "rail-joint: at the rail node nearest x"),
      key(defect, "stiffness_factor", "",
          numbered_field(&Config::defects, &TrackDefectParams::stiffness_factor), real(kNonNegative),
          "fastening, ballast, formation: factor on the stiffness there"),
      key(defect, "damping_factor", "", numbered_field(&Config::defects, &TrackDefectParams::damping_factor),
          real(kNonNegative), "fastening, ballast, formation: factor on the damping there"),
      key(defect, "bending_factor", "", numbered_field(&Config::defects, &TrackDefectParams::bending_factor),
          real(kUnitInterval), "rail-joint: factor on EI of the two rail elements at the joint node"),
      key(defect, "gap", "m", numbered_field(&Config::defects, &TrackDefectParams::gap), real(kNonNegative),
          "hanging-sleeper: the gap between sleeper and ballast; the ballast acts once z_s - z_b >= gap"),
  };
}

/// The order of the sections in printed output.
std::vector<std::string> section_order(const std::vector<KeySpec>& schema) {
  std::vector<std::string> order;
  for (const auto& spec : schema) {
    if (std::find(order.begin(), order.end(), spec.section) == order.end()) order.push_back(spec.section);
  }
  return order;
}

// ----------------------------------------------------------------------------------------------
// Names: which key a full name is, and a suggestion for a name that is none.

/// A numbered section: "irregularity.12" -> (irregularity family, 12). Anything else, including
/// irregularity.0 and irregularity.x, -> no family.
struct Numbered {
  const Family* family = nullptr;
  std::int64_t number = 0;
};
Numbered numbered_section(std::string_view section) {
  const auto dot = section.find('.');
  if (dot == std::string_view::npos) return {};
  const Family* f = family_named(section.substr(0, dot));
  const std::string_view digits = section.substr(dot + 1);
  if (!f || digits.empty() || digits.size() > 9 || digits.front() == '0' ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return {};
  }
  return {f, *read_integer(digits)};
}

/// The family a section name looks like it belongs to ("defect", "defect.x", "defect.1"), or null.
const Family* family_like(std::string_view section) {
  return family_named(section.substr(0, section.find('.')));
}

struct NameParts {
  std::string section;  ///< "" for a key outside any section
  std::string key;
};
NameParts split_name(const std::string& name) {
  const auto dot = name.rfind('.');
  if (dot == std::string::npos) return {"", name};
  return {name.substr(0, dot), name.substr(dot + 1)};
}

/// The schema entry of a full name, or nullptr.
const KeySpec* find_key(const std::string& name) {
  const NameParts parts = split_name(name);
  const Numbered numbered = numbered_section(parts.section);
  const std::string section = numbered.family ? numbered.family->name + ".N" : parts.section;
  for (const auto& spec : config_schema()) {
    if (spec.key == parts.key && spec.section == section) return &spec;
  }
  return nullptr;
}

/// The printed value of a key of the Config, by full name (for the cross-key messages).
std::string field_text(const Config& config, const std::string& name) {
  const KeySpec* spec = find_key(name);
  return spec ? spec->print(config, 0) : std::string();
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// Why `name` is not a key, with a suggestion: "unknown key; did you mean track.sleepers?".
std::string unknown_key_reason(const std::string& name) {
  const NameParts parts = split_name(name);
  const Family* like = family_like(parts.section);
  if (like && !numbered_section(parts.section).family) {
    return "unknown section [" + parts.section + "]; " + like->name + " sections are [" + like->name +
           ".N], N an integer >= 1";
  }
  // Numbered keys are compared in this section if it is one of them, else in "<family>.1".
  auto instance = [&parts, like](const KeySpec& spec) {
    return like && spec.section == like->name + ".N" ? parts.section : spec.family() + ".1";
  };
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  std::string same_key;  // the same key in another section ("track.mass" -> "sleeper.mass")
  bool section_known = false;
  for (const auto& spec : config_schema()) {
    const std::string candidate_section = spec.numbered() ? instance(spec) : spec.section;
    const std::string candidate = candidate_section + "." + spec.key;
    if (candidate_section == parts.section) section_known = true;
    const std::size_t distance = edit_distance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
    if (spec.key == parts.key && same_key.empty()) same_key = candidate;
  }
  // A one-letter slip first, then the same key in another section, then any close name.
  const std::size_t threshold = 2 + name.size() / 8;
  std::string reason =
      section_known || parts.section.empty() ? "unknown key" : "unknown section [" + parts.section + "]";
  if (best_distance <= 1) return reason + "; did you mean " + best + "?";
  if (!same_key.empty()) return reason + "; did you mean " + same_key + "?";
  if (best_distance <= threshold) return reason + "; did you mean " + best + "?";
  if (section_known) {
    std::string keys;
    for (const auto& spec : config_schema()) {
      if ((spec.numbered() ? instance(spec) : spec.section) == parts.section) {
        keys += (keys.empty() ? "" : ", ") + spec.key;
      }
    }
    return reason + "; [" + parts.section + "] has " + keys;
  }
  std::string sections;
  for (const auto& section : section_order(config_schema())) {
    sections += (sections.empty() ? "" : ", ") + section;
  }
  return reason + "; the sections are " + sections;
}

[[noreturn]] void refuse(const std::string& origin, const std::string& name, const std::string& value,
                         const std::string& reason) {
  throw ConfigError(origin + ": " + shown(name) + " = " + shown(value) + ": " + reason);
}

// ----------------------------------------------------------------------------------------------
// The pre-scan of an INI text: Boost's syntax, with line numbers.

struct ScannedLine {
  std::string name;
  std::string value;
  int line = 0;
};

std::vector<ScannedLine> scan_ini(const InputSource& source) {
  std::vector<ScannedLine> lines;
  std::string prefix;
  std::istringstream in(source.text);
  std::string raw;
  int number = 0;
  while (std::getline(in, raw)) {
    ++number;
    std::string_view line = raw;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string origin = source.name + ":" + std::to_string(number);
    if (line.front() == '[' && line.back() == ']') {
      const std::string section(line.substr(1, line.size() - 2));
      if (section.empty() || section != trim(section) || section.find_first_of(" \t=") != std::string::npos) {
        throw ConfigError(origin + ": [" + shown(section) +
                          "]: malformed section header; expected [name] without blanks");
      }
      prefix = section.back() == '.' ? section : section + ".";
      continue;
    }
    const auto equals = line.find('=');
    if (equals == std::string_view::npos) {
      throw ConfigError(origin + ": " + shown(std::string(line)) +
                        ": not an INI line; expected 'key = value' or '[section]'");
    }
    lines.push_back({prefix + std::string(trim(line.substr(0, equals))),
                     std::string(trim(line.substr(equals + 1))), number});
  }
  return lines;
}

/// The element index of a numbered section in its family's vector.
std::size_t numbered_index(const Config& config, const Family& f, const std::string& section) {
  for (std::size_t i = 0; i < f.size(config); ++i) {
    if (f.section(config, i) == section) return i;
  }
  throw std::logic_error("numbered section " + section + " was not created");
}

// ----------------------------------------------------------------------------------------------
// Cross-key checks.

class Origins {
 public:
  Origins(const std::map<std::string, Assignment>& given, std::string input_name)
      : given_(given), input_name_(std::move(input_name)) {}
  /// Where a key was set, or the input's name for a default.
  std::string origin(const std::string& name) const {
    const auto it = given_.find(name);
    return it == given_.end() ? input_name_ : it->second.origin;
  }
  /// 2 for a key set on the command line, 1 in a file, 0 for a default.
  int rank(const std::string& name) const {
    const auto it = given_.find(name);
    return it == given_.end() ? 0 : it->second.origin == "command line" ? 2 : 1;
  }
  /// The origin of the key a model/ message starts with ("sleeper.model = beam ..."), else of
  /// `fallback` (the input's name when that is empty or unset).
  std::string origin_of_message(const std::string& message, const std::string& fallback) const {
    const std::string name = message.substr(0, message.find(" = "));
    if (name != message && find_key(name)) return origin(name);
    return fallback.empty() ? input_name_ : origin(fallback);
  }
  /// Refuses a key: its value as written when it was given, else `value` (the default, printed).
  [[noreturn]] void refuse(const std::string& name, const std::string& value,
                           const std::string& reason) const {
    const auto it = given_.find(name);
    io::refuse(origin(name), name, it == given_.end() ? value : it->second.value, reason);
  }

 private:
  const std::map<std::string, Assignment>& given_;
  std::string input_name_;
};

/// The key named for a track too large, from where each was set (2 the command line, 1 a file, 0 a
/// default): track.elements_per_bay when it was set by a more senior source than track.sleepers.
std::string size_key(int sleepers_rank, int elements_rank) {
  return elements_rank > sleepers_rank ? "track.elements_per_bay" : "track.sleepers";
}

/// A length computed from the keys ((sleepers - 1) * sleeper_spacing): 10 significant digits, so
/// that 83 * 0.55 shows as 45.65, not 45.650000000000006.
std::string format_length(double metres) {
  std::ostringstream text;
  text << std::setprecision(10) << metres;
  return text.str();
}

/// A count (of DOFs, steps, sleepers) computed in double: an integer below 1e15, else 1.2e+20.
std::string format_count(double count) {
  if (count < 1e15) return std::to_string(static_cast<std::int64_t>(count));
  std::ostringstream text;
  text << std::setprecision(3) << count;
  return text.str();
}

/// The time steps of a dynamic run, floor(duration / step) as solver/dynamic_analysis.cpp counts
/// them: at least one, and few enough that every step's number and time are exact in double (2^53).
void check_steps(const Config& c, const model::TrainMotion& motion, const Origins& where) {
  if (c.analysis.type != model::AnalysisType::Dynamic) return;
  const bool automatic = c.time.duration == 0.0;
  if (automatic && !(c.vehicle.speed > 0.0)) {
    where.refuse("vehicle.speed", format_real(c.vehicle.speed),
                 "the train stands still, so the automatic time.duration = 0 (until the last wheel is two "
                 "sleeper spacings past the middle sleeper) has no end; expected > 0 (m/s), or set "
                 "time.duration");
  }
  const double steps = std::floor(motion.duration / c.time.step + 1e-9);
  if (!(steps >= 1.0)) {
    if (automatic) {
      where.refuse("vehicle.start_position", field_text(c, "vehicle.start_position"),
                   "the last wheel starts at or past x = " +
                       format_real(static_cast<double>((c.track.sleepers - 1) / 2) * c.track.sleeper_spacing +
                                   2.0 * c.track.sleeper_spacing) +
                       " m (two spacings past the middle sleeper), where the automatic time.duration ends: "
                       "0 time steps; expected a start before it, or set time.duration");
    }
    where.refuse("time.duration", format_real(c.time.duration),
                 "shorter than one time.step = " + format_real(c.time.step) +
                     " s: 0 time steps; expected >= time.step");
  }
  constexpr double kMaxSteps = 0x1p53;
  if (steps > kMaxSteps) {
    where.refuse("time.step", format_real(c.time.step),
                 "time.duration / time.step = " + format_real(motion.duration) + " s / " +
                     format_real(c.time.step) + " s = " + format_count(steps) +
                     " time steps: too many; at most 2^53 = 9007199254740992 (step numbers and times "
                     "exact in double)");
  }
}

void check_cross_keys(const Config& c, const Origins& where) {
  // Newmark: unconditional stability of the average-acceleration family (gamma >= 1/2 is a key rule).
  const double beta_min = 0.25 * (0.5 + c.time.newmark_gamma) * (0.5 + c.time.newmark_gamma);
  if (c.time.newmark_beta < beta_min * (1.0 - 1e-12)) {
    where.refuse(
        "time.newmark_beta", format_real(c.time.newmark_beta),
        "expected >= (1/2 + newmark_gamma)^2 / 4 = " + format_real(beta_min) +
            " for unconditional stability (time.newmark_gamma = " + format_real(c.time.newmark_gamma) + ")");
  }

  // Rail Rayleigh damping: two distinct frequencies and non-negative coefficients.
  const auto& rail = c.rail;
  if (rail.damping_ratio_1 > 0.0 || rail.damping_ratio_2 > 0.0) {
    if (!(rail.damping_frequency_2 > rail.damping_frequency_1)) {
      where.refuse(
          "rail.damping_frequency_2", format_real(rail.damping_frequency_2),
          "expected > rail.damping_frequency_1 = " + format_real(rail.damping_frequency_1) + " (Hz)");
    }
    const double w1 = rail.damping_frequency_1, w2 = rail.damping_frequency_2;  // the 2 pi cancels in signs
    if (rail.damping_ratio_2 * w2 < rail.damping_ratio_1 * w1) {
      where.refuse("rail.damping_ratio_2", format_real(rail.damping_ratio_2),
                   "gives a negative stiffness-proportional coefficient; expected >= damping_ratio_1 * "
                   "damping_frequency_1 / damping_frequency_2 = " +
                       format_real(rail.damping_ratio_1 * w1 / w2));
    }
    if (rail.damping_ratio_1 * w2 < rail.damping_ratio_2 * w1) {
      where.refuse("rail.damping_ratio_2", format_real(rail.damping_ratio_2),
                   "gives a negative mass-proportional coefficient; expected <= damping_ratio_1 * "
                   "damping_frequency_2 / damping_frequency_1 = " +
                       format_real(rail.damping_ratio_1 * w2 / w1));
    }
  }

  // The train.
  const auto& v = c.vehicle;
  if (v.model == model::VehicleModel::MovingForce) {
    if (v.wheel_loads.empty()) {
      where.refuse("vehicle.wheel_loads", "",
                   "empty; vehicle.model = moving-force needs at least one load (N)");
    }
    if (v.wheel_offsets.size() != v.wheel_loads.size()) {
      where.refuse("vehicle.wheel_offsets", field_text(c, "vehicle.wheel_offsets"),
                   std::to_string(v.wheel_offsets.size()) + " offsets for " +
                       std::to_string(v.wheel_loads.size()) +
                       " vehicle.wheel_loads; expected one offset (m) per load");
    }
  } else {
    if (!v.wheel_loads.empty()) {
      where.refuse("vehicle.wheel_loads", field_text(c, "vehicle.wheel_loads"),
                   "only used with vehicle.model = moving-force; expected empty for half-car");
    }
    if (!v.wheel_offsets.empty()) {
      where.refuse("vehicle.wheel_offsets", field_text(c, "vehicle.wheel_offsets"),
                   "only used with vehicle.model = moving-force; expected empty for half-car");
    }
    if (!(v.wheelbase < v.bogie_spacing)) {
      where.refuse(
          "vehicle.wheelbase", format_real(v.wheelbase),
          "expected < vehicle.bogie_spacing = " + format_real(v.bogie_spacing) + " (m): the bogies overlap");
    }
    if (v.count > 1 && !(v.length > v.bogie_spacing + v.wheelbase)) {
      where.refuse("vehicle.length", format_real(v.length),
                   "expected > vehicle.bogie_spacing + vehicle.wheelbase = " +
                       format_real(v.bogie_spacing + v.wheelbase) + " (m): consecutive vehicles overlap");
    }
  }

  // Outputs.
  if (!c.output.summary.empty() && c.output.summary == c.output.file) {
    where.refuse("output.summary", c.output.summary, "the same path as output.file; expected another file");
  }

  // What model/ checks itself (its messages start with "<section.key> = <value>: "): each
  // irregularity section (types it adds later included) and the track (e.g. sleeper.model = beam
  // before the flexible sleeper exists).
  const double track_end = static_cast<double>(c.track.sleepers - 1) * c.track.sleeper_spacing;
  for (const auto& section : c.irregularities) {
    std::unique_ptr<model::Irregularity> irregularity;
    try {
      irregularity = model::make_irregularity(section);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where.origin_of_message(e.what(), section.name + ".type") + ": " + e.what());
    }
    // An irregularity that lies wholly off the track would change nothing: a mistake in its place
    // or in the track's length.
    const double begin = irregularity->support_begin();
    const double end = irregularity->support_end();
    if (!(end > 0.0 && begin < track_end)) {
      const bool measured = section.type == "measured";
      where.refuse(measured ? section.name + ".file" : section.name + ".start",
                   measured ? section.file : format_real(section.start),
                   std::string(measured ? "the profile" : "the irregularity") +
                       " spans x = " + format_real(begin) + " .. " + format_real(end) +
                       " m, wholly off the track, which spans x = 0 .. " + format_length(track_end) +
                       " m ((sleepers - 1) * sleeper_spacing); expected a profile that reaches the track");
    }
  }

  // The track's counts, in double, before anything of their size exists: the frontal solver's
  // factor records index DOFs with int32.
  model::TrackCounts counts;
  try {
    counts = model::track_counts(c);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where.origin_of_message(e.what(), "") + ": " + e.what());
  }
  if (c.solver.type == model::SolverType::Frontal) {
    constexpr double kFrontalDofs = static_cast<double>(std::numeric_limits<std::int32_t>::max());
    if (counts.dofs > kFrontalDofs) {
      const std::string key = size_key(where.rank("track.sleepers"), where.rank("track.elements_per_bay"));
      const double most_sleepers = std::floor((kFrontalDofs - counts.support_dofs) / counts.stride) + 1.0;
      const double most_elements =
          std::floor(((kFrontalDofs - counts.support_dofs) / (counts.sleepers - 1.0) - counts.support_dofs) /
                     2.0) +
          1.0;
      const std::string bound =
          most_sleepers >= 3.0
              ? "track.sleepers <= " + format_count(most_sleepers) +
                    " with track.elements_per_bay = " + std::to_string(c.track.elements_per_bay)
              : "track.elements_per_bay <= " + format_count(std::max(most_elements, 0.0)) +
                    " with track.sleepers = " + std::to_string(c.track.sleepers);
      where.refuse(key, field_text(c, key),
                   "the track would have " + format_count(counts.dofs) +
                       " DOFs; the frontal solver indexes DOFs with int32: at most 2147483647 DOFs, " +
                       bound + " and this sleeper.model");
    }
  }
  std::optional<model::Track> track;
  try {
    track.emplace(c);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where.origin_of_message(e.what(), "") + ": " + e.what());
  }

  // Every wheel stays on the modelled track for the whole run (model/train). A train longer than
  // the track is refused before its wheels are listed (vehicle.count can be 2^31 - 1).
  if (v.model == model::VehicleModel::HalfCar) {
    const double train_length = static_cast<double>(v.count - 1) * v.length + v.bogie_spacing + v.wheelbase;
    if (train_length > track_end) {
      where.refuse("track.sleepers", field_text(c, "track.sleepers"),
                   "the train leaves the modelled track (vehicle.count = " + std::to_string(v.count) +
                       " vehicles are " + format_real(train_length) + " m long, the track spans 0 to " +
                       format_length(track_end) + " m); use track.sleepers >= " +
                       format_count(std::ceil(train_length / c.track.sleeper_spacing) + 1.0) +
                       " or fewer vehicles");
    }
  }
  model::TrainMotion motion;
  try {
    const auto wheels = model::train_wheels(v);
    const double last_offset = wheels.empty() ? 0.0 : wheels.back().offset;
    if (v.start_position && *v.start_position - last_offset < 0.0) {
      where.refuse("vehicle.start_position", format_real(*v.start_position),
                   "puts the last wheel at x = " + format_real(*v.start_position - last_offset) +
                       " m, behind the track (x >= 0); expected >= " + format_real(last_offset) +
                       " (the train's length, m) or auto");
    }
    motion = model::train_motion(c, wheels);
  } catch (const model::TrackTooShort& e) {
    throw ConfigError(where.origin("track.sleepers") + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where.origin("vehicle.model") + ": " + e.what());
  }
  check_steps(c, motion, where);

  // The contact patch (given, or auto from the Hertz contact) must fit in one rail element
  // (solver/dynamic_analysis.hpp): refused here, before anything runs. The origin is the key's line,
  // or for auto the line of track.elements_per_bay (the other half of the conflict).
  try {
    (void)solver::contact_patch_half_length(c, *track);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(
        where.origin(c.contact.patch_length ? "contact.patch_length" : "track.elements_per_bay") + ": " +
        e.what());
  }

  // Wheel defects (model/wheel_defects checks each section's values and the wheel numbers).
  if (!c.wheel_defects.empty()) {
    const std::size_t wheel_count = model::train_wheels(v).size();
    try {
      (void)model::make_wheel_defect_profile(c.wheel_defects, wheel_count, c.contact.wheel_radius);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where.origin_of_message(e.what(), "") + ": " + e.what());
    }
  }
}

/// The directory against which a relative path given at `origin` ("dir/case.ini:12", "command
/// line", "embedded:paper-ice2.ini:3") is taken: the INI file's, or the working directory's ("").
std::filesystem::path directory_of_origin(const std::string& origin) {
  if (origin == "command line" || origin.rfind("embedded:", 0) == 0) return {};
  const auto colon = origin.rfind(':');
  const std::string file = colon == std::string::npos ? origin : origin.substr(0, colon);
  return std::filesystem::path(file).parent_path();
}

/// The defaults of [irregularity.N] that need the track or a file, before the model checks them:
///  - corrugation and random without `end`: the track's end, (sleepers - 1) * sleeper_spacing;
///  - measured: `file` read (io/profile_csv) into profile_x, profile_r; a relative path is taken from
///    the directory of the INI file that set it (the working directory for the command line), and
///    `file` becomes the absolute path read, so that a printed configuration loads from anywhere.
void resolve_irregularities(Config& c, const std::map<std::string, Assignment>& given, const Origins& where) {
  const double track_end = static_cast<double>(c.track.sleepers - 1) * c.track.sleeper_spacing;
  for (auto& section : c.irregularities) {
    if ((section.type == "corrugation" || section.type == "random") && !section.end) {
      if (!(section.start < track_end)) {
        where.refuse(
            section.name + ".start", format_real(section.start),
            "expected < the track's end (sleepers - 1) * sleeper_spacing = " + format_real(track_end) +
                " (m), where " + section.name + ".end defaults; or set " + section.name + ".end");
      }
      section.end = track_end;
    }
    if (section.type != "measured") continue;
    const std::string key = section.name + ".file";
    if (section.file.empty()) {
      where.refuse(key, "",
                   "empty; type = measured needs a CSV file of x,r rows (m), relative to the INI file's "
                   "directory");
    }
    const auto it = given.find(key);
    std::filesystem::path path(section.file);
    if (path.is_relative() && it != given.end()) path = directory_of_origin(it->second.origin) / path;
    std::error_code error;
    const std::filesystem::path absolute = std::filesystem::absolute(path, error);
    if (!error) path = absolute.lexically_normal();
    try {
      ProfileTable table = read_profile_csv(path.string());
      section.profile_x = std::move(table.x);
      section.profile_r = std::move(table.r);
    } catch (const ConfigError& e) {
      where.refuse(key, section.file, e.what());
    }
    section.file = path.string();
  }
}

}  // namespace

std::string format_real(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (error != std::errc{}) return "nan";
  return std::string(buffer, end);
}

const std::vector<KeySpec>& config_schema() {
  static const std::vector<KeySpec> schema = make_schema();
  return schema;
}

std::vector<std::string> numbered_sections_of(const std::vector<std::string>& names) {
  // Ordered by family (schema order), then by N.
  std::map<std::pair<std::size_t, std::int64_t>, std::string> sections;
  for (const auto& name : names) {
    const std::string section = split_name(name).section;
    const Numbered numbered = numbered_section(section);
    if (!numbered.family) continue;
    const auto family_index = static_cast<std::size_t>(numbered.family - families().data());
    sections.emplace(std::make_pair(family_index, numbered.number), section);
  }
  std::vector<std::string> ordered;
  for (const auto& [key, section] : sections) ordered.push_back(section);
  return ordered;
}

po::options_description config_options(const std::vector<std::string>& numbered_sections) {
  po::options_description options("Input keys (see dati run --help)");
  for (const auto& spec : config_schema()) {
    if (spec.numbered()) {
      for (const auto& section : numbered_sections) {
        if (family_like(section)->name != spec.family()) continue;
        options.add_options()((section + "." + spec.key).c_str(), po::value<std::string>(),
                              spec.help.c_str());
      }
    } else {
      options.add_options()(spec.name().c_str(), po::value<std::string>(), spec.help.c_str());
    }
  }
  return options;
}

std::vector<Assignment> read_ini(const InputSource& input) {
  // A UTF-8 byte-order mark (as some Windows editors write) is not part of the first line.
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  InputSource source{input.name, std::string()};
  const std::string_view text = input.text;
  source.text = text.substr(text.rfind(kByteOrderMark, 0) == 0 ? kByteOrderMark.size() : 0);
  const std::vector<ScannedLine> lines = scan_ini(source);
  // Names and duplicates, with line numbers (Boost reports neither).
  std::map<std::string, int> first_line;
  std::vector<std::string> names;
  for (const auto& line : lines) {
    const std::string origin = source.name + ":" + std::to_string(line.line);
    if (!find_key(line.name)) refuse(origin, line.name, line.value, unknown_key_reason(line.name));
    const auto [it, inserted] = first_line.emplace(line.name, line.line);
    if (!inserted) {
      refuse(origin, line.name, line.value,
             "given twice; expected each key once (first at line " + std::to_string(it->second) + ")");
    }
    names.push_back(line.name);
  }
  // The values, parsed by Boost.Program_options.
  const po::options_description options = config_options(numbered_sections_of(names));
  std::istringstream in(source.text);
  po::parsed_options parsed(&options);
  try {
    parsed = po::parse_config_file(in, options, /*allow_unregistered=*/true);
  } catch (const po::error& e) {
    throw ConfigError(source.name + ": " + e.what());
  }
  if (parsed.options.size() != lines.size()) {
    throw ConfigError(source.name + ": read " + std::to_string(parsed.options.size()) + " keys, expected " +
                      std::to_string(lines.size()) + " (a line the pre-scan and Boost read differently)");
  }
  std::vector<Assignment> assignments;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& option = parsed.options[i];
    const std::string origin = source.name + ":" + std::to_string(lines[i].line);
    if (option.string_key != lines[i].name || option.value.size() != 1 || option.unregistered) {
      throw ConfigError(origin + ": " + lines[i].name + ": read differently by Boost.Program_options ('" +
                        option.string_key + "')");
    }
    assignments.push_back({option.string_key, option.value.front(), origin});
  }
  return assignments;
}

Config build_config(const std::vector<Assignment>& file, const std::vector<Assignment>& command_line,
                    const std::string& input_name) {
  Config config;
  // The numbered sections of both sources, each family ordered by N.
  std::vector<std::string> names;
  for (const auto* list : {&file, &command_line}) {
    for (const auto& a : *list) names.push_back(a.name);
  }
  for (const auto& section : numbered_sections_of(names)) family_like(section)->add(config, section);

  std::map<std::string, Assignment> given;  // the assignment in force for each key
  for (const auto* list : {&file, &command_line}) {
    std::map<std::string, std::string> seen;  // duplicates within one source
    for (const auto& a : *list) {
      const KeySpec* spec = find_key(a.name);
      if (!spec) refuse(a.origin, a.name, a.value, unknown_key_reason(a.name));
      if (const auto [it, inserted] = seen.emplace(a.name, a.origin); !inserted) {
        refuse(a.origin, a.name, a.value,
               "given twice; expected each key once (first at " + it->second + ")");
      }
      const std::string section = split_name(a.name).section;
      const std::size_t index = spec->numbered() ? numbered_index(config, *family_like(section), section) : 0;
      if (const std::string reason = spec->parse(config, index, a.value); !reason.empty()) {
        refuse(a.origin, a.name, a.value, reason);
      }
      given[a.name] = a;
    }
  }
  const Origins where(given, input_name);
  resolve_irregularities(config, given, where);
  check_cross_keys(config, where);
  return config;
}

Config parse_config(const InputSource& source, const std::vector<Assignment>& command_line) {
  return build_config(read_ini(source), command_line, source.name);
}

KeySources::KeySources(const InputSource& source, const std::vector<Assignment>& command_line)
    : input_name_(source.name), given_(read_ini(source)) {
  given_.insert(given_.end(), command_line.begin(), command_line.end());
}

int KeySources::rank(const std::string& key) const {
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->name == key) return it->origin == "command line" ? 2 : 1;
  }
  return 0;
}

std::string KeySources::size_key() const {
  return io::size_key(rank("track.sleepers"), rank("track.elements_per_bay"));
}

void KeySources::refuse(const Config& config, const std::string& key, const std::string& reason) const {
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->name == key) io::refuse(it->origin, key, it->value, reason);
  }
  io::refuse(input_name_, key, field_text(config, key), reason);
}

void KeySources::refuse(const model::InputError& error) const {
  if (error.key().empty()) throw ConfigError(input_name_ + ": " + error.what());
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->name == error.key()) io::refuse(it->origin, error.key(), it->value, error.allowed());
  }
  io::refuse(input_name_, error.key(), error.value(), error.allowed());
}

std::string format_config(const Config& config) {
  const auto& schema = config_schema();
  std::ostringstream out;
  out << "# dati " << kVersion << ": effective configuration (loadable with dati run FILE)\n";
  auto write_key = [&out](const KeySpec& spec, const std::string& value) {
    std::string line = spec.key + " = " + value;
    std::string comment = spec.unit.empty() ? spec.allowed : spec.unit + ", " + spec.allowed;
    if (line.size() < 36) line.resize(36, ' ');
    out << line << "  # " << comment << '\n';
  };
  for (const auto& section : section_order(schema)) {
    if (const Family* f = family_like(section); f && section == f->name + ".N") {
      for (std::size_t i = 0; i < f->size(config); ++i) {
        out << "\n[" << f->section(config, i) << "]\n";
        for (const auto& spec : schema) {
          if (spec.section == section) write_key(spec, spec.print(config, i));
        }
      }
      continue;
    }
    out << "\n[" << section << "]\n";
    for (const auto& spec : schema) {
      if (spec.section == section) write_key(spec, spec.print(config, 0));
    }
  }
  return out.str();
}

/// A Config of defaults with one default element in each numbered family, for printing defaults.
Config defaults_with_one_of_each() {
  Config defaults;
  for (const auto& f : families()) f.add(defaults, f.name + ".N");
  return defaults;
}

std::string format_keys_help() {
  const auto& schema = config_schema();
  const Config defaults = defaults_with_one_of_each();
  std::ostringstream out;
  for (const auto& section : section_order(schema)) {
    const Family* f = family_like(section);
    out << "\n[" << section << "]";
    if (f) out << "  (any number of sections " << f->name << ".1, " << f->name << ".2, ...; none by default)";
    out << '\n';
    for (const auto& spec : schema) {
      if (spec.section != section) continue;
      out << "  --" << spec.name() << "=" << spec.print(defaults, 0);
      if (!spec.unit.empty()) out << " [" << spec.unit << "]";
      out << "\n        " << spec.help << ". Allowed: " << spec.allowed << ".\n";
    }
  }
  return out.str();
}

std::string format_keys_markdown() {
  const auto& schema = config_schema();
  const Config defaults = defaults_with_one_of_each();
  std::ostringstream out;
  out << "# Input reference\n\n"
      << "<!-- Generated by `dati --help-markdown` from the schema in io/config.cpp; "
         "tests/io_cli_test.cpp keeps this file in sync. Do not edit by hand. -->\n\n"
      << "`dati run [FILE.ini] [--section.key=value ...]` reads one INI file (Boost.Program_options syntax: "
         "`[section]`, then `key = value`; `#` starts a comment anywhere on a line; values are taken "
         "literally, "
         "without quotes). Every key can also be given on the command line as `--section.key=value`, which "
         "overrides the file. Without FILE the embedded default input is used (the paper's case, identical "
         "to "
         "`examples/paper-ice2.ini`); a key that the input does not set keeps the default listed here.\n\n"
      << "All values are SI (m, kg, s, N, Pa); z is positive downward. Track values (pad, sleeper, ballast, "
         "formation) are per rail seat; vehicle values are for the whole vehicle (the single-rail model "
         "halves them).\n\n"
      << "Errors (unknown key, malformed or out-of-range value, inconsistent keys, a train that would leave "
         "the "
         "track) end the run before any output file is created, with exit status 2 and one line on stderr: "
         "`<file>:<line>: <section.key> = <value>: <what is allowed>` (`command line` for arguments). "
         "What the values imply is checked too, before anything is allocated or written: the DOFs against "
         "the solver's integer type (the frontal solver's int32), the time steps (at least 1, at most "
         "2^53), the memory the run would hold (the in-core factor, or `solver.memory_budget`, and the "
         "run's vectors) against the physical memory, the scratch file against the free space of "
         "`solver.scratch_dir`, and the result file against the free space of its directory; "
         "`dati run --dry-run` prints these figures and the limits.\n";
  for (const auto& section : section_order(schema)) {
    out << "\n## [" << section << "]\n\n";
    if (const Family* f = family_like(section)) {
      out << "Any number of sections `[" << f->name << ".1]`, `[" << f->name
          << ".2]`, ... (N an integer >= 1)" << (f->name == "irregularity" ? "; their profiles add up" : "")
          << ". None by default. The defaults below apply to a key a section leaves out.\n\n";
    }
    out << "| key | unit | default | allowed | meaning |\n|---|---|---|---|---|\n";
    for (const auto& spec : schema) {
      if (spec.section != section) continue;
      const std::string value = spec.print(defaults, 0);
      // A '|' inside a cell must be escaped to stay in its column.
      auto cell = [](const std::string& text) {
        std::string escaped;
        for (const char c : text) {
          if (c == '|') escaped.push_back('\\');
          escaped.push_back(c);
        }
        return escaped;
      };
      out << "| `" << spec.key << "` | " << (spec.unit.empty() ? "-" : spec.unit) << " | "
          << (value.empty() ? "(empty)" : "`" + value + "`") << " | " << cell(spec.allowed) << " | "
          << cell(spec.help) << " |\n";
    }
  }
  return out.str();
}

}  // namespace dati::io
