// The accuracy benchmark behind `partrans verify` (see verify.hpp and docs/accuracy.md).
//
// For each case, divergence error and resolution, one transport with relaxed weights serves
// every reconstruction (plain, rsf, mls1, mls2 and their relaxed forms, with their kernels
// and smoothing lengths): they share trajectories and volumes and differ only in the weights
// and the sums used, so the unrelaxed ones are reconstructed from a copy whose weights are
// the frozen c_p v_p.
#include "partrans/app/verify.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <omp.h>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/diagnostics.hpp"
#include "partrans/core/verify/error_norms.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/verify/perturbations.hpp"
#include "partrans/core/sources/profiles.hpp"
#if PARTRANS_HAVE_PROJECTION  // partrans_projection is built with FFTW (PARTRANS_WITH_FFTW)
#include "partrans/core/correct/projection.hpp"
#endif
#include "partrans/core/verify/reference.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/io/atomic_file.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "verify_point_source.hpp"
#include "verify_table.hpp"

// Where the plotting script and Python are (src/app/CMakeLists.txt): the scripts folder
// relative to the executable's folder once installed, the source tree's scripts folder for a
// program of the build tree, and the interpreter found at configure time.
#ifndef PARTRANS_SCRIPTS_FROM_BIN
#define PARTRANS_SCRIPTS_FROM_BIN "../share/partrans/scripts"
#endif
#ifndef PARTRANS_BUILD_SCRIPTS_DIR
#define PARTRANS_BUILD_SCRIPTS_DIR ""
#endif
#ifndef PARTRANS_PYTHON
#define PARTRANS_PYTHON "/usr/bin/python3"
#endif

extern char** environ;

namespace partrans::app {
namespace {

using namespace verify_detail;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Steps between remeshings in the remesh methods.
constexpr std::size_t kRemeshEvery = 5;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// One verification case: an exact divergence-free flow, an initial profile, the time
/// factor that perturbations follow, and the grids.
template <int D>
struct CaseSpec {
  std::string name;
  std::function<std::unique_ptr<VelocityField<D>>()> exact;
  Profile<D> c0;
  double period = 1;                       ///< T; outputs at T/2 and T
  double peak_speed = 1;                   ///< scales the gradient perturbation's amplitude
  std::function<double(double)> time_factor;
  std::vector<std::size_t> resolutions;    ///< particles per axis over the domain
  std::size_t output_nodes = 0;            ///< per axis, fixed for all resolutions
  std::size_t sample_nodes = 0;            ///< per axis, the coarse grid of `sampled`
  std::size_t snapshots = 1;               ///< of a sampled time-dependent flow
  double cfl = 0.5;                        ///< dt = cfl h / peak_speed
  int gradient_mode = 4;                   ///< of the gradient perturbation's potential
};

/// The reconstructions of each transport with relaxed weights: those without relax use the
/// frozen weights. The interpolating M4' at eps = h (exact on a lattice, not off it), and the
/// consistent orders at the widths measured best for them on the swirl (docs/accuracy.md).
/// --quick leaves out mls1 and the relaxed mls2, to keep the test suite's runs short.
std::vector<Recipe> recipes(bool quick) {
  std::vector<Recipe> r = {
      {Method::plain, KernelType::m4, 1.5},    {Method::rsf, KernelType::m4, 1.5},
      {Method::relax, KernelType::m4, 1.5},    {Method::rsf_relax, KernelType::m4, 1.5},
      {Method::rsf, KernelType::m4prime, 1.0}, {Method::mls2, KernelType::m4, 2.25},
      {Method::mls2, KernelType::gaussian, 1.5},
  };
  if (!quick)
    r.insert(r.end(), {{Method::mls1, KernelType::m4, 2.25},
                       {Method::mls2_relax, KernelType::m4, 2.25},
                       {Method::mls2_relax, KernelType::gaussian, 1.5}});
  return r;
}

/// The field particles move in, for one divergence error. `keep` owns what it refers to.
template <int D>
std::unique_ptr<VelocityField<D>> perturbed_field(const CaseSpec<D>& spec, const VelocityField<D>& exact,
                                                  const Perturbation& p) {
  if (p.name == "none") return nullptr;
  if (p.name == "gradient")
    return std::make_unique<GradientPerturbation<D>>(exact, p.amplitude * spec.peak_speed, spec.gradient_mode,
                                                     spec.time_factor);
  std::array<std::size_t, D> shape;
  shape.fill(spec.sample_nodes);
  const Grid<D> grid = Grid<D>::uniform(exact.domain(), shape);
  std::vector<double> times;
  for (std::size_t k = 0; k < spec.snapshots; ++k)
    times.push_back(spec.snapshots == 1 ? 0.0 : spec.period * double(k) / double(spec.snapshots - 1));
  auto snaps = sample_on_grid<D>(exact, grid, times);
  if (p.name == "sampled+noise") add_noise<D>(grid, snaps, p.amplitude, 20261213, 3);
  return std::make_unique<GridVelocityField<D>>(grid, std::move(snaps), Interpolation::linear, exact.periodic(),
                                                "sampled " + exact.describe());
}

template <int D>
class CaseRunner {
public:
  CaseRunner(CaseSpec<D> spec, const VerifyOptions& options, const fs::path& out, std::string& csv,
             std::vector<Row>& rows)
      : spec_(std::move(spec)), options_(options), out_(out), csv_(csv), rows_(rows), exact_(spec_.exact()) {
    std::array<std::size_t, D> shape;
    shape.fill(spec_.output_nodes);
    grid_ = Grid<D>::uniform(exact_->domain(), shape);
    // The exact references at T/2 and T, traced back once for all runs.
    const ScalarFunction<D> c0 = spec_.c0;
    for (double t : output_times())
      reference_[t] = trace_back_reference<D>(*exact_, c0, GridTargets<D>{grid_}, 0.0, t, spec_.period / 2000);
  }

