#pragma once
// Helpers for the application tests: a fresh temporary folder and case files written there.
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace partrans::testing {

/// A new empty folder under the system's temporary folder, removed at the end of the test.
class TempDir {
public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("partrans-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

private:
  std::filesystem::path path_;
};

/// A small valid 2D case (swirl, 40 x 40 particles, 10 steps) to derive broken ones from.
inline std::string small_swirl_case() {
  return R"([case]
name = "small"
dimension = 2

[field]
type = "analytic"
flow = "swirl"
period = 1.5

[seed]
spacing = 0.025

[seed.concentration]
profile = "cosine_bell"
center = [0.5, 0.75]
radius = 0.15

[time]
dt = 0.01
end = 0.1

[reconstruction]
method = "rsf"
shape = [21, 21]

[output]
every = 5
)";
}

/// Replaces the first occurrence of `from` by `to` in `text`.
inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

}  // namespace partrans::testing
