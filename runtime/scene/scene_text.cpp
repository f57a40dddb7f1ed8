#include <limits>

#include <berann/core/check.hpp>
#include <berann/scene/scene.hpp>

namespace berann {

SceneString SceneText::add(std::string_view s) {
  if (s.empty()) return {};
  BERANN_CHECK(s.size() <= std::numeric_limits<std::uint32_t>::max() - bytes_.size(),
               "a scene's text fits 32-bit offsets");
  const SceneString at{static_cast<std::uint32_t>(bytes_.size()),
                       static_cast<std::uint32_t>(s.size())};
  bytes_.insert(bytes_.end(), s.begin(), s.end());
  return at;
}

std::optional<std::uint16_t> SceneText::add_kind(std::string_view kind) {
  if (const auto it = kind_index_.find(kind); it != kind_index_.end()) return it->second;
  if (kinds_.size() == kMaxKinds) return std::nullopt;
  const auto index = static_cast<std::uint16_t>(kinds_.size());
  kinds_.emplace_back(kind);
  kind_index_.emplace(kinds_.back(), index);
  return index;
}

}  // namespace berann
