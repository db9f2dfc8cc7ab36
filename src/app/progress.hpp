#pragma once
// Progress of a run on stderr: a bar with the time left when stderr is a terminal, a log
// line every tenth of the run otherwise (CI logs, redirected output).
#include <chrono>
#include <cstdio>
#include <string>

#include <fmt/format.h>
#include <unistd.h>

namespace partrans::app {

class Progress {
public:
  Progress(std::size_t total, bool enabled)
      : total_(total), enabled_(enabled), tty_(enabled && isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()) {}

  void update(std::size_t done, double time, std::size_t particles) {
    if (!enabled_ || total_ == 0) return;
    const double elapsed = seconds();
    const double left = done ? elapsed * double(total_ - done) / double(done) : 0.0;
    if (tty_) {
      const int width = 30;
      const int filled = static_cast<int>(width * double(done) / double(total_));
      fmt::print(stderr, "\r[{}{}] {:3.0f}%  step {}/{}  t = {:.4g}  {} particles  {} left   ",
                 std::string(filled, '#'), std::string(width - filled, '.'), 100.0 * double(done) / double(total_),
                 done, total_, time, particles, format_time(left));
      if (done == total_) fmt::print(stderr, "\n");
      std::fflush(stderr);
      return;
    }
    const std::size_t tenth = (10 * done) / total_;
    if (tenth > last_tenth_ || done == total_) {
      last_tenth_ = tenth;
      fmt::print(stderr, "partrans: step {}/{} ({:.0f}%), t = {:.6g}, {} particles, {:.1f} s elapsed, {} left\n", done,
                 total_, 100.0 * double(done) / double(total_), time, particles, elapsed, format_time(left));
    }
  }

  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  static std::string format_time(double s) {
    if (s < 60) return fmt::format("{:.0f} s", s);
    if (s < 3600) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
    return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s, 3600) / 60);
  }

  std::size_t total_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_;
  std::size_t last_tenth_ = 0;
};

}  // namespace partrans::app
