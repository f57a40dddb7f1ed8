#include "kms/kms_display.hpp"

#include <dirent.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <memory>

namespace berann {

Result<KmsChoice> choose_kms_output(const std::vector<KmsConnectorInfo>& connectors) {
  for (std::size_t c = 0; c < connectors.size(); ++c) {
    const KmsConnectorInfo& k = connectors[c];
    if (!k.connected || k.modes.empty()) continue;
    const auto& modes = k.modes;
    auto preferred =
        std::find_if(modes.begin(), modes.end(), [](const KmsModeInfo& m) { return m.preferred; });
    if (preferred == modes.end())  // the largest, then the fastest; ties: the first
      preferred = std::max_element(modes.begin(), modes.end(), [](const auto& a, const auto& b) {
        const long area_a = long(a.width) * a.height, area_b = long(b.width) * b.height;
        return area_a != area_b ? area_a < area_b : a.refresh_hz < b.refresh_hz;
      });
    return KmsChoice{c, std::size_t(preferred - modes.begin())};
  }
  std::string states;
  for (const KmsConnectorInfo& k : connectors)
    states += (states.empty() ? "" : ", ") + k.name + " " +
              (!k.connected ? "disconnected" : "connected, no modes");
  return Error{"no connected connector with a mode (" +
               (connectors.empty() ? std::string("the device has no connectors") : states) + ")"};
}

std::vector<std::string> list_drm_cards(const std::string& dir) {
  std::vector<std::pair<long, std::string>> cards;
  std::unique_ptr<DIR, int (*)(DIR*)> d(::opendir(dir.c_str()), &::closedir);
  if (!d) return {};
  while (const dirent* e = ::readdir(d.get())) {
    const std::string name = e->d_name;
    if (name.size() <= 4 || name.compare(0, 4, "card") != 0) continue;
    char* end = nullptr;
    const long n = std::strtol(name.c_str() + 4, &end, 10);
    if (*end != '\0' || !std::isdigit(static_cast<unsigned char>(name[4]))) continue;
    cards.emplace_back(n, dir + "/" + name);
  }
  std::sort(cards.begin(), cards.end());
  std::vector<std::string> out;
  for (auto& c : cards) out.push_back(std::move(c.second));
  return out;
}

}  // namespace berann
