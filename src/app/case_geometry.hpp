#pragma once
// Boxes, points and checks of a case's geometry, from the case file's vectors (one entry per
// axis) to the core's types, for the builders of a run (case_field.hpp, case_particles.hpp,
// run_plan.hpp).
#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "partrans/app/case_config.hpp"
#include "partrans/core/error.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/vec.hpp"

namespace partrans::app {

template <int D>
Box<D> make_box(const std::vector<double>& lower, const std::vector<double>& upper) {
  Box<D> b;
  for (int a = 0; a < D; ++a) b.lower[a] = lower[a], b.upper[a] = upper[a];
  return b;
}

template <int D>
Vec<D> make_vec(const std::vector<double>& v) {
  Vec<D> x{};
  for (int a = 0; a < D && a < int(v.size()); ++a) x[a] = v[a];
  return x;
}

template <int D>
std::string box_text(const Box<D>& b) {
  std::string s;
  for (int a = 0; a < D; ++a) s += fmt::format("{}[{}, {}]", a ? " x " : "", b.lower[a], b.upper[a]);
  return s;
}

template <int D>
std::array<bool, D> periodic_axes(const FieldConfig& f) {
  std::array<bool, D> p{};
  for (int a = 0; a < D; ++a) p[a] = f.periodic[a];
  return p;
}

template <int D>
void require_inside(const Box<D>& inner, const Box<D>& outer, const std::string& what) {
  for (int a = 0; a < D; ++a) {
    const double tol = 1e-12 * outer.extent(a);
    if (inner.lower[a] < outer.lower[a] - tol || inner.upper[a] > outer.upper[a] + tol)
      throw InputError(fmt::format("{} {} extends outside the field's domain {} along {}", what, box_text(inner),
                                   box_text(outer), axis_name(a)));
  }
}

/// A lattice of `spacing` over `box` of at most 2^32 points (beyond, its arrays would not fit
/// in memory, and a size_t count of them could wrap).
template <int D>
void require_lattice_size(const Box<D>& box, double spacing, const std::string& what, const char* points) {
  double count = 1;
  for (int a = 0; a < D; ++a) count *= std::max(1.0, box.extent(a) / spacing);
  if (count > 4294967296.0)
    throw ConfigError(fmt::format("{}: {} gives about {:.3g} {}; at most 2^32 (4.29e9)", what, spacing, count, points));
}

}  // namespace partrans::app
