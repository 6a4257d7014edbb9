// The comparisons of two runs' CSV files and the markdown table of a results file
// (bench/long_track_bench.hpp).
#include "bench/long_track_bench.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/config.hpp"

namespace dati::bench {
namespace {

using json = nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------
// Comparisons

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  ///< per column
  std::vector<std::string> keys;            ///< per row: the text of the leading non-numeric fields
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return fields;
}

/// Reads a CSV written by this program. `key_columns` leading columns are compared as text (the
/// envelope's field and index; the probe file's step), the others as numbers.
CsvTable read_csv(const std::string& path, std::size_t key_columns) {
  std::ifstream in(path);
  if (!in) throw std::system_error(errno, std::generic_category(), "cannot open " + path);
  CsvTable table;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> header = split(line);
  if (header.size() <= key_columns) throw std::runtime_error(path + ": no value columns");
  table.columns.assign(header.begin() + static_cast<std::ptrdiff_t>(key_columns), header.end());
  table.values.resize(table.columns.size());
  std::int64_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != header.size()) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + std::to_string(fields.size()) +
                               " fields, the header has " + std::to_string(header.size()));
    }
    std::string key;
    for (std::size_t c = 0; c < key_columns; ++c) key += fields[c] + ",";
    table.keys.push_back(key);
    for (std::size_t c = key_columns; c < fields.size(); ++c) {
      const std::string& text = fields[c];
      double value = 0.0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc() || end != text.data() + text.size()) {
        throw std::runtime_error(path + ":" + std::to_string(number) + ": '" + text + "' is not a number");
      }
      table.values[c - key_columns].push_back(value);
    }
  }
  return table;
}

}  // namespace

/// Per column: max |a - b| / max(|a|, |b|) over the rows (0 when both columns are all zero).
int compare_csv(const std::string& pair, const char* kind, std::size_t key_columns,
                const std::string& label) {
  const std::size_t comma = pair.find(',');
  if (comma == std::string::npos)
    throw std::invalid_argument(std::string("--compare-") + kind + "=" + pair +
                                ": expected two paths, A.csv,B.csv");
  const std::string path_a = pair.substr(0, comma), path_b = pair.substr(comma + 1);
  const CsvTable a = read_csv(path_a, key_columns), b = read_csv(path_b, key_columns);
  if (a.columns != b.columns) throw std::runtime_error(path_a + " and " + path_b + " have different columns");
  if (a.keys != b.keys) {
    throw std::runtime_error(path_a + " and " + path_b + " have different rows (" +
                             std::to_string(a.keys.size()) + " and " + std::to_string(b.keys.size()) + ")");
  }
  json columns = json::object();
  double worst = 0.0;
  std::string worst_column;
  for (std::size_t c = 0; c < a.columns.size(); ++c) {
    double difference = 0.0, peak = 0.0;
    for (std::size_t r = 0; r < a.values[c].size(); ++r) {
      const double x = a.values[c][r], y = b.values[c][r];
      // Both infinite of the same sign (an envelope never reached) count as equal.
      if (x != y) difference = std::max(difference, std::abs(x - y));
      if (std::isfinite(x)) peak = std::max(peak, std::abs(x));
      if (std::isfinite(y)) peak = std::max(peak, std::abs(y));
    }
    const double relative = difference == 0.0 ? 0.0 : (peak > 0.0 ? difference / peak : INFINITY);
    columns[a.columns[c]] = {{"max_abs_difference", difference}, {"peak", peak}, {"relative", relative}};
    if (worst_column.empty() || relative > worst) {
      worst = relative;
      worst_column = a.columns[c];
    }
  }
  json line = {{"compare", kind},
               {"label", label.empty() ? std::string(kind) : label},
               {"a", path_a},
               {"b", path_b},
               {"rows", a.keys.size()},
               {"max_relative_difference", worst},
               {"worst_column", worst_column},
               {"columns", columns}};
  std::cout << line.dump() << std::endl;
  return 0;
}

namespace {

// ---------------------------------------------------------------------------------------------
// The table

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}
std::string general(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*g", digits, value);
  return text;
}

}  // namespace

