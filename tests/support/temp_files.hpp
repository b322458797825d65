// Files for the end-to-end tests: a fresh temporary folder per test, and a whole file as a string
// (telemetry compared byte for byte).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rvs::testing {

/// An empty folder <tmp>/<prefix><name>, removed first if a previous run left it.
inline std::string fresh_temp_dir(const std::string& prefix, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (prefix + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rvs::testing
