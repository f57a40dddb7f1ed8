#include <berann/core/result.hpp>

#include <gtest/gtest.h>

#include <berann/core/file_io.hpp>

namespace berann {
namespace {

TEST(Result, CarriesValueOrError) {
  Result<int> good = 7;
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 7);
  Result<int> bad = Error{"bad thing"};
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "bad thing");
}

TEST(FileIo, MissingFileNamesThePath) {
  auto r = read_text_file("/nonexistent/berann.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/berann.json"), std::string::npos);
  EXPECT_NE(r.error().message.find("No such file"), std::string::npos);
}

}  // namespace
}  // namespace berann
