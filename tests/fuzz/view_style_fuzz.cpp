// The view's data files: the view-angle policy and the relevance style (the first byte picks).
#include <berann/view/relevance.hpp>
#include <berann/view/view_policy.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  if (size == 0) return 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  if (data[0] & 1)
    (void)parse_relevance_style(text, "fuzz_relevance.json");
  else
    (void)parse_view_policy(std::string(text), "fuzz_policy.json");
  return 0;
}
