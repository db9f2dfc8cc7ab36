#pragma once
// Smoothing functions zeta_eps(x) = eps^-D zeta(x / eps), normalised so that their integral
// over R^D is 1 in the dimension used (docs/method.md §3). Kernels are stateless types:
//   Kernel::support             half-width of the support in units of eps
//   Kernel::value<D>(dx, eps)   zeta_eps at displacement dx
//   Kernel::radial              true when value = scale<D>(eps) * profile(|dx| / eps)
//   Kernel::non_negative        false for kernels with negative lobes (weights of a least
//                               squares fit must not be negative: mls refuses them)
// Radial kernels use q = |dx| / eps; M4' is a tensor product of its 1D profile. The
// polynomial profiles also take a vector of q (lanes.hpp), lane by lane the same operations.
#include <array>
#include <cmath>
#include <concepts>
#include <numbers>
#include <string_view>

#include "partrans/core/choice.hpp"
#include "partrans/core/error.hpp"
#include "partrans/core/vec.hpp"

namespace partrans {

namespace detail {
template <int D>
constexpr double power(double x) {
  double r = 1;
  for (int i = 0; i < D; ++i) r *= x;
  return r;
}
}  // namespace detail

/// Cubic B-spline (Monaghan's M4), support q < 2.
struct M4Kernel {
  static constexpr bool radial = true;
  static constexpr bool non_negative = true;
  static constexpr double support = 2.0;
  static constexpr const char* name = "m4";
  static constexpr const char* doc = "cubic B-spline (Monaghan M4), support 2 eps; smoothing, second order";
  /// R: double, or a vector of doubles (lanes.hpp) for the scatter's rows, same bits.
  template <class R>
  static R profile(R q) {
    // Both pieces evaluated, then selected: a form the compiler vectorises (same values).
    const R inner = 1 - 1.5 * q * q + 0.75 * q * q * q;
    const R outer = 0.25 * (2 - q) * (2 - q) * (2 - q);
    return q < 1 ? inner : (q < 2 ? outer : R{});
  }
  template <int D>
  static constexpr double normalisation() {
    using std::numbers::pi;
    return D == 1 ? 2.0 / 3.0 : D == 2 ? 10.0 / (7.0 * pi) : 1.0 / pi;
  }
  template <int D>
  static double scale(double eps) {
    return normalisation<D>() / detail::power<D>(eps);
  }
  template <int D>
  static double value(const Vec<D>& dx, double eps) {
    return scale<D>(eps) * profile(norm(dx) / eps);
  }
};

/// Wendland C2: (1 - q/2)^4 (2q + 1), support q < 2.
struct WendlandC2Kernel {
  static constexpr bool radial = true;
  static constexpr bool non_negative = true;
  static constexpr double support = 2.0;
  static constexpr const char* name = "wendland_c2";
  static constexpr const char* doc = "Wendland C2, support 2 eps; smoothing, positive Fourier transform";
  template <class R>  // double, or a vector of doubles
  static R profile(R q) {
    const R t = 1 - 0.5 * q, t2 = t * t;
    const R inside = t2 * t2 * (2 * q + 1);
    return q < 2 ? inside : R{};  // evaluated, then selected: vectorises
  }
  template <int D>
  static constexpr double normalisation() {
    using std::numbers::pi;
    return D == 1 ? 3.0 / 4.0 : D == 2 ? 7.0 / (4.0 * pi) : 21.0 / (16.0 * pi);
  }
  template <int D>
  static double scale(double eps) {
    return normalisation<D>() / detail::power<D>(eps);
  }
  template <int D>
  static double value(const Vec<D>& dx, double eps) {
    return scale<D>(eps) * profile(norm(dx) / eps);
  }
};

/// Wendland C4: (1 - q/2)^6 (35 q^2 / 12 + 3 q + 1), support q < 2.
struct WendlandC4Kernel {
  static constexpr bool radial = true;
  static constexpr bool non_negative = true;
  static constexpr double support = 2.0;
  static constexpr const char* name = "wendland_c4";
  static constexpr const char* doc = "Wendland C4, support 2 eps; smoother than C2";
  template <class R>  // double, or a vector of doubles
  static R profile(R q) {
    const R t = 1 - 0.5 * q, t2 = t * t;
    const R inside = t2 * t2 * t2 * (35.0 / 12.0 * q * q + 3 * q + 1);
    return q < 2 ? inside : R{};  // evaluated, then selected: vectorises
  }
  template <int D>
  static constexpr double normalisation() {
    using std::numbers::pi;
    return D == 1 ? 27.0 / 32.0 : D == 2 ? 9.0 / (4.0 * pi) : 495.0 / (256.0 * pi);
  }
  template <int D>
  static double scale(double eps) {
    return normalisation<D>() / detail::power<D>(eps);
  }
  template <int D>
  static double value(const Vec<D>& dx, double eps) {
    return scale<D>(eps) * profile(norm(dx) / eps);
  }
};

/// Gaussian exp(-q^2) truncated at q = 3 and renormalised over the truncated support.
struct GaussianKernel {
  static constexpr bool radial = true;
  static constexpr bool non_negative = true;
  static constexpr double support = 3.0;
  static constexpr const char* name = "gaussian";
  static constexpr const char* doc = "Gaussian truncated at 3 eps and renormalised";
  static double profile(double q) { return q < support ? std::exp(-q * q) : 0.0; }
  template <int D>
  static double normalisation() {
    using std::numbers::pi;
    constexpr double r = support;
    const double tail = std::exp(-r * r);
    // Integral of exp(-q^2) over the ball of radius r in D dimensions.
    const double mass = D == 1   ? std::sqrt(pi) * std::erf(r)
                        : D == 2 ? pi * (1 - tail)
                                 : std::pow(pi, 1.5) * std::erf(r) - 2 * pi * r * tail;
    return 1 / mass;
  }
  template <int D>
  static double scale(double eps) {
    static const double mass = normalisation<D>();  // erf is not constexpr: compute once
    return mass / detail::power<D>(eps);
  }
  template <int D>
  static double value(const Vec<D>& dx, double eps) {
    return scale<D>(eps) * profile(norm(dx) / eps);
  }
};

/// Monaghan's M4' interpolating kernel, tensor product of the 1D profile (support |x| < 2).
/// Used for remeshing: on a lattice of spacing eps it reproduces polynomials up to degree 2.
struct M4PrimeKernel {
  static constexpr bool radial = false;
  static constexpr bool non_negative = false;  ///< negative lobes: interpolating, not smoothing
  static constexpr double support = 2.0;
  static constexpr const char* name = "m4prime";
  static constexpr const char* doc = "M4' (Monaghan), tensor product, support 2 eps; interpolating on a lattice of spacing eps, the remeshing kernel";
  static double profile(double x) {
    x = std::abs(x);
    if (x < 1) return 1 - 2.5 * x * x + 1.5 * x * x * x;
    if (x < 2) return 0.5 * (2 - x) * (2 - x) * (1 - x);
    return 0;
  }
  template <int D>
  static double value(const Vec<D>& dx, double eps) {
    double w = 1;
    for (int a = 0; a < D; ++a) w *= profile(dx[a] / eps);
    return w / detail::power<D>(eps);
  }
};

/// What every smoothing kernel offers (the reconstruction, the remeshing and PSE take any
/// type that satisfies it): its name, a doc line, its support radius in units of eps, and
/// zeta_eps(dx) in 2D and 3D.
template <class K>
concept SmoothingKernel = requires(const Vec<2>& dx2, const Vec<3>& dx3, double eps) {
  { K::name } -> std::convertible_to<std::string_view>;
  { K::doc } -> std::convertible_to<std::string_view>;
  { K::support } -> std::convertible_to<double>;
  { K::radial } -> std::convertible_to<bool>;
  { K::non_negative } -> std::convertible_to<bool>;
  { K::template value<2>(dx2, eps) } -> std::same_as<double>;
  { K::template value<3>(dx3, eps) } -> std::same_as<double>;
};

enum class KernelType { m4, wendland_c2, wendland_c4, gaussian, m4prime };

namespace detail {
template <SmoothingKernel K>
constexpr Choice<KernelType> kernel_choice(KernelType type) {
  return {K::name, type, K::doc};
}
}  // namespace detail

/// The kernels by name, the names and doc lines taken from the kernel types.
inline constexpr std::array<Choice<KernelType>, 5> kernel_choices = {
    detail::kernel_choice<M4Kernel>(KernelType::m4),
    detail::kernel_choice<WendlandC2Kernel>(KernelType::wendland_c2),
    detail::kernel_choice<WendlandC4Kernel>(KernelType::wendland_c4),
    detail::kernel_choice<GaussianKernel>(KernelType::gaussian),
    detail::kernel_choice<M4PrimeKernel>(KernelType::m4prime),
};

/// Calls `f(Kernel{})` with the kernel type selected at run time. The switch has no default:
/// a KernelType without its kernel here does not compile (-Werror=switch).
template <class F>
decltype(auto) with_kernel(KernelType type, F&& f) {
  switch (type) {
    case KernelType::m4: return f(M4Kernel{});
    case KernelType::wendland_c2: return f(WendlandC2Kernel{});
    case KernelType::wendland_c4: return f(WendlandC4Kernel{});
    case KernelType::gaussian: return f(GaussianKernel{});
    case KernelType::m4prime: return f(M4PrimeKernel{});
  }
  throw ConfigError("with_kernel: unknown kernel type");  // a value cast from outside the enum
}

/// Whether the kernel never takes negative values.
inline bool is_non_negative(KernelType type) {
  return with_kernel(type, [](auto k) { return decltype(k)::non_negative; });
}

}  // namespace partrans
