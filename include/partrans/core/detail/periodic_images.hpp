#pragma once
// The periodic images of a point: shifts s in {-1, 0, 1} by one period along each periodic
// axis (0 along the others), 3^P of them for P periodic axes. They are numbered with the
// first periodic axis fastest, image 0 being all -1, and visited in that order, so that every
// sum over images adds its terms in one fixed order. The scatter onto a grid, the gather at
// probes and PSE's exchange enumerate their images here.
#include <array>

namespace partrans::detail {

template <int D>
class PeriodicImages {
public:
  explicit PeriodicImages(const std::array<bool, D>& periodic) : periodic_(periodic) {
    for (int a = 0; a < D; ++a) {
      stride_[a] = count_;
      if (periodic_[a]) count_ *= 3;
    }
  }

  /// 3^P.
  int count() const { return count_; }

  /// The shift of image `image` (0 <= image < count()) along each axis.
  std::array<int, D> shift(int image) const {
    std::array<int, D> s{};
    for (int a = 0; a < D; ++a)
      if (periodic_[a]) s[a] = (image / stride_[a]) % 3 - 1;
    return s;
  }

  /// Calls f(shift) for every image, in their order.
  template <class F>
  void for_each(F&& f) const {
    for (int image = 0; image < count_; ++image) f(shift(image));
  }

private:
  std::array<bool, D> periodic_;
  std::array<int, D> stride_{};
  int count_ = 1;
};

}  // namespace partrans::detail
