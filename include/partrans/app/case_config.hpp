#pragma once
// A case as read from its TOML file: plain values, checked for type, range and unknown keys,
// not yet turned into fields and particles (run_case.hpp does that). Vectors hold one entry
// per dimension. docs/case-file.md documents every key.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace partrans::app {

struct FieldConfig {
  std::string type = "analytic";  ///< analytic | file ("vtk" is the same as "file")
  // analytic
  std::string flow;               ///< rotation | uniform | expansion | swirl | deformation | abc
  std::vector<double> lower, upper;  ///< domain (defaults per flow)
  double period = 0;              ///< T of swirl and deformation
  std::vector<double> center;     ///< rotation and expansion centre
  double omega = 0;               ///< rotation rate
  std::vector<double> velocity;   ///< uniform flow
  double alpha = 0;               ///< expansion rate
  std::array<double, 3> abc{1, 1, 1};
  std::vector<std::size_t> sample_shape;  ///< sample the analytic flow on this grid (empty: do not)
  std::size_t sample_snapshots = 0;       ///< snapshots over [start, end] (0: 1 if steady, else 65)
  // file
  std::vector<std::string> files;  ///< absolute paths
  std::vector<double> times;       ///< one per snapshot; empty: from the files, or steady
  std::string format = "auto";     ///< see io::velocity_formats()
  std::vector<std::size_t> resample_shape;  ///< for unstructured meshes
  double pixel_size = 0;           ///< length of a pixel, in case.length_unit (PIV in px)
  double frame_interval = 0;       ///< time between PIV frames, in case.time_unit
  std::string array = "U";
  std::string invalid = "error";  ///< nodes without data: error | remove | fill
  // both
  std::string interpolation = "linear";  ///< linear | cubic (gridded fields)
  std::string precision = "float64";     ///< float64 | float32: storage of a gridded field's values
  std::vector<std::string> periodic;     ///< axis names
  // divergence errors added on purpose, and the projection (applied in this order)
  double gradient_amplitude = 0;  ///< a of u + a g(t) grad(phi)
  int gradient_mode = 1;          ///< m of phi
  double noise = 0;               ///< relative Gaussian noise on a gridded field
  std::uint64_t noise_seed = 1;
  std::size_t noise_window = 1;   ///< moving-average window in nodes
  bool project = false;           ///< Helmholtz-Hodge projection of a gridded field
};

struct DiffusionConfig {
  std::string method = "none";  ///< none | random_walk | pse
  double diffusivity = 0;       ///< D (length^2 per time)
  std::uint64_t seed = 1;       ///< random walk
  double epsilon = 1.5;         ///< PSE kernel width over the particle spacing
};

struct RemeshConfig {
  std::size_t every = 0;  ///< steps between remeshings (0: never)
  double spacing = 0;     ///< lattice spacing (default: the seed spacing)
};

struct ConcentrationConfig {
  std::string kind;  ///< value | profile | expression | file
  double value = 0;
  std::string profile;  ///< gaussian | cosine_bell | sphere
  std::vector<double> center;
  double size = 0;      ///< sigma or radius
  double amplitude = 1;
  std::string expression;
  std::string file, array = "c";
};

struct SeedConfig {
  bool enabled = false;
  double spacing = 0;
  std::vector<double> lower, upper;  ///< region (default: the field's domain)
  bool skip_zero = false;
  ConcentrationConfig concentration;
};

struct InflowConfig {
  std::string face;   ///< xmin | xmax | ymin | ymax | zmin | zmax
  std::string shape = "face";  ///< face | rectangle | disc
  std::vector<double> center, size;
  double radius = 0;
  double concentration = 0;
  double spacing = 0;  ///< default: the seed spacing
};

struct TimeConfig {
  std::string scheme = "rk4";
  double start = 0, end = 0, dt = 0;
  std::size_t sort_every = 0;  ///< steps between sorts of the particles by cell (0: never)
};

struct ReconstructionConfig {
  std::string method = "plain";
  double relax_factor = 1;
  std::string kernel = "m4";
  double epsilon = 1.5;          ///< smoothing length over the particle spacing
  double rsf_floor = 0.05;
  std::string volumes = "particle";  ///< rsf denominator volumes: particle | kernel
  std::vector<std::size_t> shape;  ///< output grid nodes (default from the spacing)
  std::vector<double> lower, upper;
  std::vector<std::vector<double>> probes;
};

struct OutputConfig {
  std::string directory = "output";  ///< relative to the working directory
  std::size_t every = 0;             ///< steps between outputs (0: only the last)
  std::vector<double> times;
  bool particles = true;
  bool fields = true;
  /// Also write reference.vti: the steady pure-advection answer c_in(X_back(x)) on the
  /// reconstruction grid, by backward characteristics from the inflow and ambient patches.
  bool steady_reference = false;
};

/// Time-averaged reconstruction for steady releases, and the criterion that ends a run once
/// the averaged field no longer changes.
struct AverageConfig {
  bool enabled = false;
  double start = 0;              ///< average from this time on
  std::size_t every = 1;         ///< steps between samples
  std::size_t window = 20;       ///< samples per window of the steady criterion
  double steady_tolerance = 0;   ///< stop when two successive window means differ by less (0: never)
};

struct CaseConfig {
  std::string file;  ///< the case file, for messages
  std::string name;
  int dimension = 0;
  std::string length_unit;  ///< the case's units; files with units are converted to them
  std::string time_unit;
  FieldConfig field;
  SeedConfig seed;
  std::vector<InflowConfig> inflow;
  std::vector<std::string> ambient_faces;
  double ambient_concentration = 0;
  double ambient_spacing = 0;
  TimeConfig time;
  RemeshConfig remesh;
  DiffusionConfig diffusion;
  ReconstructionConfig reconstruction;
  OutputConfig output;
  AverageConfig average;
};

/// Reads and checks a case file. Throws ConfigError whose message starts with
/// "FILE:LINE:" (or "FILE:") and names the key, e.g. an unknown key with the valid ones.
/// `overrides`: `section.key=value` settings that replace (or add to) the file's, as given
/// with `partrans run --set`.
CaseConfig read_case_file(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace partrans::app
