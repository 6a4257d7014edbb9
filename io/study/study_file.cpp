#include "io/study/study_file.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <string_view>

#include "io/config/codecs.hpp"

namespace dati::io::study {
namespace {

using config_detail::read_integer_text;
using config_detail::read_real;
using config_detail::shown;
using config_detail::trim;

/// The [study] and [slurm] keys, for "unknown key" messages.
constexpr const char* kStudyKeys = "study.base, study.seed, study.samples, study.name, study.common_draws";
constexpr const char* kSlurmKeys =
    "slurm.partition, slurm.account, slurm.max_running, slurm.cases_per_task, slurm.time, slurm.memory";
/// The most values one range may give (a typing error such as 0:1e9:1 is refused, not expanded).
constexpr std::int64_t kMaxAxisValues = 100'000;

[[noreturn]] void refuse(const Assignment& line, const std::string& reason) {
  throw ConfigError(line.origin + ": " + shown(line.name) + " = " + shown(line.value) + ": " + reason);
}

std::vector<std::string> split(std::string_view text, char separator) {
  std::vector<std::string> parts;
  std::size_t from = 0;
  while (true) {
    const std::size_t at = text.find(separator, from);
    parts.emplace_back(
        trim(text.substr(from, at == std::string_view::npos ? std::string_view::npos : at - from)));
    if (at == std::string_view::npos) return parts;
    from = at + 1;
  }
}

/// `value` with at most 15 significant digits when that is within 1e-9 of a step of it: a range's
/// 0.1 + 2 x 0.1 is written 0.3, not 0.30000000000000004.
double tidy(double value, double step) {
  char text[32];
  std::snprintf(text, sizeof text, "%.15g", value);
  const double rounded = std::strtod(text, nullptr);
  return std::abs(rounded - value) <= 1e-9 * std::abs(step) ? rounded : value;
}

std::vector<std::string> range_values(const std::vector<std::string>& parts,
                                      const std::function<void(const std::string&)>& refuse) {
  const auto start = read_real(parts[0]), stop = read_real(parts[1]), step = read_real(parts[2]);
  if (!start || !stop || !step) refuse("a range start:stop:step needs three real numbers");
  if (*step == 0.0 && *start != *stop)
    refuse("the step of a range is 0; expected a step of the sign of stop - start");
  if (*step != 0.0 && (*stop - *start) / *step < 0.0)
    refuse("the step has the wrong sign; expected a step of the sign of stop - start");
  const double spans = *step == 0.0 ? 0.0 : (*stop - *start) / *step;
  if (!(spans < static_cast<double>(kMaxAxisValues)))
    refuse("more than " + std::to_string(kMaxAxisValues) + " values; expected a larger step");
  const auto count = static_cast<std::int64_t>(std::floor(spans + 1e-9)) + 1;
  std::vector<std::string> values;
  for (std::int64_t i = 0; i < count; ++i) {
    double value = *start + static_cast<double>(i) * *step;
    if (std::abs(value - *stop) <= 1e-9 * std::abs(*step)) value = *stop;
    values.push_back(format_real(tidy(value, *step)));
  }
  return values;
}

/// `name(a, b)` -> a, b; nullopt when `text` is not of that form.
std::optional<std::pair<double, double>> two_arguments(std::string_view text, std::string_view name) {
  if (text.rfind(name, 0) != 0) return std::nullopt;
  std::string_view rest = trim(text.substr(name.size()));
  if (rest.size() < 2 || rest.front() != '(' || rest.back() != ')') return std::nullopt;
  const std::vector<std::string> parts = split(rest.substr(1, rest.size() - 2), ',');
  if (parts.size() != 2) return std::nullopt;
  const auto a = read_real(parts[0]), b = read_real(parts[1]);
  if (!a || !b) return std::nullopt;
  return std::make_pair(*a, *b);
}

RandomAxis random_axis(const Assignment& line, const std::string& key) {
  RandomAxis axis{key, Distribution::Seed, 0.0, 0.0, line.value, line.origin};
  const std::string_view text = line.value;
  constexpr const char* kAllowed = "expected normal(mean, sd), lognormal(mean, cov), uniform(a, b) or seed";
  if (text == "seed") return axis;
  if (const auto args = two_arguments(text, "normal")) {
    if (!(args->second >= 0.0))
      refuse(line, "the standard deviation is negative; expected normal(mean, sd >= 0)");
    axis.distribution = Distribution::Normal;
    std::tie(axis.first, axis.second) = *args;
    return axis;
  }
  if (const auto args = two_arguments(text, "lognormal")) {
    if (!(args->first > 0.0) || !(args->second >= 0.0))
      refuse(line,
             "expected lognormal(mean > 0, cov >= 0): the mean and coefficient of variation of the value");
    axis.distribution = Distribution::Lognormal;
    std::tie(axis.first, axis.second) = *args;
    return axis;
  }
  if (const auto args = two_arguments(text, "uniform")) {
    if (!(args->first <= args->second)) refuse(line, "expected uniform(a, b) with a <= b");
    axis.distribution = Distribution::Uniform;
    std::tie(axis.first, axis.second) = *args;
    return axis;
  }
  refuse(line, kAllowed);
}

std::int64_t integer_value(const Assignment& line, std::int64_t minimum, std::int64_t maximum) {
  const std::string reason = config_detail::integer_refusal(
      read_integer_text(line.value), minimum, maximum,
      "an integer in [" + std::to_string(minimum) + ", " + std::to_string(maximum) + "]");
  if (!reason.empty()) refuse(line, reason);
  return *config_detail::read_integer(line.value);
}

/// The key of a [grid], [zip] or [random] line: an input key the study may vary.
std::string varied_key(const Assignment& line, std::string_view section) {
  const std::string key = line.name.substr(section.size() + 1);
  if (const std::string reason = input_key_refusal(key); !reason.empty()) refuse(line, reason);
  if (key == "output.file" || key == "output.summary")
    refuse(line, "the study names each case's outputs (DIR/cases/<case>/); expected any other input key");
  return key;
}

bool in_section(const std::string& name, std::string_view section) {
  return name.size() > section.size() && name.compare(0, section.size(), section) == 0 &&
         name[section.size()] == '.';
}

void read_study_key(StudyFile& study, const Assignment& line, const std::filesystem::path& directory) {
  const std::string key = line.name.substr(6);
  if (key == "base") {
    if (line.value.empty()) refuse(line, "expected the path of an input file");
    const std::filesystem::path base(line.value);
    study.base =
        (base.is_absolute() || directory.empty() ? base : directory / base).lexically_normal().string();
  } else if (key == "seed") {
    study.seed = static_cast<std::uint64_t>(integer_value(line, 0, std::numeric_limits<std::int64_t>::max()));
  } else if (key == "samples") {
    study.samples = integer_value(line, 0, kMaxCases);
  } else if (key == "common_draws") {
    if (line.value != "true" && line.value != "false") refuse(line, "expected true or false");
    study.common_draws = line.value == "true";
  } else if (key == "name") {
    if (line.value.empty() || line.value.find_first_of(" \t'\"\\$`") != std::string::npos)
      refuse(line, "expected a word without blanks or quotes");
    study.job_name = line.value;
  } else {
    refuse(line, std::string("unknown key; expected one of ") + kStudyKeys);
  }
}

void read_slurm_key(SlurmOptions& slurm, const Assignment& line) {
  const std::string key = line.name.substr(6);
  auto word = [&line]() {
    if (line.value.empty() || line.value.find_first_of(" \t'\"\\$`;&|") != std::string::npos)
      refuse(line, "expected a word without blanks, quotes or shell characters");
    return line.value;
  };
  if (key == "partition") {
    slurm.partition = word();
  } else if (key == "account") {
    slurm.account = word();
  } else if (key == "max_running") {
    slurm.max_running = integer_value(line, 0, kMaxCases);
  } else if (key == "cases_per_task") {
    slurm.cases_per_task = integer_value(line, 1, kMaxCases);
  } else if (key == "time") {
    slurm.time = word();
  } else if (key == "memory") {
    slurm.memory = word();
  } else {
    refuse(line, std::string("unknown key; expected one of ") + kSlurmKeys);
  }
}

}  // namespace

const char* axis_word(AxisKind kind) {
  switch (kind) {
    case AxisKind::Grid:
      return "grid";
    case AxisKind::Zip:
      return "zip";
    case AxisKind::Random:
      return "random";
  }
  return "";
}

std::vector<std::string> axis_values(const std::string& text,
                                     const std::function<void(const std::string&)>& refuse) {
  if (trim(text).empty()) refuse("no values; expected start:stop:step or a list of values");
  if (text.find(';') == std::string::npos) {
    const std::vector<std::string> parts = split(text, ':');
    if (parts.size() == 3) return range_values(parts, refuse);
  }
  std::vector<std::string> values = split(text, text.find(';') == std::string::npos ? ',' : ';');
  if (static_cast<std::int64_t>(values.size()) > kMaxAxisValues)
    refuse("more than " + std::to_string(kMaxAxisValues) + " values");
  return values;
}

std::int64_t StudyFile::grid_points() const {
  std::int64_t points = 1;
  for (const auto& axis : grid) points *= static_cast<std::int64_t>(axis.values.size());
  if (!zip.empty()) points *= static_cast<std::int64_t>(zip.front().values.size());
  return points;
}

std::int64_t StudyFile::cases() const {
  return grid_points() * std::max<std::int64_t>(samples, 1);
}

StudyFile read_study_file(const InputSource& source) {
  StudyFile study;
  study.name = source.name;
  study.job_name = std::filesystem::path(source.name).stem().string();
  const std::filesystem::path directory = std::filesystem::path(source.name).parent_path();
  std::map<std::string, std::string> seen;  // varied key -> where
  std::map<std::string, std::string> given;
  const Assignment* zip_first = nullptr;
  const std::vector<Assignment> lines = read_ini_lines(source);
  double points = 1.0;
  for (const auto& line : lines) {
    if (const auto [it, fresh] = given.emplace(line.name, line.origin); !fresh)
      refuse(line, "given twice; expected each key once (first at " + it->second + ")");
    auto note_varied = [&](const std::string& key) {
      if (const auto [it, fresh] = seen.emplace(key, line.origin); !fresh)
        refuse(line, "given twice (also at " + it->second + "); expected each input key in one section");
    };
    auto values = [&line]() {
      return axis_values(line.value, [&line](const std::string& reason) { refuse(line, reason); });
    };
    if (in_section(line.name, "study")) {
      read_study_key(study, line, directory);
    } else if (in_section(line.name, "slurm")) {
      read_slurm_key(study.slurm, line);
    } else if (in_section(line.name, "set")) {
      const std::string key = varied_key(line, "set");
      note_varied(key);
      study.fixed.push_back({key, line.value, line.origin});
    } else if (in_section(line.name, "grid")) {
      const std::string key = varied_key(line, "grid");
      note_varied(key);
      study.grid.push_back({key, values(), line.origin});
      points *= static_cast<double>(study.grid.back().values.size());
    } else if (in_section(line.name, "zip")) {
      const std::string key = varied_key(line, "zip");
      note_varied(key);
      study.zip.push_back({key, values(), line.origin});
      if (!zip_first) {
        zip_first = &line;
        points *= static_cast<double>(study.zip.back().values.size());
      } else if (study.zip.back().values.size() != study.zip.front().values.size()) {
        refuse(line, std::to_string(study.zip.back().values.size()) + " values; expected as many as " +
                         zip_first->name + " (" + std::to_string(study.zip.front().values.size()) + ", " +
                         zip_first->origin + "): [zip] lists vary together");
      }
    } else if (in_section(line.name, "random")) {
      const std::string key = varied_key(line, "random");
      note_varied(key);
      study.random.push_back(random_axis(line, key));
    } else {
      refuse(line, "unknown section; expected a key of [study], [set], [grid], [zip], [random] or [slurm]");
    }
  }
  const std::string samples_origin = given.count("study.samples") ? given["study.samples"] : source.name;
  if (!study.random.empty() && study.samples == 0) {
    throw ConfigError(samples_origin + ": study.samples = 0: [random] (" + study.random.front().origin +
                      ") draws per sample; expected study.samples >= 1");
  }
  if (points * static_cast<double>(std::max<std::int64_t>(study.samples, 1)) >
      static_cast<double>(kMaxCases)) {
    throw ConfigError(source.name + ": " + format_real(points) + " grid points x " +
                      std::to_string(std::max<std::int64_t>(study.samples, 1)) + " samples: more than " +
                      std::to_string(kMaxCases) + " cases; expected fewer values or samples");
  }
  return study;
}

}  // namespace dati::io::study
