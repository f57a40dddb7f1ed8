#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <filesystem>

#include <berann/render/image.hpp>

namespace berann {
namespace {

TEST(Image, PngRoundTripAndErrors) {
  Image img;
  img.width = 3;
  img.height = 2;
  for (int i = 0; i < 24; ++i) img.rgba.push_back(static_cast<std::uint8_t>(i * 10));
  const std::string path =
      (std::filesystem::temp_directory_path() / "berann_image_test.png").string();
  ASSERT_TRUE(write_png(path, img).ok());
  auto back = read_png(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->width, 3);
  EXPECT_EQ(back->rgba, img.rgba);
  auto missing = read_png("/nonexistent/x.png");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/x.png"), std::string::npos);
  EXPECT_FALSE(write_png("/nonexistent/dir/x.png", img).ok());
}

}  // namespace
}  // namespace berann