  void run(const std::vector<Perturbation>& perturbations) {
    for (const auto& p : perturbations) {
      const auto field = perturbed_field<D>(spec_, *exact_, p);
      const VelocityField<D>& moving = field ? *field : *exact_;
      const double h_out = grid_.axis(0).spacing();
      const double div_rel = divergence_stats<D>(moving, HaltonTargets<D>{grid_.bounds()}, 0.0, h_out).relative_rms;
      [[maybe_unused]] const auto* gridded = dynamic_cast<const GridVelocityField<D>*>(field.get());
      std::unique_ptr<GridVelocityField<D>> projected;
#if PARTRANS_HAVE_PROJECTION
      if (gridded) projected = std::make_unique<GridVelocityField<D>>(project<D>(*gridded));
#endif
      for (std::size_t n : spec_.resolutions) run_resolution(moving, projected.get(), p, div_rel, n);
    }
  }

private:
  std::vector<double> output_times() const { return {0.5 * spec_.period, spec_.period}; }

  /// Steps a transport in `field` to T/2 and T, calling `at_output(particles, t, seconds)`.
  template <class F>
  void transport(const VelocityField<D>& field, double h, double dt, TransportOptions topt,
                 F&& at_output) {
    ParticleStore<D> particles;
    seed_lattice<D>(particles, exact_->domain(), h, spec_.c0);
    Transport<D> tr(field, std::move(particles), topt);
    std::size_t done = 0;
    double seconds = 0;
    for (double t_out : output_times()) {
      const auto target = static_cast<std::size_t>(std::llround(t_out / dt));
      const auto t0 = Clock::now();
      for (; done < target; ++done) tr.step(double(done) * dt, dt);
      seconds += seconds_since(t0);
      at_output(tr.particles(), t_out, seconds);
    }
  }

