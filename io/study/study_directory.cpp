#include "io/study/study_directory.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/errors.hpp"

namespace dati::io::study {

namespace fs = std::filesystem;

namespace {

std::string read_whole(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot read " + what + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string case_directory(std::int64_t number) {
  char text[32];
  std::snprintf(text, sizeof text, "cases/%06lld", static_cast<long long>(number));
  return text;
}

Manifest read_manifest(const fs::path& directory) {
  const fs::path path = directory / kManifestName;
  std::error_code error;
  if (!fs::is_directory(directory, error))
    throw ConfigError("command line: " + directory.string() +
                      ": not a directory; expected a study directory (dati study plan -o DIR)");
  if (!fs::exists(path, error))
    throw ConfigError("command line: " + directory.string() + ": not a study directory (no " + kManifestName +
                      "); expected a directory written by dati study plan -o DIR");
  try {
    const nlohmann::json json = nlohmann::json::parse(read_whole(path, "the study manifest"));
    if (json.at("format") != kManifestFormat || json.at("format_version") != kManifestVersion)
      throw IoError(path.string() + ": not a dati study manifest of version " +
                    std::to_string(kManifestVersion));
    Manifest manifest;
    manifest.name = json.at("name");
    manifest.study_file = json.at("study");
    manifest.base = json.at("base");
    manifest.base_embedded = json.at("base_embedded");
    manifest.seed = json.at("seed");
    manifest.samples = json.at("samples");
    manifest.grid_points = json.at("grid_points");
    for (const auto& key : json.at("varied"))
      manifest.keys.push_back({key.at("key"), key.at("axis"), key.at("unit")});
    for (const auto& c : json.at("case_list")) {
      ManifestCase item{c.at("case"),
                        c.at("grid_point"),
                        c.at("sample"),
                        c.at("seed"),
                        c.at("values").get<std::vector<std::string>>(),
                        c.value("predicted_s", 0.0)};
      if (item.number != static_cast<std::int64_t>(manifest.cases.size()) ||
          item.values.size() != manifest.keys.size())
        throw IoError(path.string() + ": case " + std::to_string(item.number) +
                      " is out of order or incomplete");
      manifest.cases.push_back(std::move(item));
    }
    if (static_cast<std::int64_t>(manifest.cases.size()) != json.at("cases").get<std::int64_t>())
      throw IoError(path.string() + ": lists " + std::to_string(manifest.cases.size()) + " cases of " +
                    std::to_string(json.at("cases").get<std::int64_t>()));
    return manifest;
  } catch (const nlohmann::json::exception& e) {
    throw IoError(path.string() + ": damaged study manifest: " + e.what());
  }
}

const char* state_word(CaseState state) {
  switch (state) {
    case CaseState::Pending:
      return "pending";
    case CaseState::Running:
      return "running";
    case CaseState::Done:
      return "done";
    case CaseState::Failed:
      return "failed";
  }
  return "";
}

namespace {

/// Whether another process holds the lock of `case_dir` (a shared lock cannot be had).
bool locked_elsewhere(const fs::path& case_dir) {
  const int fd = ::open((case_dir / kCaseLock).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

/// The summary at `path` as JSON; null when there is none or it is not whole JSON.
nlohmann::json read_summary(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

}  // namespace

CaseState case_state(const fs::path& directory, std::int64_t number, nlohmann::json* summary) {
  const fs::path case_dir = directory / case_directory(number);
  return locked_elsewhere(case_dir) ? CaseState::Running : files_state(case_dir, summary);
}

CaseState files_state(const fs::path& case_dir, nlohmann::json* summary) {
  const nlohmann::json read = read_summary(case_dir / kCaseSummary);
  const bool completed = read.is_object() && read.value("status", "") == "completed";
  if (summary) *summary = read;
  if (completed) return CaseState::Done;
  std::error_code error;
  if (fs::exists(case_dir / kCaseFailed, error)) return CaseState::Failed;
  return CaseState::Pending;
}

CaseLock::CaseLock(const fs::path& case_dir) {
  const fs::path path = case_dir / kCaseLock;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(path.string() + ": cannot create the case's lock: " + std::strerror(errno));
  held_ = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
}

CaseLock::~CaseLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace dati::io::study
