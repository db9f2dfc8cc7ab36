// The core's choice tables: every name leads to its value and back, names are unique, and the
// kernels' table is the kernel types' own names, covering every KernelType.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <string_view>

#include "partrans/core/choice.hpp"
#include "partrans/core/diffusion/diffusion.hpp"
#include "partrans/core/grid/interpolation.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/inflow.hpp"
#include "partrans/core/sources/profiles.hpp"

using namespace partrans;

namespace {

/// Every entry found by its name, every value named, names unique, docs given.
template <class T, std::size_t N>
void expect_consistent(const std::array<Choice<T>, N>& table) {
  std::set<std::string_view> names;
  for (const auto& c : table) {
    SCOPED_TRACE(std::string(c.name));
    EXPECT_TRUE(names.insert(c.name).second) << "name listed twice";
    ASSERT_TRUE(find_choice(table, c.name).has_value());
    EXPECT_TRUE(*find_choice(table, c.name) == c.value);
    EXPECT_FALSE(choice_name(table, c.value).empty());
    EXPECT_TRUE(*find_choice(table, choice_name(table, c.value)) == c.value);
    EXPECT_FALSE(c.doc.empty());
  }
  EXPECT_FALSE(find_choice(table, "no such name").has_value());
  EXPECT_FALSE(find_choice(table, "").has_value());
}

}  // namespace

TEST(Choice, EveryCoreTableIsConsistent) {
  expect_consistent(kernel_choices);
  expect_consistent(time_scheme_choices);
  expect_consistent(interpolation_choices);
  expect_consistent(diffusion_choices);
  expect_consistent(pse_width_choices);
  expect_consistent(method_choices);
  expect_consistent(volume_source_choices);
  expect_consistent(profile_choices);
  expect_consistent(patch_shape_choices);
}

TEST(Choice, KernelNamesAreTheKernelTypesOwn) {
  for (const auto& c : kernel_choices) {
    const std::string_view name = with_kernel(c.value, [](auto kernel) { return std::string_view(decltype(kernel)::name); });
    EXPECT_EQ(name, c.name);
  }
}

TEST(Choice, KernelTableCoversEveryKernelType) {
  // Values 0 .. N-1 are the table's N kernels; the next value is no kernel, so an enumerator
  // added to KernelType (and to with_kernel) without its table entry fails here.
  std::set<int> values;
  for (const auto& c : kernel_choices) values.insert(static_cast<int>(c.value));
  ASSERT_EQ(values.size(), kernel_choices.size());
  EXPECT_EQ(*values.rbegin(), static_cast<int>(kernel_choices.size()) - 1);
  EXPECT_THROW(with_kernel(static_cast<KernelType>(kernel_choices.size()), [](auto) { return 0; }), ConfigError);
}

TEST(Choice, NamesListedForMessages) {
  EXPECT_EQ(choice_names(method_choices), "plain, rsf, mls1, mls2, relax, rsf+relax, mls1+relax, mls2+relax");
  EXPECT_EQ(choice_names(time_scheme_choices), "euler, rk2, rk4");
}

TEST(Choice, AliasesNameTheirValueByItsFirstName) {
  EXPECT_EQ(find_choice(profile_choices, "disc"), ProfileShape::sphere);
  EXPECT_EQ(choice_name(profile_choices, ProfileShape::sphere), "sphere");
}
