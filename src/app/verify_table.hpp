#pragma once
// The rows of `partrans verify` (verify.cpp): one reconstruction recipe of the matrix, and one
// result row with its line of accuracy.csv.
#include <cstddef>
#include <string>

#include <fmt/format.h>

#include "partrans/core/choice.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"

namespace partrans::app::verify_detail {

/// One reconstruction of the matrix: a method with its kernel and eps / h. `label` names it
/// in the tables: the method alone for the m4, eps = 1.5 h of the original four, else
/// method:kernel:eps.
struct Recipe {
  Method method;
  KernelType kernel;
  double eps_over_h;
  std::string label() const {
    const std::string m(choice_name(method_choices, method));
    if (kernel == KernelType::m4 && eps_over_h == 1.5) return m;
    return fmt::format("{}:{}:{:g}", m, choice_name(kernel_choices, kernel), eps_over_h);
  }
};

/// A divergence error added to a case's exact flow.
struct Perturbation {
  std::string name;
  double amplitude = 0;  ///< gradient: a / peak speed; noise: relative RMS
};

struct Row {
  std::string case_name, perturbation;
  double amplitude, div_rel_rms;
  std::string method, kernel;
  double eps_over_h;
  std::size_t resolution;
  double time, l1, l2, linf, mass_error, peak_ratio, seconds;
};

inline std::string csv_header() {
  return "case,perturbation,amplitude,div_rel_rms,method,kernel,eps_over_h,resolution,time,l1,l2,linf,mass_error,"
         "peak_ratio,seconds\n";
}
inline std::string csv_line(const Row& r) {
  return fmt::format("{},{},{:.6g},{:.6e},{},{},{:g},{},{:.6g},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.3f}\n",
                     r.case_name, r.perturbation, r.amplitude, r.div_rel_rms, r.method, r.kernel, r.eps_over_h,
                     r.resolution, r.time, r.l1, r.l2, r.linf, r.mass_error, r.peak_ratio, r.seconds);
}

}  // namespace partrans::app::verify_detail
