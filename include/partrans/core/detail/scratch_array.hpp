#pragma once
// An uninitialised array of trivial values for a large temporary list that is written before
// it is read (the scatter's entries, grid_scatter.hpp). A std::vector would zero it first, a
// serial pass over the whole array. On Linux an array of 2 MiB or more is aligned to 2 MiB and
// advised as transparent huge pages, so that touching it for the first time costs one page
// fault per 2 MiB instead of one per 4 KiB: a list of 10^7 entries is 80 MB, 20 000 small
// faults, which took 0.2 s per reconstruction on the machine of docs/performance.md (the
// measurement: docs/dev/performance-history.md).
// Where the kernel gives no huge pages the advice is ignored and the array works the same.
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace partrans {

template <class T>
class ScratchArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "ScratchArray holds values that need no construction");

public:
  static constexpr std::size_t huge_page = std::size_t{2} << 20;

  explicit ScratchArray(std::size_t n) : size_(n) {
    if (n == 0) return;
    if (n > (std::size_t(-1) - huge_page) / sizeof(T)) throw std::bad_alloc();  // the rounded bytes would overflow
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= huge_page) {
      const std::size_t rounded = (bytes + huge_page - 1) / huge_page * huge_page;
      data_.reset(static_cast<T*>(std::aligned_alloc(huge_page, rounded)));
#if defined(__linux__) && defined(MADV_HUGEPAGE)
      if (data_) madvise(data_.get(), rounded, MADV_HUGEPAGE);  // advice only: failure is harmless
#endif
    } else {
      data_.reset(static_cast<T*>(std::malloc(bytes)));
    }
    if (!data_) throw std::bad_alloc();
  }

  T& operator[](std::size_t i) { return data_.get()[i]; }
  const T& operator[](std::size_t i) const { return data_.get()[i]; }
  T* data() { return data_.get(); }
  std::size_t size() const { return size_; }

private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T, Free> data_;
  std::size_t size_ = 0;
};

}  // namespace partrans
