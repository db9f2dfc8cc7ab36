#pragma once
// The particles of a case at the start ([seed] and its concentration), the patches that
// emit more ([[inflow]] and [ambient]), and the releases inside the domain ([[source]]).
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "case_geometry.hpp"
#include "expression.hpp"
#include "partrans/app/case_config.hpp"
#include "partrans/core/grid/interpolation.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/sources/inflow.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/sources/release.hpp"
#include "partrans/core/sources/seeding.hpp"
#include "partrans/io/vtk_reader.hpp"

namespace partrans::app {

/// Linear interpolation of a gridded scalar, for an initial concentration from a file.
template <int D>
ScalarFunction<D> gridded_scalar(io::GridData<D> data, std::string origin) {
  auto shared = std::make_shared<io::GridData<D>>(std::move(data));
  for (std::size_t k = 0; k < shared->values.size(); ++k)
    if (!std::isfinite(shared->values[k]))
      throw InputError(fmt::format("{}: non-finite concentration at node {}; expected finite values", origin, k));
  return [shared, origin](const Vec<D>& x) {
    if (!shared->grid.bounds().contains(x))
      throw InputError(fmt::format("{}: the concentration grid does not cover the seed point ({}); "
                                   "expected the seed region inside {}",
                                   origin, fmt::join(x, ", "), box_text(shared->grid.bounds())));
    std::array<Stencil<2>, D> st;
    for (int a = 0; a < D; ++a) st[a] = linear_stencil(shared->grid.axis(a), x[a]);
    double v;
    interpolate<D, 2, 1>(shared->grid, shared->values.data(), st, &v, nullptr);
    return v;
  };
}

template <int D>
ScalarFunction<D> make_concentration(const CaseConfig& c) {
  const ConcentrationConfig& k = c.seed.concentration;
  if (k.kind == ConcentrationKind::value) return [v = k.value](const Vec<D>&) { return v; };
  if (k.kind == ConcentrationKind::profile) {
    Profile<D> p;
    p.shape = k.profile;
    p.center = make_vec<D>(k.center);
    p.size = k.size;
    p.amplitude = k.amplitude;
    return p;
  }
  if (k.kind == ConcentrationKind::expression) {
    auto e = std::make_shared<Expression>(k.expression, c.file + ": seed.concentration.expression");
    return [e](const Vec<D>& x) { return (*e)(x); };
  }
  if (io::vtk_grid_dimension(k.file) != D)
    throw InputError(fmt::format("{}: the grid is not {}D as case.dimension says", k.file, D));
  return gridded_scalar<D>(io::read_vtk_grid<D>(k.file, k.array, 1), k.file + " (array '" + k.array + "')");
}

/// The particles of [seed] over its region (the field's domain by default); none without it.
template <int D>
ParticleStore<D> seed_particles(const CaseConfig& c, const Box<D>& domain) {
  ParticleStore<D> particles;
  if (!c.seed.enabled) return particles;
  const Box<D> region = c.seed.lower.empty() ? domain : make_box<D>(c.seed.lower, c.seed.upper);
  require_inside(region, domain, c.file + ": [seed] region");
  require_lattice_size(region, c.seed.spacing, c.file + ": seed.spacing", "particles over the region");
  try {
    seed_lattice<D>(particles, region, c.seed.spacing, make_concentration<D>(c), c.seed.skip_zero);
  } catch (const InputError& e) {  // a concentration that is not finite somewhere
    throw InputError(fmt::format("{}: [seed.concentration]: {}", c.file, e.what()));
  }
  return particles;
}

template <int D>
InflowPatch<D> make_patch(Face face, double spacing, double concentration) {
  InflowPatch<D> p;
  p.axis = face.axis;
  p.upper_side = face.upper;
  p.spacing = spacing;
  p.concentration = concentration;
  return p;
}

/// The [[inflow]] patches, then the [ambient] faces. `spacing`: the particle spacing, set from
/// the first patch's when there is no [seed].
template <int D>
std::vector<InflowPatch<D>> make_patches(const CaseConfig& c, const std::array<bool, D>& periodic, double& spacing) {
  std::vector<InflowPatch<D>> patches;
  for (std::size_t k = 0; k < c.inflow.size(); ++k) {
    const InflowConfig& in = c.inflow[k];
    auto p = make_patch<D>(in.face, in.spacing, in.concentration);
    if (periodic[p.axis])
      throw ConfigError(fmt::format("{}: inflow[{}].face: {} is on the periodic axis {}", c.file, k,
                                    choice_name(face_choices, in.face), axis_name(p.axis)));
    p.shape = in.shape;
    p.center = make_vec<D>(in.center);
    p.size = make_vec<D>(in.size);
    p.radius = in.radius;
    patches.push_back(p);
    if (spacing <= 0) spacing = in.spacing;
  }
  for (const auto& face : c.ambient_faces) {
    auto p = make_patch<D>(face, c.ambient_spacing, c.ambient_concentration);
    const std::string_view name = choice_name(face_choices, face);
    p.label = fmt::format("ambient.faces: {}", name);
    if (periodic[p.axis])
      throw ConfigError(fmt::format("{}: ambient.faces: {} is on the periodic axis {}", c.file, name, axis_name(p.axis)));
    patches.push_back(p);
    if (spacing <= 0) spacing = c.ambient_spacing;
  }
  return patches;
}

/// The [[source]] releases. A point's width defaults to the reconstruction's smoothing length
/// (`spacing` the particle spacing). Each centre must lie in the field's domain.
template <int D>
std::vector<Release<D>> make_releases(const CaseConfig& c, const Box<D>& domain, double spacing) {
  std::vector<Release<D>> releases;
  for (std::size_t k = 0; k < c.sources.size(); ++k) {
    const ReleaseConfig& rc = c.sources[k];
    Release<D> r;
    r.label = fmt::format("source[{}]", k);
    r.shape = rc.shape;
    r.center = make_vec<D>(rc.center);
    r.size = make_vec<D>(rc.size);
    r.radius = rc.shape == ReleaseShape::point
                   ? (rc.width > 0 ? rc.width : c.reconstruction.epsilon * spacing)
                   : rc.radius;
    r.schedule = ReleaseSchedule{rc.times, rc.rates};
    r.holds_concentration = rc.holds_concentration;
    r.concentration = rc.concentration;
    if (!domain.contains(r.center))
      throw ConfigError(fmt::format("{}: {}.center: ({}) is outside the field's domain, from ({}) to ({})", c.file, r.label,
                                    fmt::join(rc.center, ", "), fmt::join(domain.lower, ", "),
                                    fmt::join(domain.upper, ", ")));
    try {
      r.check();
    } catch (const ConfigError& e) {
      throw ConfigError(c.file + ": " + e.what());
    }
    releases.push_back(r);
  }
  return releases;
}

}  // namespace partrans::app
