// The KMS display as far as a machine without a DRM device allows: the connector and mode
// choice on synthetic connector lists, the card listing, and the open errors (a path that does
// not exist, one that is not a DRM device) by their one-line messages. Where /dev/dri has a
// card the real open is tried too, and only its error line is checked when it cannot be
// driven (no master, a compositor on it).
#include "kms/kms_display.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace berann {
namespace {

KmsConnectorInfo connector(std::string name, bool connected, std::vector<KmsModeInfo> modes) {
  KmsConnectorInfo c;
  c.id = std::uint32_t(name.size());
  c.name = std::move(name);
  c.connected = connected;
  c.modes = std::move(modes);
  return c;
}

TEST(KmsChoice, NoConnectorsIsAnErrorSayingSo) {
  auto choice = choose_kms_output({});
  ASSERT_FALSE(choice.ok());
  EXPECT_EQ(choice.error().message,
            "no connected connector with a mode (the device has no connectors)");
}

TEST(KmsChoice, NoneConnectedNamesEveryConnectorAndItsState) {
  auto choice = choose_kms_output(
      {connector("HDMI-A-1", false, {{1920, 1080, 60, true}}), connector("eDP-1", true, {})});
  ASSERT_FALSE(choice.ok());
  EXPECT_EQ(choice.error().message,
            "no connected connector with a mode (HDMI-A-1 disconnected, eDP-1 connected, no "
            "modes)");
}

TEST(KmsChoice, FirstConnectedWithModesAndItsPreferredMode) {
  struct Case {
    const char* what;
    std::vector<KmsConnectorInfo> connectors;
    std::size_t connector, mode;
  };
  const KmsModeInfo small{1024, 768, 60, false}, big{1920, 1080, 60, false},
      big_fast{1920, 1080, 75, false}, native{1280, 800, 60, true};
  const Case cases[] = {
      {"the preferred mode wins over larger ones",
       {connector("eDP-1", true, {big, native, small})},
       0,
       1},
      {"no preferred flag: the largest", {connector("DP-1", true, {small, big})}, 0, 1},
      {"no preferred flag, equal sizes: the fastest",
       {connector("DP-1", true, {big, big_fast, small})},
       0,
       1},
      {"one mode", {connector("DP-1", true, {small})}, 0, 0},
      {"a disconnected connector is passed over",
       {connector("HDMI-A-1", false, {native}), connector("DP-2", true, {small, big})},
       1,
       1},
      {"a connected connector without modes is passed over",
       {connector("DP-1", true, {}), connector("DP-2", true, {native})},
       1,
       0},
      {"two connected: the first",
       {connector("DP-1", true, {big}), connector("DP-2", true, {native})},
       0,
       0},
  };
  for (const Case& c : cases) {
    auto choice = choose_kms_output(c.connectors);
    ASSERT_TRUE(choice.ok()) << c.what << ": " << choice.error().message;
    EXPECT_EQ(choice->connector, c.connector) << c.what;
    EXPECT_EQ(choice->mode, c.mode) << c.what;
  }
}

TEST(KmsDevices, ListsCardNodesByNumberOnly) {
  test::TempDir dir("dri");
  for (const char* name : {"card10", "card1", "renderD128", "card0", "cardx", "card", "by-path"})
    dir.write(name, "");
  const std::vector<std::string> cards = list_drm_cards(dir.root());
  const std::vector<std::string> want = {dir.path("card0"), dir.path("card1"), dir.path("card10")};
  EXPECT_EQ(cards, want);
}

TEST(KmsDevices, AnEmptyOrMissingFolderListsNothing) {
  test::TempDir dir("dri-empty");
  EXPECT_TRUE(list_drm_cards(dir.root()).empty());
  EXPECT_TRUE(list_drm_cards(dir.path("no-such-folder")).empty());
}

TEST(KmsDisplayOpen, APathThatDoesNotExistIsOneLine) {
  KmsOptions o;
  o.device = "/nonexistent/dri/card0";
  auto display = KmsDisplay::open(o);
  ASSERT_FALSE(display.ok());
  EXPECT_EQ(display.error().message,
            "kms: open(/nonexistent/dri/card0): No such file or directory");
}

TEST(KmsDisplayOpen, ADeviceOrFileThatIsNotDrmSaysSo) {
  test::TempDir dir("kms");
  const std::string file = dir.write("card0", "not a device");
  for (const std::string& path : {std::string("/dev/null"), file}) {
    KmsOptions o;
    o.device = path;
    auto display = KmsDisplay::open(o);
    ASSERT_FALSE(display.ok()) << path;
    EXPECT_EQ(display.error().message, "kms: drmModeGetResources(" + path +
                                           "): Inappropriate ioctl for device (not a KMS device)")
        << path;
  }
}

TEST(KmsDisplayOpen, TheDefaultDeviceOpensOrFailsInOneLine) {
  auto display = KmsDisplay::open({});
  if (list_drm_cards().empty()) {
    ASSERT_FALSE(display.ok());
    EXPECT_EQ(display.error().message,
              "kms: no DRM device in /dev/dri (no card* node; give --drm-device PATH)");
    return;
  }
  if (display.ok()) {
    EXPECT_GT((*display)->surface_size().x, 0);
    return;
  }
  const std::string& m = display.error().message;
  EXPECT_EQ(m.rfind("kms: ", 0), 0u) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

}  // namespace
}  // namespace berann
