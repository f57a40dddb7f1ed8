// GLIBC_TUNABLES as use_huge_pages_for_the_heap extends it (the re-exec itself: the nav smoke
// test), and the program's start carried across an exec.
#include "memory/huge_pages.hpp"

#include <gtest/gtest.h>

namespace berann {
namespace {

TEST(HugePages, TheTunableIsAddedOnceAndTheUsersOwnChoiceKept) {
  EXPECT_EQ(tunables_with_huge_pages(nullptr), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(tunables_with_huge_pages(""), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.tcache_count=0"),
            "glibc.malloc.tcache_count=0:glibc.malloc.hugetlb=1");
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.hugetlb=1"), std::nullopt);
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.hugetlb=0"), std::nullopt) << "the user's";
  EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.arena_max=1:glibc.malloc.hugetlb=2"),
            std::nullopt);
}

TEST(HugePages, TheProgramsStartIsOneTimeAndNotInTheFuture) {
  const auto a = program_start_time();
  const auto b = program_start_time();
  EXPECT_EQ(a, b);
  EXPECT_LE(a, std::chrono::steady_clock::now());
}

}  // namespace
}  // namespace berann
