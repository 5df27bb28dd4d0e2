#pragma once
// Helpers shared by the tests: temporary directories, files, and running the driver.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <vector>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace femdem::test {

inline const std::filesystem::path source_dir = FEMDEM_SOURCE_DIR;

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    static std::mt19937_64 rng(std::random_device{}());
    path_ = std::filesystem::temp_directory_path() / ("femdem-test-" + name + "-" + std::to_string(rng() % 1000000000));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    const auto p = path_ / name;
    std::ofstream(p) << content;
    return p;
  }

 private:
  std::filesystem::path path_;
};

/// A 2D scene of one grain of radius 1 cm (grain.csv, which the caller writes) falling onto a
/// [[wall]] at y = 0 under gravity, with the linear spring and a dashpot of ζ = 0.5; `time` is
/// the [time] table's body (and what follows it).
inline std::string grain_on_wall_scene(const std::string& time) {
  return R"([model]
dimension = 2
gravity = [0.0, -9.81]
thickness = 0.05

[[particles]]
file = "grain.csv"
density = 2000.0

[[wall]]
point = [0.0, 0.0]
normal = [0.0, 1.0]

[contact]
normal_stiffness = 2e9
shear_stiffness = 0.83e9
friction_angle = 26.0
damping_ratio = 0.5

[time]
)" + time;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CommandResult {
  int status = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command, capturing its output.
inline CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// Runs the femdem executable with the given arguments.
inline CommandResult run_femdem(const std::string& args) {
  return run_command(std::string("'") + FEMDEM_EXECUTABLE + "' " + args);
}

/// A CSV file with a header row, as columns by name (history.csv).
inline std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  if (!std::getline(in, line)) return columns;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (std::size_t c = 0; c < names.size() && std::getline(row, cell, ','); ++c)
      columns[names[c]].push_back(std::stod(cell));
  }
  return columns;
}

/// The number after `"key": ` in a JSON text (the first such key; summary.json's are unique but
/// for nesting, e.g. "balance_error" lives only in "energy"). NaN when absent.
inline double json_number(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": ";
  const auto at = json.find(tag);
  return at == std::string::npos ? std::nan("") : std::stod(json.substr(at + tag.size()));
}

/// Copies a file, replacing each `from` with its `to` (a variant of an example's scene).
inline void copy_with_replacements(const std::filesystem::path& from, const std::filesystem::path& to,
                                   const std::vector<std::pair<std::string, std::string>>& replacements) {
  std::string text = read_text(from);
  for (const auto& [a, b] : replacements) {
    const auto at = text.find(a);
    REQUIRE(at != std::string::npos);  // the example changed: update the test's replacement
    text.replace(at, a.size(), b);
  }
  std::ofstream(to) << text;
}

}  // namespace femdem::test
