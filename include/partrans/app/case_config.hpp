#pragma once
// A case as read from its TOML file: typed values, checked for type, range and unknown keys,
// not yet turned into fields and particles (run_case.hpp does that). Every choice is an enum
// parsed once from its table (choice.hpp): the core's tables for the kernels, schemes and
// methods, and the tables below for the choices only a case file makes. Vectors hold one
// entry per dimension. docs/case-file.md documents every key.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "partrans/core/choice.hpp"
#include "partrans/core/diffusion/diffusion.hpp"
#include "partrans/core/grid/interpolation.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/inflow.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/sources/release.hpp"

namespace partrans::app {

/// field.type
enum class FieldSource { analytic, file };
inline constexpr std::array<Choice<FieldSource>, 3> field_source_choices = {{
    {"analytic", FieldSource::analytic, "a flow with a formula (field.flow)"},
    {"file", FieldSource::file, "velocity files of any format partrans reads (field.file or field.files)"},
    {"vtk", FieldSource::file, "the same as file (its older name)"},
}};

/// field.flow: the analytic flows (analytic_flows.hpp).
enum class AnalyticFlow { rotation, uniform, expansion, swirl, deformation, abc };
inline constexpr std::array<Choice<AnalyticFlow>, 6> flow_choices = {{
    {"rotation", AnalyticFlow::rotation, "solid-body rotation about center at omega"},
    {"uniform", AnalyticFlow::uniform, "a constant velocity"},
    {"expansion", AnalyticFlow::expansion, "u = alpha (x - center): uniformly divergent"},
    {"swirl", AnalyticFlow::swirl, "LeVeque's time-reversing swirl on [0, 1]^2 (2D)"},
    {"deformation", AnalyticFlow::deformation, "Enright's time-reversing deformation on [0, 1]^3 (3D)"},
    {"abc", AnalyticFlow::abc, "the Arnold-Beltrami-Childress flow on [0, 2 pi]^3 (3D, periodic)"},
}};
/// The dimension a flow exists in, or 0 when it exists in 2D and 3D.
constexpr int flow_dimension(AnalyticFlow flow) {
  switch (flow) {
    case AnalyticFlow::swirl: return 2;
    case AnalyticFlow::deformation:
    case AnalyticFlow::abc: return 3;
    case AnalyticFlow::rotation:
    case AnalyticFlow::uniform:
    case AnalyticFlow::expansion: return 0;
  }
  return 0;
}
/// The flows that reverse at t = period / 2 and return their tracer at t = period.
constexpr bool is_time_reversing(AnalyticFlow flow) {
  return flow == AnalyticFlow::swirl || flow == AnalyticFlow::deformation;
}

/// field.precision: how a gridded field's values are stored.
enum class Precision { float64, float32 };
inline constexpr std::array<Choice<Precision>, 2> precision_choices = {{
    {"float64", Precision::float64, "double precision"},
    {"float32", Precision::float32, "single precision storage, half the memory; interpolation in double"},
}};

/// field.invalid: what to do with nodes that hold no data.
enum class InvalidNodes { error, remove, fill };
inline constexpr std::array<Choice<InvalidNodes>, 3> invalid_choices = {{
    {"error", InvalidNodes::error, "refuse the field, naming the file"},
    {"remove", InvalidNodes::remove, "particles that reach a hole are removed and booked as no data"},
    {"fill", InvalidNodes::fill, "holes filled from their neighbours"},
}};

/// A face of the domain: an axis and its lower or upper end.
struct Face {
  int axis = 0;
  bool upper = false;
  friend constexpr bool operator==(const Face&, const Face&) = default;
};
/// In 2D the first four.
inline constexpr std::array<Choice<Face>, 6> face_choices = {{
    {"xmin", {0, false}, "x = lower"},
    {"xmax", {0, true}, "x = upper"},
    {"ymin", {1, false}, "y = lower"},
    {"ymax", {1, true}, "y = upper"},
    {"zmin", {2, false}, "z = lower (3D)"},
    {"zmax", {2, true}, "z = upper (3D)"},
}};
inline constexpr std::array<Choice<int>, 3> axis_choices = {{
    {"x", 0, "first axis"},
    {"y", 1, "second axis"},
    {"z", 2, "third axis (3D)"},
}};

/// [seed.concentration]: which of its keys gives the concentration.
enum class ConcentrationKind { value, profile, expression, file };

struct FieldConfig {
  FieldSource type = FieldSource::analytic;
  // analytic
  AnalyticFlow flow = AnalyticFlow::rotation;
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
  std::string array;  ///< the velocity array; empty: chosen by the reader (io::velocity_array)
  bool davis_zero_is_invalid = true;  ///< DaVis text exports: exact (0, 0) vectors are invalid
  InvalidNodes invalid = InvalidNodes::error;  ///< holes of the files, and the `missing` vectors
  // both
  Interpolation interpolation = Interpolation::linear;  ///< gridded fields
  Precision precision = Precision::float64;
  std::array<bool, 3> periodic{};        ///< by axis (the first `dimension` used)
  // divergence errors added on purpose, a synthetic PIV measurement and the projection
  // (applied in this order: gradient, sampling, window, noise, stride, missing, projection)
  double gradient_amplitude = 0;  ///< a of u + a g(t) grad(phi)
  int gradient_mode = 1;          ///< m of phi
  std::size_t window = 1;         ///< centred top-hat (interrogation window) of this many spacings
  double noise = 0;               ///< relative Gaussian noise on a gridded field
  std::uint64_t noise_seed = 1;   ///< of the noise and of the missing vectors
  std::size_t noise_window = 1;   ///< moving-average window in nodes
  std::size_t stride = 1;         ///< keep every stride-th node along each axis
  double missing = 0;             ///< fraction of vectors lost per snapshot (holes: `invalid`)
  bool project = false;           ///< Helmholtz-Hodge projection of a gridded field
};

struct DiffusionConfig {
  DiffusionMethod method = DiffusionMethod::none;
  double diffusivity = 0;       ///< D (length^2 per time)
  std::uint64_t seed = 1;       ///< random walk
  double epsilon = 1.5;         ///< PSE kernel width over the particle spacing (volume: over V_p^(1/D))
  PseWidth width = PseWidth::uniform;  ///< PSE: one width, or each particle's from its volume
};

struct RemeshConfig {
  std::size_t every = 0;  ///< steps between remeshings (0: never)
  double spacing = 0;     ///< lattice spacing (default: the seed spacing)
};

struct ConcentrationConfig {
  ConcentrationKind kind = ConcentrationKind::value;
  double value = 0;
  ProfileShape profile = ProfileShape::gaussian;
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
  Face face;
  PatchShape shape = PatchShape::face;
  std::vector<double> center, size;
  double radius = 0;
  double concentration = 0;
  double spacing = 0;  ///< default: the seed spacing
};

/// A [[source]] entry: a release inside the domain (release.hpp).
struct ReleaseConfig {
  ReleaseShape shape = ReleaseShape::point;
  std::vector<double> center, size;
  double radius = 0;  ///< sphere
  double width = 0;   ///< point: its spread; 0: the reconstruction's smoothing length
  bool holds_concentration = false;
  double concentration = 0;
  /// The schedule: start/stop become {start, stop}, {rate, 0}; a start alone {start}, {rate}.
  std::vector<double> times, rates;
};

struct TimeConfig {
  TimeScheme scheme = TimeScheme::rk4;
  double start = 0, end = 0, dt = 0;
  std::size_t sort_every = 0;  ///< steps between sorts of the particles by cell (0: never)
};

struct ReconstructionConfig {
  Method method = Method::mls2;
  double relax_factor = 1;
  KernelType kernel = KernelType::gaussian;  ///< the case file's default is m4 for plain, rsf, relax
  double epsilon = 1.5;          ///< smoothing length over the particle spacing
  double rsf_floor = 0.05;
  double mls_conditioning = 1e-3;  ///< mls: least relative conditioning before a lower order
  VolumeSource volumes = VolumeSource::particle;  ///< rsf denominator volumes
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
  std::vector<ReleaseConfig> sources;
  std::vector<Face> ambient_faces;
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