/// The markdown table of a results file: one row per case line (comparison lines are listed after it).
int print_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::system_error(errno, std::generic_category(), "cannot open " + path);
  std::vector<json> cases, comparisons;
  std::string text;
  while (std::getline(in, text)) {
    if (text.empty()) continue;
    json line = json::parse(text);
    (line.contains("compare") ? comparisons : cases).push_back(std::move(line));
  }
  // The 1 km case of each group (same irregularity, solver, storage, tolerance), for the ratio.
  const auto group = [](const json& c) {
    return c.at("irregularity").get<std::string>() + "|" + c.at("solver").get<std::string>() + "|" +
           (c.at("out_of_core").get<bool>() ? "ooc" : "core") + "|" +
           general(c.at("window_tolerance").get<double>(), 17);
  };
  // A case that wrote CSVs (the comparison runs) is not a reference: the CSVs cost time.
  const auto wrote_csv = [](const json& c) {
    return !c.value("probe_csv", std::string()).empty() || !c.value("envelopes_csv", std::string()).empty();
  };
  std::map<std::string, double> per_step_1km;
  for (const json& c : cases) {
    if (c.at("length_km").get<double>() == 1.0 && c.at("steps").get<std::int64_t>() > 0 && !wrote_csv(c))
      per_step_1km.emplace(group(c), c.at("seconds_per_step").get<double>());
  }
  std::cout << "| case | DOFs | steps run / passage | per step ms | CPU per step ms | per step / 1 km | s "
               "per metre (passage) | "
               "passage s | setup s | factorize s | peak RSS MiB | scratch MB read (passage) | "
               "RSS above 64 MiB, bytes/DOF | status |\n";
  std::cout << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  bool any_scaled = false;
  for (const json& c : cases) {
    const auto steps = c.at("steps").get<std::int64_t>();
    const auto passage = c.at("passage_steps").get<std::int64_t>();
    const auto dofs = c.at("dofs").get<std::int64_t>();
    const bool scaled = c.at("passage_scaled").get<bool>();
    any_scaled = any_scaled || scaled;
    const std::string mark = scaled ? " *" : "";
    const double per_step = c.at("seconds_per_step").get<double>();
    const auto one_km = per_step_1km.find(group(c));
    const std::string ratio = one_km != per_step_1km.end() && one_km->second > 0.0 && !wrote_csv(c)
                                  ? fixed(per_step / one_km->second, 2)
                                  : "–";
    const double scratch_read = static_cast<double>(c.at("scratch_bytes_read").get<std::uint64_t>());
    const double scratch_passage =
        steps > 0 ? scratch_read * static_cast<double>(passage) / static_cast<double>(steps) : 0.0;
    const double rss = static_cast<double>(c.at("peak_rss_bytes").get<std::uint64_t>());
    const double above = rss - 64.0 * 1048576.0;
    std::cout << "| " << c.at("label").get<std::string>() << " | " << dofs << " | " << steps << " / "
              << passage << " | " << general(per_step * 1e3, 3) << " | "
              << general(c.value("cpu_seconds_per_step", 0.0) * 1e3, 3) << " | " << ratio << " | "
              << general(c.at("passage_seconds_per_metre").get<double>(), 3) << mark << " | "
              << general(c.at("passage_seconds").get<double>(), 4) << mark << " | "
              << general(c.at("setup_seconds").get<double>(), 3) << " | "
              << general(c.at("factorize_seconds").get<double>(), 3) << " | " << fixed(rss / 1048576.0, 1)
              << " | "
              << (c.at("out_of_core").get<bool>() ? general(scratch_passage / 1e6, 4) + mark
                                                  : std::string("–"))
              << " | " << (above > 0.0 ? fixed(above / static_cast<double>(dofs), 1) : std::string("≤ 0"))
              << " | " << c.at("status").get<std::string>() << " |\n";
  }
  if (any_scaled) {
    std::cout << "\n\\* extrapolated to the whole passage from the steps run: setup + (per step) × (passage "
                 "steps) + finish; scratch bytes read scaled by passage steps / steps run.\n";
  }
  if (!comparisons.empty()) {
    std::cout << "\n| comparison | rows | max relative difference | worst quantity |\n|---|---:|---:|---|\n";
    for (const json& c : comparisons) {
      std::cout << "| " << c.value("label", c.at("compare").get<std::string>()) << " | " << c.at("rows")
                << " | " << general(c.at("max_relative_difference").get<double>(), 3) << " | "
                << c.at("worst_column").get<std::string>() << " |\n";
    }
    std::cout << "\nrelative difference: per quantity (CSV column), max over the steps (nodes) of |a − b| "
                 "divided by the quantity's peak magnitude max(|a|, |b|).\n";
  }
  return 0;
}

}  // namespace dati::bench
