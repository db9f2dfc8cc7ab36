#pragma once
// `partrans verify`: the accuracy benchmark. Runs the verification cases (solid-body
// rotation, swirl, 3D deformation) x divergence errors (none, gradient at two amplitudes,
// sampled, sampled + noise) x methods x resolutions against the exact solution at T/2 and
// T, and writes DIR/accuracy.csv, DIR/summary.md and the fields for the plots.
#include <string>

namespace partrans::app {

struct VerifyOptions {
  bool quick = false;     ///< a subset that runs in under a minute on 2 cores
  std::string out = "verify";
  int threads = 0;        ///< 0: OpenMP's default
  bool plots = true;      ///< run plot_accuracy.py afterwards (Python: PARTRANS_PYTHON, verify.cpp)
  bool quiet = false;
};

/// Runs the matrix; returns the number of rows written.
std::size_t run_verify(const VerifyOptions& options);

}  // namespace partrans::app
