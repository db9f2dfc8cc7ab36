#pragma once
// Small fixed-size vectors and boxes for points in D = 1, 2 or 3 dimensions.
#include <array>
#include <cmath>
#include <cstddef>

namespace partrans {

template <int D>
using Vec = std::array<double, D>;

// The free functions deduce the size as std::array does (std::size_t N).
template <std::size_t N>
constexpr std::array<double, N> operator+(const std::array<double, N>& a, const std::array<double, N>& b) {
  std::array<double, N> r{};
  for (std::size_t i = 0; i < N; ++i) r[i] = a[i] + b[i];
  return r;
}

template <std::size_t N>
constexpr std::array<double, N> operator-(const std::array<double, N>& a, const std::array<double, N>& b) {
  std::array<double, N> r{};
  for (std::size_t i = 0; i < N; ++i) r[i] = a[i] - b[i];
  return r;
}

template <std::size_t N>
constexpr std::array<double, N> operator*(double s, const std::array<double, N>& a) {
  std::array<double, N> r{};
  for (std::size_t i = 0; i < N; ++i) r[i] = s * a[i];
  return r;
}

template <std::size_t N>
constexpr double dot(const std::array<double, N>& a, const std::array<double, N>& b) {
  double s = 0;
  for (std::size_t i = 0; i < N; ++i) s += a[i] * b[i];
  return s;
}

template <std::size_t N>
double norm(const std::array<double, N>& a) {
  return std::sqrt(dot(a, a));
}

/// Axis-aligned box [lower, upper] (closed).
template <int D>
struct Box {
  Vec<D> lower{};
  Vec<D> upper{};

  constexpr bool contains(const Vec<D>& x) const {
    for (int i = 0; i < D; ++i)
      if (!(x[i] >= lower[i] && x[i] <= upper[i])) return false;  // NaN is outside
    return true;
  }
  constexpr double extent(int axis) const { return upper[axis] - lower[axis]; }
  constexpr double measure() const {
    double m = 1;
    for (int i = 0; i < D; ++i) m *= extent(i);
    return m;
  }
};

/// Name of an axis as users see it.
constexpr const char* axis_name(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

}  // namespace partrans
