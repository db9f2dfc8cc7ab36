#pragma once
// `partrans inspect FILE... [--json] [--write-divergence OUT]`: what a velocity file holds
// and how divergent it is. docs/inspect.md documents the report and the JSON keys.
#include <string>
#include <vector>

#include "partrans/io/velocity_reader.hpp"

namespace partrans::app {

struct InspectOptions {
  std::vector<std::string> files;
  io::ReadOptions read;
  bool json = false;
  std::string write_divergence;  ///< a .vti/.vtr file for the first file's first snapshot
};

/// Prints the report to stdout; returns it as text too (for tests).
std::string run_inspect(const InspectOptions& options);

}  // namespace partrans::app
