// ScratchArray: uninitialised storage that holds what is written, at every size, with large
// arrays on huge-page boundaries.
#include "partrans/core/detail/scratch_array.hpp"

#include <cstdint>
#include <new>

#include <gtest/gtest.h>

using partrans::ScratchArray;

namespace {

void expect_holds_what_is_written(std::size_t n) {
  ScratchArray<std::uint64_t> a(n);
  ASSERT_EQ(a.size(), n);
  for (std::size_t i = 0; i < n; ++i) a[i] = i * 2654435761u;
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(a[i], i * 2654435761u) << "element " << i << " of " << n;
}

}  // namespace

TEST(ScratchArray, HoldsWhatIsWrittenBelowAndAboveTheHugePageSize) {
  const std::size_t per_page = ScratchArray<std::uint64_t>::huge_page / sizeof(std::uint64_t);
  for (std::size_t n : {std::size_t{1}, std::size_t{1000}, per_page - 1, per_page, 3 * per_page + 17})
    expect_holds_what_is_written(n);
}

TEST(ScratchArray, LargeArraysStartOnAHugePageBoundary) {
  ScratchArray<double> a(ScratchArray<double>::huge_page);  // 8 huge pages
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a.data()) % ScratchArray<double>::huge_page, 0u);
}

TEST(ScratchArray, ASizeBeyondMemoryIsABadAlloc) {
  EXPECT_THROW(ScratchArray<double>(std::size_t(-1) / 4), std::bad_alloc);
}

TEST(ScratchArray, AnEmptyArrayHasNoStorage) {
  ScratchArray<int> a(0);
  EXPECT_EQ(a.size(), 0u);
  EXPECT_EQ(a.data(), nullptr);
}
