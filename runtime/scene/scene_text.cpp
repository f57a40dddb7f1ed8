#include <algorithm>
#include <cstring>

#include <berann/scene/scene.hpp>

namespace berann {

namespace {
constexpr std::size_t kBlockBytes = 64 * 1024;
}  // namespace

std::string_view SceneText::add(std::string_view s) {
  if (s.empty()) return {};
  if (capacity_ - used_ < s.size()) {
    // A string longer than a block gets a block of its own.
    capacity_ = std::max(kBlockBytes, s.size());
    blocks_.push_back(std::make_unique<char[]>(capacity_));
    used_ = 0;
  }
  char* at = blocks_.back().get() + used_;
  std::memcpy(at, s.data(), s.size());
  used_ += s.size();
  bytes_ += s.size();
  return {at, s.size()};
}

}  // namespace berann
