#pragma once
// Named initial concentration profiles, in any dimension, of r = |x - center|:
//   gaussian     amplitude exp(-r^2 / (2 sigma^2))              ("Gaussian hill")
//   cosine_bell  amplitude (1 + cos(pi r / R)) / 2 for r < R    (C1, LeVeque's bell)
//   sphere       amplitude for r <= R, else 0                   (a disc in 2D)
#include "partrans/core/choice.hpp"
#include "partrans/core/sources/seeding.hpp"

#include <numbers>

namespace partrans {

enum class ProfileShape { gaussian, cosine_bell, sphere };

inline constexpr std::array<Choice<ProfileShape>, 4> profile_choices = {{
    {"gaussian", ProfileShape::gaussian, "a exp(-r^2 / (2 sigma^2))"},
    {"cosine_bell", ProfileShape::cosine_bell, "a (1 + cos(pi r / radius)) / 2 inside the radius"},
    {"sphere", ProfileShape::sphere, "a inside the radius, 0 outside"},
    {"disc", ProfileShape::sphere, "the same as sphere (the 2D name)"},
}};

template <int D>
struct Profile {
  ProfileShape shape = ProfileShape::gaussian;
  Vec<D> center{};
  double size = 0.1;  ///< sigma (gaussian) or radius R (cosine_bell, sphere)
  double amplitude = 1;

  double operator()(const Vec<D>& x) const {
    const double r = norm(x - center);
    switch (shape) {
      case ProfileShape::gaussian: return amplitude * std::exp(-0.5 * r * r / (size * size));
      case ProfileShape::cosine_bell:
        return r < size ? amplitude * 0.5 * (1 + std::cos(std::numbers::pi * r / size)) : 0.0;
      case ProfileShape::sphere: return r <= size ? amplitude : 0.0;
    }
    return 0;
  }
};

}  // namespace partrans
