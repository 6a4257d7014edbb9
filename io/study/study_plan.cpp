#include "io/study/study_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "io/default_input.hpp"
#include "io/output_files.hpp"
#include "io/progress.hpp"
#include "io/run_limits.hpp"
#include "io/run_validation.hpp"
#include "io/study/draws.hpp"
#include "io/study/study_directory.hpp"
#include "io/version.hpp"

namespace dati::io::study {
namespace {

namespace fs = std::filesystem;

std::string unit_of(const std::string& key) {
  const KeySpec* spec = find_input_key(key);
  return spec ? spec->unit : std::string();
}

/// The case's value of a [random] key as it goes into its input.
std::string drawn_text(const RandomAxis& axis, std::size_t index, std::uint64_t seed) {
  const double value = draw(axis, index, seed);
  if (axis.distribution == Distribution::Seed) return std::to_string(static_cast<std::uint64_t>(value));
  return format_real(value);
}

/// The case's input text: a header saying what it is, then the effective configuration.
std::string case_input_text(const StudyFile& study, const StudyCase& c, const model::Config& config) {
  std::string text = "# dati study " + study.job_name + ", case " + std::to_string(c.number) +
                     " (grid point " + std::to_string(c.grid_point) + ", sample " + std::to_string(c.sample) +
                     ", seed " + std::to_string(c.seed) + ")\n# varied:";
  for (const auto& o : c.overrides) text += " " + o.name + " = " + o.value + ";";
  text += "\n# `dati run input.ini` in this directory gives result.h5 and summary.json again.\n";
  return text + format_config(config);
}

/// Seconds a case is predicted to take on one core (the model of study_plan.hpp).
double predicted_seconds(const RunPrediction& p) {
  return kSecondsPerCase + kSecondsPerDofStep * p.dofs * std::max(p.steps, 1.0);
}

nlohmann::json manifest_json(const StudyFile& study, const InputSource& base,
                             const std::vector<VariedKey>& keys) {
  nlohmann::json manifest;
  manifest["format"] = kManifestFormat;
  manifest["format_version"] = kManifestVersion;
  manifest["study"] = study.name;
  manifest["name"] = study.job_name;
  manifest["base"] = base.name;
  manifest["base_embedded"] = base.name == kDefaultInputName;
  manifest["seed"] = study.seed;
  manifest["samples"] = study.samples;
  manifest["common_draws"] = study.common_draws;
  manifest["grid_points"] = study.grid_points();
  manifest["cases"] = study.cases();
  manifest["dati_version"] = kVersion;
  nlohmann::json varied = nlohmann::json::array();
  for (const auto& key : keys)
    varied.push_back({{"key", key.key}, {"axis", axis_word(key.kind)}, {"unit", key.unit}});
  for (std::size_t i = 0; i < study.random.size(); ++i)
    varied[study.grid.size() + study.zip.size() + i]["distribution"] = study.random[i].written;
  manifest["varied"] = varied;
  manifest["case_list"] = nlohmann::json::array();
  return manifest;
}

/// Refuses a DIR that holds anything: a plan is written whole into a fresh directory.
void check_fresh_directory(const fs::path& directory) {
  std::error_code error;
  const auto status = fs::status(directory, error);
  if (!fs::exists(status)) return;
  if (!fs::is_directory(status))
    throw ConfigError("command line: -o " + directory.string() +
                      ": not a directory; expected a new directory");
  if (!fs::is_empty(directory, error))
    throw ConfigError(
        "command line: -o " + directory.string() +
        ": not empty; expected a new or empty directory (a study directory is planned once: run, "
        "gather or status take it as it is)");
}

}  // namespace

std::vector<VariedKey> varied_keys(const StudyFile& study) {
  std::vector<VariedKey> keys;
  for (const auto& axis : study.grid) keys.push_back({axis.key, AxisKind::Grid, unit_of(axis.key)});
  for (const auto& axis : study.zip) keys.push_back({axis.key, AxisKind::Zip, unit_of(axis.key)});
  for (const auto& axis : study.random) keys.push_back({axis.key, AxisKind::Random, unit_of(axis.key)});
  return keys;
}

StudyCase study_case(const StudyFile& study, std::int64_t number) {
  StudyCase c;
  const std::int64_t samples = std::max<std::int64_t>(study.samples, 1);
  c.number = number;
  c.grid_point = number / samples;
  c.sample = study.samples > 0 ? number % samples : 0;
  c.seed = case_seed(study.seed, study.common_draws ? c.sample : number);
  const std::string tag = ", case " + std::to_string(number);
  // The grid point in mixed radix: the zip lists fastest, then the [grid] lists from the last.
  std::int64_t rest = c.grid_point;
  std::size_t zip_index = 0;
  if (!study.zip.empty()) {
    const auto n = static_cast<std::int64_t>(study.zip.front().values.size());
    zip_index = static_cast<std::size_t>(rest % n);
    rest /= n;
  }
  std::vector<std::size_t> grid_index(study.grid.size());
  for (std::size_t i = study.grid.size(); i-- > 0;) {
    const auto n = static_cast<std::int64_t>(study.grid[i].values.size());
    grid_index[i] = static_cast<std::size_t>(rest % n);
    rest /= n;
  }
  for (std::size_t i = 0; i < study.grid.size(); ++i)
    c.overrides.push_back(
        {study.grid[i].key, study.grid[i].values[grid_index[i]], study.grid[i].origin + tag});
  for (const auto& axis : study.zip)
    c.overrides.push_back({axis.key, axis.values[zip_index], axis.origin + tag});
  for (std::size_t i = 0; i < study.random.size(); ++i) {
    const RandomAxis& axis = study.random[i];
    c.overrides.push_back({axis.key, drawn_text(axis, i, c.seed), axis.origin + tag});
  }
  return c;
}

std::string slurm_script(const StudyFile& study, const fs::path& directory, const StudyPrediction& prediction,
                         const std::string& dati_path) {
  const SlurmOptions& slurm = study.slurm;
  const std::int64_t tasks = (prediction.cases + slurm.cases_per_task - 1) / slurm.cases_per_task;
  // A task's limits: ten times the prediction of the largest case (at least ten minutes), and one
  // and a half times its memory plus 200 MiB for the process (at least 500 MiB).
  const double task_seconds =
      std::max(600.0, 10.0 * prediction.largest_seconds * static_cast<double>(slurm.cases_per_task));
  const double memory_mib =
      std::max(500.0, std::ceil(1.5 * prediction.largest_memory_bytes / 1048576.0) + 200.0);
  const std::string dir = directory.string();
  std::string s = "#!/bin/bash\n";
  s += "# dati study " + study.job_name + ": " + std::to_string(prediction.cases) + " cases, " +
       std::to_string(tasks) + " array tasks of " + std::to_string(slurm.cases_per_task) + " case(s).\n";
  s += "# Submit: sbatch " + dir + "/slurm.sbatch   Then: dati study status " + dir + "; dati study gather " +
       dir + "\n";
  s += "# Each task runs its cases with `dati study run DIR --case I`: a case already complete, or held by\n"
       "# another runner, is skipped, so resubmitting the script reruns only what is missing.\n";
  s += "#SBATCH --job-name=dati-" + study.job_name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(tasks - 1) +
       (slurm.max_running > 0 ? "%" + std::to_string(slurm.max_running) : "") + "\n";
  s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  s += "#SBATCH --time=" + (slurm.time.empty() ? format_hours_minutes_seconds(task_seconds) : slurm.time) +
       "\n";
  s += "#SBATCH --mem=" +
       (slurm.memory.empty() ? std::to_string(static_cast<long long>(memory_mib)) + "M" : slurm.memory) +
       "\n";
  s += "#SBATCH --output=" + dir + "/slurm/%A_%a.out\n";
  // dati stops at the end of a step on SIGTERM and keeps the case as interrupted (rerun later).
  s += "#SBATCH --signal=TERM@60\n";
  if (!slurm.partition.empty()) s += "#SBATCH --partition=" + slurm.partition + "\n";
  if (!slurm.account.empty()) s += "#SBATCH --account=" + slurm.account + "\n";
  s += "set -u\n";
  s += "export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1\n";
  s += "dati=\"${DATI_EXE:-" + dati_path + "}\"\n";
  s += "first=$(( SLURM_ARRAY_TASK_ID * " + std::to_string(slurm.cases_per_task) + " ))\n";
  s += "last=$(( first + " + std::to_string(slurm.cases_per_task - 1) + " ))\n";
  s += "(( last < " + std::to_string(prediction.cases) +
       " )) || last=" + std::to_string(prediction.cases - 1) + "\n";
  s += "status=0\n";
  s += "for (( i = first; i <= last; i++ )); do\n";
  s += "  \"$dati\" study run '" + dir + "' --case \"$i\" || status=$?\n";
  s += "done\n";
  s += "exit \"$status\"\n";
  return s;
}

StudyPrediction plan_study(const StudyFile& study, const InputSource& base, const InputSource& study_text,
                           const PlanOptions& options, std::ostream& out) {
  const std::vector<VariedKey> keys = varied_keys(study);
  const std::int64_t cases = study.cases();
  const fs::path directory =
      options.directory.empty() ? fs::path() : fs::absolute(options.directory).lexically_normal();
  const fs::path partial = directory.string() + ".partial";
  // A plan that fails (an invalid case, a full disk) leaves nothing behind.
  struct RemoveOnFailure {
    const fs::path* path = nullptr;
    ~RemoveOnFailure() {
      std::error_code ignored;
      if (path) fs::remove_all(*path, ignored);
    }
  } cleanup;
  if (!options.dry_run) {
    cleanup.path = &partial;
    check_fresh_directory(directory);
    std::error_code error;
    fs::remove_all(partial, error);  // left by a plan that did not end
    fs::create_directories(partial / "cases", error);
    if (error) throw IoError(partial.string() + ": cannot create the study directory: " + error.message());
    fs::create_directories(partial / "slurm", error);
  }
  nlohmann::json manifest = manifest_json(study, base, keys);
  StudyPrediction prediction;
  prediction.cases = cases;
  for (std::int64_t number = 0; number < cases; ++number) {
    StudyCase c = study_case(study, number);
    std::vector<Assignment> assignments = study.fixed;
    assignments.insert(assignments.end(), c.overrides.begin(), c.overrides.end());
    assignments.push_back({"output.file", kCaseResult, "study (the case's result)"});
    assignments.push_back({"output.summary", kCaseSummary, "study (the case's summary)"});
    const auto plan = validate_input(base, assignments);
    // The keys its run gives dati run: [set], the varied ones, and every measured profile's file
    // as the absolute path read now (a relative one was taken from the base's directory, or the
    // planner's working directory, neither of which the runner has).
    nlohmann::json run_keys = nlohmann::json::array();
    for (std::size_t i = 0; i + 2 < assignments.size(); ++i)
      run_keys.push_back({assignments[i].name, assignments[i].value});
    for (const auto& irregularity : plan->config.irregularities)
      if (!irregularity.file.empty()) run_keys.push_back({irregularity.name + ".file", irregularity.file});
    const std::string text = case_input_text(study, c, plan->config);
    const RunPrediction run = predict_run(*plan, base.text.size() + text.size());
    const double seconds = predicted_seconds(run);
    prediction.cpu_seconds += seconds;
    prediction.disk_bytes += run.output_bytes + run.scratch_bytes;
    if (seconds > prediction.largest_seconds) {
      prediction.largest_case = number;
      prediction.largest_seconds = seconds;
      prediction.largest_dofs = run.dofs;
      prediction.largest_steps = run.steps;
    }
    prediction.largest_memory_bytes = std::max(prediction.largest_memory_bytes, run.memory_bytes);
    nlohmann::json values = nlohmann::json::array();
    for (const auto& o : c.overrides) values.push_back(o.value);
    manifest["case_list"].push_back({{"case", number},
                                     {"grid_point", c.grid_point},
                                     {"sample", c.sample},
                                     {"seed", c.seed},
                                     {"values", values},
                                     {"predicted_s", seconds}});
    if (!options.dry_run) {
      const fs::path case_dir = partial / case_directory(number);
      std::error_code error;
      fs::create_directories(case_dir, error);
      if (error) throw IoError(case_dir.string() + ": cannot create the case directory: " + error.message());
      write_file_durably((case_dir / kCaseInput).string(), text, "the case's input");
      const nlohmann::json record = {{"case", number},
                                     {"grid_point", c.grid_point},
                                     {"sample", c.sample},
                                     {"seed", c.seed},
                                     {"base_embedded", base.name == kDefaultInputName},
                                     {"keys", run_keys}};
      write_file_durably((case_dir / kCaseKeys).string(), record.dump(1) + "\n", "the case's keys");
    }
  }
  out << "dati study plan" << (options.dry_run ? " --dry-run: " : ": ") << study.name << " is valid\n";
  const std::int64_t points = study.grid_points();
  out << "cases: " << cases << " (" << points << (points == 1 ? " grid point x " : " grid points x ")
      << std::max<std::int64_t>(study.samples, 1)
      << (study.samples > 1    ? " samples"
          : study.samples == 1 ? " sample"
                               : " case each")
      << ")\n";
  out << "predicted_cpu_s: " << format_real(std::round(prediction.cpu_seconds * 10.0) / 10.0) << " ("
      << format_hours_minutes_seconds(prediction.cpu_seconds) << " on one core)\n";
  out << "predicted_disk_bytes: " << static_cast<std::uint64_t>(prediction.disk_bytes) << " ("
      << format_bytes(prediction.disk_bytes) << " at most; deflate makes the files smaller)\n";
  out << "largest_case: " << prediction.largest_case << " (" << format_real(prediction.largest_dofs)
      << " DOFs, " << format_real(prediction.largest_steps) << " steps, "
      << format_bytes(prediction.largest_memory_bytes) << ")\n";
  const std::int64_t tasks = (cases + study.slurm.cases_per_task - 1) / study.slurm.cases_per_task;
  if (tasks > kDefaultMaxArraySize) {
    out << "note: slurm.sbatch is an array of " << tasks << " tasks (ids 0-" << tasks - 1
        << "); Slurm's default MaxArraySize = " << kDefaultMaxArraySize << " allows ids up to "
        << kDefaultMaxArraySize - 1
        << ": set [slurm] cases_per_task = " << (cases + kDefaultMaxArraySize - 1) / kDefaultMaxArraySize
        << " or more, unless the cluster allows larger arrays\n";
  }
  if (options.dry_run) return prediction;

  write_file_durably((partial / kManifestName).string(), manifest.dump(1) + "\n", "the study manifest");
  write_file_durably((partial / "study.ini").string(), study_text.text, "the study file's copy");
  write_file_durably((partial / kBaseCopy).string(), base.text, "the base input's copy");
  write_file_durably((partial / "slurm.sbatch").string(),
                     slurm_script(study, directory, prediction, options.dati_path), "the job-array script");
  std::error_code error;
  fs::rename(partial, directory, error);
  if (error)
    throw IoError(directory.string() + ": cannot rename " + partial.string() + " to it: " + error.message());
  cleanup.path = nullptr;
  out << "directory: " << directory.string() << "\n";
  out << "next: dati study run " << options.directory.string() << " [--jobs N], or sbatch "
      << options.directory.string() << "/slurm.sbatch\n";
  return prediction;
}

}  // namespace dati::io::study