  void run_resolution(const VelocityField<D>& field, const GridVelocityField<D>* projected, const Perturbation& p,
                      double div_rel, std::size_t n) {
    const double h = exact_->domain().extent(0) / double(n);
    // Steps: an even count so T/2 is a step boundary.
    auto steps = static_cast<std::size_t>(std::ceil(spec_.period * spec_.peak_speed / (spec_.cfl * h)));
    steps += steps % 2;
    const double dt = spec_.period / double(steps);

    // One transport with relaxed weights for every recipe.
    TransportOptions relaxed;
    relaxed.method = Method::relax;
    transport(field, h, dt, relaxed, [&](const ParticleStore<D>& ps, double t, double seconds) {
      ParticleStore<D> frozen = ps;  // unrelaxed weights: the c_p v_p they were created with
      for (std::size_t k = 0; k < frozen.size(); ++k) frozen.weight[k] = frozen.concentration[k] * frozen.nominal_volume[k];
      for (const Recipe& r : recipes(options_.quick))
        reconstruct_and_record(uses_relax(r.method) ? ps : frozen, r, p, div_rel, n, h, t, seconds);
    });
    // Remeshing every few steps, with frozen and with relaxed weights.
    for (const bool relax : {false, true}) {
      TransportOptions r;
      r.method = relax ? Method::relax : Method::plain;
      r.remesh_every = kRemeshEvery;
      r.remesh_spacing = h;
      transport(field, h, dt, r, [&](const ParticleStore<D>& ps, double t, double seconds) {
        reconstruct_and_record(ps, {Method::plain, KernelType::m4, 1.5}, p, div_rel, n, h, t, seconds,
                               relax ? "remesh+relax" : "remesh");
      });
    }
    // The projected field, for the gridded divergence errors.
    if (projected) {
      transport(*projected, h, dt, TransportOptions{}, [&](const ParticleStore<D>& ps, double t, double seconds) {
        reconstruct_and_record(ps, {Method::plain, KernelType::m4, 1.5}, p, div_rel, n, h, t, seconds, "projection");
      });
    }
  }

  /// `name`: the label of the row (default: the recipe's).
  void reconstruct_and_record(const ParticleStore<D>& particles, const Recipe& recipe, const Perturbation& p,
                              double div_rel, std::size_t n, double h, double t, double transport_seconds,
                              const std::string& name = "") {
    const auto t0 = Clock::now();
    ReconstructionOptions<D> ropt;
    ropt.method = recipe.method;
    ropt.kernel = recipe.kernel;
    ropt.epsilon = recipe.eps_over_h * h;
    const auto rec = reconstruct<D>(particles, GridTargets<D>{grid_}, ropt);
    record(p, div_rel, name.empty() ? recipe.label() : name, recipe, n, t, rec.concentration,
           transport_seconds + seconds_since(t0));
  }

