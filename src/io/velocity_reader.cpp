// The entry points for velocity files (velocity_reader.hpp): lookups in the table of formats
// (format_registry.cpp).
#include "partrans/io/velocity_reader.hpp"

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/io/format_registry.hpp"

namespace partrans::io {

namespace {

void require_dimension_option(const std::string& path, int dimension) {
  PARTRANS_REQUIRE(dimension == 0 || dimension == 2 || dimension == 3, ConfigError,
                   fmt::format("{}: dimension must be 2 or 3, not {}", path, dimension));
}

}  // namespace

std::vector<std::string> velocity_formats() {
  std::vector<std::string> names;
  for (const auto& f : velocity_format_table()) names.push_back(f.name);
  return names;
}

std::string resolve_format(const std::string& path, const ReadOptions& options) {
  return format_of(path, options).name;
}

int velocity_file_dimension(const std::string& path, const ReadOptions& options) {
  require_dimension_option(path, options.dimension);
  if (options.dimension) return options.dimension;
  const VelocityFormat& f = format_of(path, options);
  if (f.dimension) return f.dimension;
  if (f.probe_dimension) return f.probe_dimension(path, options);
  return f.probe(path, options).dimension;
}

FieldMetadata probe_velocity_file(const std::string& path, const ReadOptions& options) {
  require_dimension_option(path, options.dimension);
  const VelocityFormat& f = format_of(path, options);
  FieldMetadata m = f.probe(path, options);
  m.path = path;
  m.format = f.name;
  return m;
}

template <int D>
std::vector<VectorFieldData<D>> read_velocity_file(const std::string& path, const ReadOptions& options) {
  return format_of(path, options).read<D>(path, options);
}

VelocitySnapshots read_velocity_file_any(const std::string& path, const ReadOptions& options) {
  require_dimension_option(path, options.dimension);
  return format_of(path, options).read_any(path, options);
}

template std::vector<VectorFieldData<2>> read_velocity_file<2>(const std::string&, const ReadOptions&);
template std::vector<VectorFieldData<3>> read_velocity_file<3>(const std::string&, const ReadOptions&);

}  // namespace partrans::io
