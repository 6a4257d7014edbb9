#include "io/study/gather.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "io/config/codecs.hpp"
#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/output_files.hpp"
#include "io/study/study_directory.hpp"
#include "io/version.hpp"

namespace dati::io::study {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kLowestForce = "wheel_rail_force_N.min";
constexpr const char* kLargestForce = "wheel_rail_force_N.max";
constexpr const char* kAmplification = "dynamic_amplification";

/// One row of the table.
struct CaseRow {
  CaseState state = CaseState::Pending;
  std::string status;  ///< completed | failed | pending | running | interrupted
  std::map<std::string, double> maxima;
  double wall_s = kNaN;
};

/// The numbers of a summary's `max` object, flattened with '.'.
void flatten(const nlohmann::json& object, const std::string& prefix, std::map<std::string, double>& into) {
  for (const auto& [name, value] : object.items()) {
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    if (value.is_object())
      flatten(value, full, into);
    else if (value.is_number())
      into[full] = value.get<double>();
  }
}

CaseRow read_case(const fs::path& directory, std::int64_t number) {
  CaseRow row;
  nlohmann::json json;  // the summary, read once by case_state
  row.state = case_state(directory, number, &json);
  row.status = row.state == CaseState::Done ? "completed" : state_word(row.state);
  if (!json.is_object()) return row;
  if (row.state == CaseState::Pending && json.value("status", "") == "interrupted")
    row.status = "interrupted";
  if (row.state != CaseState::Done) return row;
  if (json.contains("max") && json.at("max").is_object()) flatten(json.at("max"), "", row.maxima);
  // The dynamic amplification: the largest wheel–rail force over the static wheel load.
  const auto largest = row.maxima.find(kLargestForce);
  if (json.contains("static_wheel_load_N") && json.at("static_wheel_load_N").is_number() &&
      largest != row.maxima.end()) {
    const double load = json.at("static_wheel_load_N").get<double>();
    row.maxima["static_wheel_load_N"] = load;
    if (load > 0.0) row.maxima[kAmplification] = largest->second / load;
  }
  if (json.contains("run") && json.at("run").is_object() && json.at("run").contains("wall_s") &&
      json.at("run").at("wall_s").is_number())
    row.wall_s = json.at("run").at("wall_s").get<double>();
  return row;
}

/// The SI unit of a summary maximum from its name's suffix ("displacement_m" -> "m").
std::string unit_of_maximum(const std::string& name) {
  const std::string last = name.substr(name.rfind('.') == std::string::npos ? 0 : name.rfind('.') + 1);
  const std::string field = (last == "max" || last == "min") ? name.substr(0, name.rfind('.')) : name;
  auto ends = [&field](const std::string& suffix) {
    return field.size() >= suffix.size() &&
           field.compare(field.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends("_m_s2")) return "m/s^2";
  if (ends("_m_s")) return "m/s";
  if (ends("_m")) return "m";
  if (ends("_N")) return "N";
  return "";
}

double value_or_nan(const std::string& text) {
  const auto value = config_detail::read_real(text);
  return value ? *value : kNaN;
}

bool numeric(const std::vector<std::string>& values) {
  return std::all_of(values.begin(), values.end(),
                     [](const std::string& v) { return config_detail::read_real(v).has_value(); });
}

/// The statistics of one output at one grid point.
struct Statistics {
  double count = 0, mean = kNaN, sd = kNaN, min = kNaN, max = kNaN;
  std::array<double, 4> quantiles{kNaN, kNaN, kNaN, kNaN};
};

Statistics statistics_of(std::vector<double> values) {
  Statistics s;
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  s.count = static_cast<double>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / s.count;
  double squares = 0.0;
  for (const double v : values) squares += (v - s.mean) * (v - s.mean);
  s.sd = values.size() > 1 ? std::sqrt(squares / (s.count - 1.0)) : 0.0;
  s.min = values.front();
  s.max = values.back();
  for (std::size_t i = 0; i < 4; ++i) s.quantiles[i] = quantile(values, kQuantiles[i]);
  return s;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string csv_number(double value) {
  return std::isnan(value) ? std::string() : format_real(value);
}

/// Everything gather writes, computed once.
struct StudyTable {
  const Manifest& manifest;
  std::vector<CaseRow> rows;
  std::vector<std::string> outputs;                ///< every maximum's name, sorted
  std::vector<std::vector<double>> output_values;  ///< [output][case]
  std::vector<std::int64_t> loss_of_contact;       ///< per case, 0/1
  std::vector<std::vector<Statistics>> stats;      ///< [output][grid point]
  std::vector<double> loss_fraction;               ///< per grid point
  std::vector<std::int64_t> completed;             ///< per grid point
};

StudyTable build_table(const fs::path& directory, const Manifest& manifest) {
  StudyTable t{manifest, {}, {}, {}, {}, {}, {}, {}};
  std::map<std::string, std::size_t> names;
  for (const auto& c : manifest.cases) {
    t.rows.push_back(read_case(directory, c.number));
    for (const auto& [name, value] : t.rows.back().maxima) names.emplace(name, 0);
  }
  for (auto& [name, index] : names) {
    index = t.outputs.size();
    t.outputs.push_back(name);
  }
  const std::size_t cases = t.rows.size();
  const auto points = static_cast<std::size_t>(manifest.grid_points);
  t.output_values.assign(t.outputs.size(), std::vector<double>(cases, kNaN));
  t.loss_of_contact.assign(cases, 0);
  for (std::size_t i = 0; i < cases; ++i) {
    for (const auto& [name, value] : t.rows[i].maxima) t.output_values[names[name]][i] = value;
    const auto lowest = t.rows[i].maxima.find(kLowestForce);
    t.loss_of_contact[i] = lowest != t.rows[i].maxima.end() && lowest->second <= 0.0;
  }
  t.completed.assign(points, 0);
  std::vector<double> losses(points, 0.0);
  for (std::size_t i = 0; i < cases; ++i) {
    const auto g = static_cast<std::size_t>(manifest.cases[i].grid_point);
    if (t.rows[i].state == CaseState::Done) {
      ++t.completed[g];
      losses[g] += static_cast<double>(t.loss_of_contact[i]);
    }
  }
  for (std::size_t g = 0; g < points; ++g)
    t.loss_fraction.push_back(t.completed[g] > 0 ? losses[g] / static_cast<double>(t.completed[g]) : kNaN);
  const std::size_t per_point = cases / std::max<std::size_t>(points, 1);
  for (const auto& column : t.output_values) {
    std::vector<Statistics> per_grid;
    for (std::size_t g = 0; g < points; ++g)
      per_grid.push_back(statistics_of(
          std::vector<double>(column.begin() + static_cast<std::ptrdiff_t>(g * per_point),
                              column.begin() + static_cast<std::ptrdiff_t>((g + 1) * per_point))));
    t.stats.push_back(std::move(per_grid));
  }
  return t;
}

/// The values of varied key `k` over `cases` (every case, or the first case of each grid point).
std::vector<std::string> key_values(const Manifest& m, std::size_t k, bool per_grid_point) {
  std::vector<std::string> values;
  const std::size_t step =
      per_grid_point ? m.cases.size() / static_cast<std::size_t>(std::max<std::int64_t>(m.grid_points, 1))
                     : 1;
  for (std::size_t i = 0; i < m.cases.size(); i += step) values.push_back(m.cases[i].values[k]);
  return values;
}

void write_parameter(hid_t group, const ManifestKey& key, const std::vector<std::string>& values) {
  h5::Handle dataset;
  if (numeric(values)) {
    std::vector<double> numbers;
    for (const auto& v : values) numbers.push_back(value_or_nan(v));
    dataset = h5::write_vector(group, key.key, numbers, key.unit);
  } else {
    dataset = h5::write_string_vector(group, key.key, values);
    if (!key.unit.empty()) h5::set_attribute(dataset.get(), "unit", key.unit);
  }
  h5::set_attribute(dataset.get(), "axis", key.axis);
}

void write_study_h5(const fs::path& path, const StudyTable& t) {
  const Manifest& m = t.manifest;
  h5::Handle file = h5::create_file(path.string());
  h5::set_attribute(file.get(), "format", "dati-study");
  h5::set_attribute(file.get(), "format_version", std::int64_t{1});
  h5::set_attribute(file.get(), "name", m.name);
  h5::set_attribute(file.get(), "study_file", m.study_file);
  h5::set_attribute(file.get(), "base", m.base);
  h5::set_attribute(file.get(), "cases", static_cast<std::int64_t>(m.cases.size()));
  h5::set_attribute(file.get(), "grid_points", m.grid_points);
  h5::set_attribute(file.get(), "samples", m.samples);
  h5::set_attribute(file.get(), "seed", static_cast<std::int64_t>(m.seed));
  h5::set_attribute(file.get(), "dati_version", std::string(kVersion));

  std::vector<std::int64_t> number, grid_point, sample;
  std::vector<std::string> status, result;
  std::vector<double> wall;
  for (std::size_t i = 0; i < m.cases.size(); ++i) {
    number.push_back(m.cases[i].number);
    grid_point.push_back(m.cases[i].grid_point);
    sample.push_back(m.cases[i].sample);
    status.push_back(t.rows[i].status);
    result.push_back(case_directory(m.cases[i].number) + "/" + kCaseResult);
    wall.push_back(t.rows[i].wall_s);
  }
  {
    h5::Handle cases = h5::create_group(file.get(), "cases");
    h5::write_int64_vector(cases.get(), "case", number);
    h5::write_int64_vector(cases.get(), "grid_point", grid_point);
    h5::write_int64_vector(cases.get(), "sample", sample);
    h5::write_string_vector(cases.get(), "status", status);
    h5::write_string_vector(cases.get(), "result", result);
    h5::write_vector(cases.get(), "wall_s", wall, "s");
    h5::write_int64_vector(cases.get(), "loss_of_contact", t.loss_of_contact);
    h5::Handle parameters = h5::create_group(cases.get(), "parameters", true);
    for (std::size_t k = 0; k < m.keys.size(); ++k)
      write_parameter(parameters.get(), m.keys[k], key_values(m, k, false));
    h5::Handle maxima = h5::create_group(cases.get(), "max");
    for (std::size_t o = 0; o < t.outputs.size(); ++o)
      h5::write_vector(maxima.get(), t.outputs[o], t.output_values[o], unit_of_maximum(t.outputs[o]));
  }
  {
    h5::Handle grid = h5::create_group(file.get(), "grid");
    std::vector<std::int64_t> points;
    for (std::int64_t g = 0; g < m.grid_points; ++g) points.push_back(g);
    h5::write_int64_vector(grid.get(), "grid_point", points);
    h5::Handle parameters = h5::create_group(grid.get(), "parameters", true);
    for (std::size_t k = 0; k < m.keys.size(); ++k)
      if (m.keys[k].axis != "random") write_parameter(parameters.get(), m.keys[k], key_values(m, k, true));
  }
  h5::Handle statistics = h5::create_group(file.get(), "statistics");
  h5::write_int64_vector(statistics.get(), "count", t.completed);
  h5::write_vector(statistics.get(), "loss_of_contact_fraction", t.loss_fraction, "");
  for (std::size_t o = 0; o < t.outputs.size(); ++o) {
    h5::Handle group = h5::create_group(statistics.get(), t.outputs[o]);
    const std::string unit = unit_of_maximum(t.outputs[o]);
    auto column = [&](const char* name, auto field) {
      std::vector<double> values;
      for (const Statistics& s : t.stats[o]) values.push_back(field(s));
      h5::write_vector(group.get(), name, values, unit);
    };
    column("mean", [](const Statistics& s) { return s.mean; });
    column("sd", [](const Statistics& s) { return s.sd; });
    column("min", [](const Statistics& s) { return s.min; });
    column("max", [](const Statistics& s) { return s.max; });
    column("q05", [](const Statistics& s) { return s.quantiles[0]; });
    column("q50", [](const Statistics& s) { return s.quantiles[1]; });
    column("q95", [](const Statistics& s) { return s.quantiles[2]; });
    column("q99", [](const Statistics& s) { return s.quantiles[3]; });
  }
  statistics.close();
  file.close();
}

std::string cases_csv(const StudyTable& t) {
  const Manifest& m = t.manifest;
  std::ostringstream csv;
  csv << "case,grid_point,sample,status";
  for (const auto& key : m.keys) csv << ',' << csv_field(key.key);
  for (const auto& name : t.outputs) csv << ',' << csv_field(name);
  csv << ",loss_of_contact,wall_s,result\n";
  for (std::size_t i = 0; i < m.cases.size(); ++i) {
    const ManifestCase& c = m.cases[i];
    csv << c.number << ',' << c.grid_point << ',' << c.sample << ',' << t.rows[i].status;
    for (const auto& value : c.values) csv << ',' << csv_field(value);
    for (const auto& column : t.output_values) csv << ',' << csv_number(column[i]);
    csv << ',' << t.loss_of_contact[i] << ',' << csv_number(t.rows[i].wall_s) << ','
        << case_directory(c.number) << '/' << kCaseResult << '\n';
  }
  return csv.str();
}

std::string statistics_csv(const StudyTable& t) {
  const Manifest& m = t.manifest;
  std::ostringstream csv;
  csv << "grid_point";
  std::vector<std::size_t> grid_keys;
  for (std::size_t k = 0; k < m.keys.size(); ++k)
    if (m.keys[k].axis != "random") {
      grid_keys.push_back(k);
      csv << ',' << csv_field(m.keys[k].key);
    }
  csv << ",output,count,mean,sd,min,max,q05,q50,q95,q99\n";
  const std::size_t per_point =
      m.cases.size() / static_cast<std::size_t>(std::max<std::int64_t>(m.grid_points, 1));
  for (std::int64_t g = 0; g < m.grid_points; ++g) {
    const ManifestCase& first = m.cases[static_cast<std::size_t>(g) * per_point];
    std::string head = std::to_string(g);
    for (const std::size_t k : grid_keys) {
      head += ',';
      head += csv_field(first.values[k]);
    }
    for (std::size_t o = 0; o < t.outputs.size(); ++o) {
      const Statistics& s = t.stats[o][static_cast<std::size_t>(g)];
      csv << head << ',' << csv_field(t.outputs[o]) << ',' << t.completed[static_cast<std::size_t>(g)] << ','
          << csv_number(s.mean) << ',' << csv_number(s.sd) << ',' << csv_number(s.min) << ','
          << csv_number(s.max);
      for (const double q : s.quantiles) csv << ',' << csv_number(q);
      csv << '\n';
    }
    csv << head << ",loss_of_contact_fraction," << t.completed[static_cast<std::size_t>(g)] << ','
        << csv_number(t.loss_fraction[static_cast<std::size_t>(g)]) << ",,,,,,,\n";
  }
  return csv.str();
}

StudyCounts counts_of(const std::vector<CaseRow>& rows) {
  StudyCounts counts;
  for (const auto& row : rows) counts.count(row.state);
  return counts;
}

}  // namespace

void StudyCounts::count(CaseState state) {
  ++total;
  switch (state) {
    case CaseState::Done:
      ++done;
      break;
    case CaseState::Running:
      ++running;
      break;
    case CaseState::Failed:
      ++failed;
      break;
    case CaseState::Pending:
      ++pending;
      break;
  }
}

double quantile(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

StudyCounts gather_study(const fs::path& directory, std::ostream& out) {
  const Manifest manifest = read_manifest(directory);
  const StudyTable table = build_table(directory, manifest);
  const fs::path h5_path = directory / "study.h5";
  const fs::path partial = directory / "study.h5.partial";
  write_study_h5(partial, table);
  std::error_code error;
  fs::rename(partial, h5_path, error);
  if (error)
    throw IoError(h5_path.string() + ": cannot rename " + partial.string() + " to it: " + error.message());
  write_file_atomically((directory / "study.csv").string(), cases_csv(table), "the study's table");
  write_file_atomically((directory / "study-statistics.csv").string(), statistics_csv(table),
                        "the study's statistics");
  const StudyCounts counts = counts_of(table.rows);
  out << "dati study gather: " << counts.done << " of " << counts.total << " cases completed";
  if (counts.failed + counts.running + counts.pending > 0)
    out << " (" << counts.failed << " failed, " << counts.running << " running, " << counts.pending
        << " pending)";
  out << "\n"
      << h5_path.string() << "\n"
      << (directory / "study.csv").string() << "\n"
      << (directory / "study-statistics.csv").string() << "\n";
  return counts;
}

StudyCounts print_study_status(const fs::path& directory, std::ostream& out) {
  const Manifest manifest = read_manifest(directory);
  StudyCounts counts;
  std::vector<std::int64_t> failed;
  for (const auto& c : manifest.cases) {
    const CaseState state = case_state(directory, c.number);
    counts.count(state);
    if (state == CaseState::Failed) failed.push_back(c.number);
  }
  out << "study " << manifest.name << ": " << counts.total << " cases: " << counts.done << " done, "
      << counts.running << " running, " << counts.failed << " failed, " << counts.pending << " pending\n";
  for (std::size_t i = 0; i < failed.size() && i < 20; ++i) {
    const fs::path record = directory / case_directory(failed[i]) / kCaseFailed;
    std::string message;
    std::ifstream in(record, std::ios::binary);
    try {
      message = nlohmann::json::parse(in).value("message", "");
    } catch (const nlohmann::json::exception&) {
      message = "(failure record unreadable)";
    }
    out << "  failed: case " << failed[i] << ": " << message << "\n";
  }
  if (failed.size() > 20) out << "  ... and " << failed.size() - 20 << " more failed cases\n";
  return counts;
}

}  // namespace dati::io::study
