#pragma once
// Time averaging of reconstructed fields for steady releases, and a steady-state criterion:
// samples are grouped in windows of `window` samples, and the release is steady when the
// means of the last two complete windows differ by less than a tolerance in relative L2
// norm. (A running mean alone would always settle, like 1/n, steady or not.)
#include <cmath>
#include <limits>
#include <vector>

#include "partrans/core/error.hpp"

namespace partrans {

class TimeAverage {
public:
  TimeAverage(std::size_t size, std::size_t window)
      : total_(size, 0.0), current_(size, 0.0), previous_(size, 0.0), window_(window) {
    PARTRANS_REQUIRE(window >= 2, ConfigError, "TimeAverage: a window needs at least 2 samples");
  }

  void add(const std::vector<double>& sample) {
    PARTRANS_REQUIRE(sample.size() == total_.size(), InputError, "TimeAverage: sample of the wrong size");
    for (std::size_t i = 0; i < sample.size(); ++i) total_[i] += sample[i], current_[i] += sample[i];
    ++samples_;
    if (++in_window_ < window_) return;
    // A window is complete: compare it with the one before.
    if (windows_ > 0) {
      double d2 = 0, m2 = 0;
      for (std::size_t i = 0; i < current_.size(); ++i) {
        const double a = current_[i] / double(window_), b = previous_[i] / double(window_);
        d2 += (a - b) * (a - b);
        m2 += a * a;
      }
      change_ = m2 > 0 ? std::sqrt(d2 / m2) : 0.0;
    }
    previous_.swap(current_);
    std::fill(current_.begin(), current_.end(), 0.0);
    in_window_ = 0;
    ++windows_;
  }

  std::size_t samples() const { return samples_; }
  /// Mean of every sample so far.
  std::vector<double> mean() const {
    std::vector<double> m(total_.size(), 0.0);
    if (samples_)
      for (std::size_t i = 0; i < m.size(); ++i) m[i] = total_[i] / double(samples_);
    return m;
  }
  /// Relative L2 difference of the means of the last two complete windows; NaN before two.
  double window_change() const { return change_; }

private:
  std::vector<double> total_, current_, previous_;
  std::size_t window_, samples_ = 0, in_window_ = 0, windows_ = 0;
  double change_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace partrans
