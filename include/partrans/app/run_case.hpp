#pragma once
// Running a case: from a checked CaseConfig to the files in the output folder.
#include <csignal>
#include <string>
#include <vector>

#include "partrans/app/case_config.hpp"

namespace partrans::app {

struct RunOptions {
  std::string output;      ///< output folder; empty: the case's output.directory
  int threads = 0;         ///< OpenMP threads; 0: OpenMP's default
  bool quiet = false;      ///< no progress and no ledger print (tests)
  /// When set (by a signal handler) the run stops after the current step, keeping the files
  /// already written; run_case then throws Interrupted.
  const volatile std::sig_atomic_t* interrupted = nullptr;
};

/// Thrown when a run was stopped through RunOptions::interrupted.
struct Interrupted {
  std::size_t step;
  double time;
};

struct RunSummary {
  std::string output;                ///< the folder written
  std::vector<std::string> files;    ///< every file written, relative to `output`
  std::vector<std::string> removed;  ///< files of an earlier run under partrans's output names, removed
  std::size_t steps = 0;             ///< steps run (fewer than planned when steady)
  bool steady = false;               ///< the steady criterion of [average] ended the run
  double steady_time = 0;
  std::size_t average_samples = 0;
  double dt = 0;                     ///< the step used (end - start divided evenly)
  std::size_t particles = 0;         ///< at the end
  double div_rel_rms = 0;            ///< h rms(div u) / rms(|u|) over the output box at the start
  double initial = 0, injected = 0, outflow = 0, invalid = 0, relax = 0, remesh = 0, in_domain = 0, residual = 0;
  double released = 0;    ///< by the [[source]] releases (part of `injected`)
  double unreleased = 0;  ///< amount of rate releases that found no particle in reach
  std::string first_unreleased;
};

/// Builds the field, particles and sources of `config`, checks them (InputError/ConfigError
/// before any output is created), runs to the end time and writes the outputs.
RunSummary run_case(const CaseConfig& config, const RunOptions& options);

}  // namespace partrans::app