  void record(const Perturbation& p, double div_rel, const std::string& method, const Recipe& recipe, std::size_t n,
              double t, const std::vector<double>& c, double seconds) {
    const auto norms = error_norms(c, reference_.at(t));
    Row r{spec_.name, p.name, p.amplitude, div_rel, method, std::string(choice_name(kernel_choices, recipe.kernel)),
          recipe.eps_over_h, n, t, norms.l1, norms.l2, norms.linf, norms.mass_error, norms.peak_ratio, seconds};
    rows_.push_back(r);
    csv_ += csv_line(r);
    if (!options_.quiet)
      fmt::print("verify: {:12} {:14} a={:<5g} {:24} n={:<4} t={:<5g} l2={:.3e} mass={:+.2e} peak={:.3f} ({:.1f} s)\n",
                 spec_.name, p.name, p.amplitude, method, n, t, norms.l2, norms.mass_error, norms.peak_ratio, seconds);
    // Maps for the plots: 2D, finest resolution, the strongest gradient error, at T/2.
    if constexpr (D == 2) {
      if (n == spec_.resolutions.back() && t == 0.5 * spec_.period && p.name == "gradient" &&
          p.amplitude == strongest_gradient_) {
        std::string tag = method;
        std::replace(tag.begin(), tag.end(), '+', '_');
        std::replace(tag.begin(), tag.end(), ':', '-');
        const std::string file = fmt::format("map_{}_{}.vti", spec_.name, tag);
        io::write_grid<2>((out_ / file).string(), grid_, {{"concentration", &c, 1}, {"exact", &reference_.at(t), 1}});
      }
    }
  }

public:
  double strongest_gradient_ = 0;

private:
  CaseSpec<D> spec_;
  const VerifyOptions& options_;
  fs::path out_;
  std::string& csv_;
  std::vector<Row>& rows_;
  std::unique_ptr<VelocityField<D>> exact_;
  Grid<D> grid_;
  std::map<double, std::vector<double>> reference_;
};

/// Least-squares slope of log(error) against log(1 / resolution): the measured order.
double measured_order(const std::vector<std::pair<double, double>>& n_err) {
  if (n_err.size() < 2) return NAN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [n, e] : n_err) {
    const double x = -std::log(n), y = std::log(e);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double m = double(n_err.size());
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

/// The rows of one case, divergence error and time.
struct Group {
  std::string title;
  std::vector<const Row*> rows;
};

std::vector<Group> groups_of(const std::vector<Row>& rows) {
  std::vector<Group> groups;
  std::vector<std::string> keys;
  for (const auto& r : rows) {
    const std::string key = fmt::format("{}|{}|{}|{}", r.case_name, r.perturbation, r.amplitude, r.time);
    auto it = std::find(keys.begin(), keys.end(), key);
    if (it == keys.end()) {
      keys.push_back(key);
      groups.push_back({fmt::format("{}, {}{}, t = {:g}", r.case_name, r.perturbation,
                                    r.amplitude ? fmt::format(" {:g}", r.amplitude) : "", r.time),
                        {}});
      it = keys.end() - 1;
    }
    groups[std::size_t(it - keys.begin())].rows.push_back(&r);
  }
  return groups;
}

/// The row of a group with the lowest L2 error at its finest resolution, and rsf's there.
struct Winner {
  const Row* best = nullptr;
  const Row* rsf = nullptr;
};

Winner winner_of(const Group& g) {
  std::size_t finest = 0;
  for (const Row* r : g.rows) finest = std::max(finest, r->resolution);
  Winner w;
  for (const Row* r : g.rows) {
    if (r->resolution != finest) continue;
    if (!w.best || r->l2 < w.best->l2) w.best = r;
    if (r->method == "rsf") w.rsf = r;
  }
  return w;
}

/// One line per group: the winner, its error, and how far below rsf's.
std::string winner_line(const Group& g) {
  const Winner w = winner_of(g);
  return fmt::format("{}: {} (kernel {}, eps {:g} h), L2 {:.3e} at n = {}{}", g.title, w.best->method, w.best->kernel,
                     w.best->eps_over_h, w.best->l2, w.best->resolution,
                     w.rsf ? fmt::format(", {:.1f}x below rsf", w.rsf->l2 / w.best->l2) : "");
}

/// summary.md: the winner of each group, then for each case, divergence error and time, the
/// relative L2 error of each method at every resolution, its measured order, and mass error
/// and peak ratio at the finest.
std::string summary_markdown(const std::vector<Row>& rows) {
  std::string md = "# partrans verify: summary\n\nRelative L2 error against the exact solution per resolution "
                   "(particles per axis), the order fitted over the resolutions, and the relative mass error and "
                   "peak ratio at the finest resolution. `div_rel` is h rms(div u) / rms(|u|) at 4096 Halton points "
                   "of the domain, h the output grid's spacing, at t = 0. A method is named alone with the M4 kernel "
                   "at eps = 1.5 h, else as method:kernel:eps/h.\n\n## Best at the finest resolution\n\n";
  const std::vector<Group> groups = groups_of(rows);
  for (const auto& g : groups) md += "- " + winner_line(g) + "\n";
  for (const auto& g : groups) {
    const auto& in = g.rows;
    std::vector<std::size_t> res;
    std::vector<std::string> methods;
    for (const Row* r : in) {
      if (std::find(res.begin(), res.end(), r->resolution) == res.end()) res.push_back(r->resolution);
      if (std::find(methods.begin(), methods.end(), r->method) == methods.end()) methods.push_back(r->method);
    }
    std::sort(res.begin(), res.end());
    md += fmt::format("\n## {} (div_rel = {:.2e})\n\n| method |", g.title, in.front()->div_rel_rms);
    for (std::size_t n : res) md += fmt::format(" L2, n={} |", n);
    md += " order | mass error | peak ratio |\n|---|";
    for (std::size_t k = 0; k < res.size() + 3; ++k) md += "---|";
    md += "\n";
    for (const auto& m : methods) {
      md += "| " + m + " |";
      std::vector<std::pair<double, double>> n_err;
      const Row* finest = nullptr;
      for (std::size_t n : res) {
        const Row* hit = nullptr;
        for (const Row* r : in)
          if (r->method == m && r->resolution == n) hit = r;
        md += hit ? fmt::format(" {:.3e} |", hit->l2) : " |";
        if (hit) n_err.emplace_back(double(n), hit->l2), finest = hit;
      }
      md += fmt::format(" {:.2f} | {:+.2e} | {:.3f} |\n", measured_order(n_err), finest ? finest->mass_error : NAN,
                        finest ? finest->peak_ratio : NAN);
    }
  }
  return md;
}

CaseSpec<2> rotation_case(bool quick) {
  CaseSpec<2> s;
  s.name = "rotation";
  const Box<2> box{{-1, -1}, {1, 1}};
  s.exact = [box] { return std::make_unique<SolidBodyRotation<2>>(box, Vec<2>{0, 0}, 2 * std::numbers::pi); };
  s.c0 = Profile<2>{ProfileShape::gaussian, {0.4, 0.0}, 0.12, 1.0};
  s.period = 1;  // one turn
  s.peak_speed = 2 * std::numbers::pi * 0.4;  // at the hill's centre
  s.time_factor = [](double) { return 1.0; };
  s.resolutions = quick ? std::vector<std::size_t>{40, 80, 160} : std::vector<std::size_t>{50, 100, 200};
  s.output_nodes = 101;
  s.sample_nodes = 33;
  return s;
}

CaseSpec<2> swirl_case(bool quick) {
  CaseSpec<2> s;
  s.name = "swirl";
  s.period = 1.5;
  s.exact = [T = s.period] { return std::make_unique<Swirl>(T); };
  s.c0 = Profile<2>{ProfileShape::cosine_bell, {0.5, 0.75}, 0.15, 1.0};
  s.peak_speed = 1;
  s.time_factor = [T = s.period](double t) { return std::cos(std::numbers::pi * t / T); };
  s.resolutions = quick ? std::vector<std::size_t>{32, 64, 128} : std::vector<std::size_t>{32, 64, 128, 256};
  s.output_nodes = 101;
  s.sample_nodes = 33;
  s.snapshots = 33;
  return s;
}

/// The swirl with a smooth Gaussian blob instead of the cosine bell, whose second derivative
/// jumps at its rim and limits every method's order there to about 2: what a consistent
/// reconstruction of order 2 gains on a stretched set shows only on a smooth field.
CaseSpec<2> swirl_smooth_case(bool quick) {
  CaseSpec<2> s = swirl_case(quick);
  s.name = "swirl_smooth";
  s.c0 = Profile<2>{ProfileShape::gaussian, {0.5, 0.75}, 0.07, 1.0};  // 2e-3 of its peak at the wall y = 1
  return s;
}

CaseSpec<3> deformation_case(bool) {
  CaseSpec<3> s;
  s.name = "deformation";
  s.period = 3;
  s.exact = [T = s.period] { return std::make_unique<Deformation3D>(T); };
  s.c0 = Profile<3>{ProfileShape::cosine_bell, {0.35, 0.35, 0.35}, 0.15, 1.0};
  s.peak_speed = 2;
  s.time_factor = [T = s.period](double t) { return std::cos(std::numbers::pi * t / T); };
  s.resolutions = {24, 32, 48};
  s.output_nodes = 41;
  s.sample_nodes = 17;
  s.snapshots = 33;
  s.cfl = 1.0;
  return s;
}

/// The folder of the running executable (/proc/self/exe); empty when it cannot be read.
fs::path executable_folder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

/// plot_accuracy.py: the installed one (share/partrans/scripts beside the executable's bin
/// folder), else the source tree's.
fs::path plot_script() {
  const fs::path bin = executable_folder();
  if (!bin.empty()) {
    const fs::path installed = (bin / PARTRANS_SCRIPTS_FROM_BIN / "plot_accuracy.py").lexically_normal();
    std::error_code ec;
    if (fs::is_regular_file(installed, ec)) return installed;
  }
  return fs::path(PARTRANS_BUILD_SCRIPTS_DIR) / "plot_accuracy.py";
}

/// The Python interpreter: $PARTRANS_PYTHON when set, else the one found at configure time.
std::string python_interpreter() {
  const char* env = std::getenv("PARTRANS_PYTHON");
  return env && *env ? std::string(env) : std::string(PARTRANS_PYTHON);
}

/// Runs args[0] (a path, or a name looked up on PATH) with the arguments args, no shell
/// between, with this process's environment, standard output and error; waits for it.
/// Returns its exit status, or -1 when it could not be started or did not exit normally.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

std::size_t run_verify(const VerifyOptions& options) {
  if (options.threads > 0) omp_set_num_threads(options.threads);
  const fs::path out(options.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the output folder: {}", options.out, ec.message()));

  const std::vector<Perturbation> full = {
      {"none", 0}, {"gradient", 0.05}, {"gradient", 0.2}, {"sampled", 0}, {"sampled+noise", 0.05}};
  const std::vector<Perturbation> quick = {{"none", 0}, {"gradient", 0.05}, {"sampled", 0}};
  const auto& perturbations = options.quick ? quick : full;

  std::string csv = csv_header();
  std::vector<Row> rows;
  const auto t0 = Clock::now();
  {
    // Sampling a linear field is exact for the bilinear interpolant: the rotation has no
    // `sampled` error, only the noise.
    CaseRunner<2> r(rotation_case(options.quick), options, out, csv, rows);
    r.strongest_gradient_ = options.quick ? 0.05 : 0.2;
    std::vector<Perturbation> rotation;
    for (const auto& p : perturbations)
      if (p.name != "sampled") rotation.push_back(p);
    r.run(rotation);
  }
  {
    CaseRunner<2> r(swirl_case(options.quick), options, out, csv, rows);
    r.strongest_gradient_ = options.quick ? 0.05 : 0.2;
    r.run(perturbations);
  }
  {
    CaseRunner<2> r(swirl_smooth_case(options.quick), options, out, csv, rows);
    r.run({{"none", 0}});
  }
  {
    // The continuous point source against its exact steady solution (verify_point_source.hpp).
    PointSourceSpec spec;
    spec.resolutions = options.quick ? std::vector<std::size_t>{25, 50} : std::vector<std::size_t>{25, 50, 100};
    std::vector<Perturbation> errors = {{"none", 0}};
    if (!options.quick) errors.push_back({"gradient", 0.05});
    run_point_source(spec, errors, recipes(options.quick),
                     [&](const Perturbation& p, double div_rel, const Recipe& recipe, std::size_t n, double t,
                         const std::vector<double>& c, const std::vector<double>& reference, double seconds) {
                       const auto norms = error_norms(c, reference);
                       Row r{"point_source", p.name, p.amplitude, div_rel, recipe.label(),
                             std::string(choice_name(kernel_choices, recipe.kernel)), recipe.eps_over_h, n, t,
                             norms.l1, norms.l2, norms.linf, norms.mass_error, norms.peak_ratio, seconds};
                       rows.push_back(r);
                       csv += csv_line(r);
                       if (!options.quiet)
                         fmt::print("verify: {:12} {:14} a={:<5g} {:24} n={:<4} t={:<5g} l2={:.3e} ({:.1f} s)\n",
                                    r.case_name, r.perturbation, r.amplitude, r.method, n, t, r.l2, seconds);
                     });
  }
  if (!options.quick) {
    CaseRunner<3> r(deformation_case(options.quick), options, out, csv, rows);
    r.run({{"none", 0}, {"gradient", 0.2}, {"sampled", 0}});
  }
  io::write_text_atomically((out / "accuracy.csv").string(), csv);
  io::write_text_atomically((out / "summary.md").string(), summary_markdown(rows));

  if (options.plots) {
    const std::string script = plot_script().string();
    const std::string python = python_interpreter();
    if (!fs::is_regular_file(script, ec)) {
      fmt::print(stderr, "partrans verify: {} not found; accuracy.csv is complete, plot it with that script\n", script);
    } else if (python.empty() || (python.find('/') != std::string::npos && !fs::exists(python, ec))) {
      fmt::print(stderr,
                 "partrans verify: no Python interpreter{} (set PARTRANS_PYTHON); accuracy.csv is complete, plot it "
                 "with {}\n",
                 python.empty() ? "" : " at " + python, script);
    } else {
      const std::vector<std::string> args = {python, script, "--out", out.string()};
      if (run_program(args) != 0)
        fmt::print(stderr, "partrans verify: the plotting script failed ({} {} --out {}); accuracy.csv is complete\n",
                   python, script, out.string());
    }
  }
  if (!options.quiet) {
    fmt::print("verify: best at the finest resolution\n");
    for (const auto& g : groups_of(rows)) fmt::print("verify:   {}\n", winner_line(g));
  }
  if (!options.quiet)
    fmt::print("verify: {} runs in {:.1f} s; results in {}/ (accuracy.csv, summary.md, *.png)\n", rows.size(),
               seconds_since(t0), out.string());
  return rows.size();
}

}  // namespace partrans::app
