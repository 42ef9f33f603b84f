#include "aviary/util/ids.h"

#include <gtest/gtest.h>

#include <type_traits>
#include <unordered_set>

namespace aviary {
namespace {

TEST(StrongId, DistinctTypesDoNotConvert) {
  static_assert(!std::is_convertible_v<camera_t, frame_t>);
  static_assert(!std::is_convertible_v<int, camera_t>);
  static_assert(!std::is_convertible_v<camera_t, std::int64_t>);
  camera_t a{3};
  camera_t b{5};
  EXPECT_LT(a, b);
  EXPECT_EQ(fmt::format("{}", a), "3");
  std::unordered_set<frame_t> frames{frame_t{1}, frame_t{1}, frame_t{2}};
  EXPECT_EQ(frames.size(), 2u);
  frame_t f{9};
  ++f;
  EXPECT_EQ(f.value(), 10);
}

}  // namespace
}  // namespace aviary
