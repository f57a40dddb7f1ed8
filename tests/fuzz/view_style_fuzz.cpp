// The view's data files; the first byte picks which (its value modulo 4): 0 the view-angle
// policy (view_policy.json), 1 the relevance style (relevance.json), 2 the map style
// (map.json), 3 the street label and landmark style (labels.json).
#include <berann/view/label_style.hpp>
#include <berann/view/map_style.hpp>
#include <berann/view/relevance.hpp>
#include <berann/view/view_policy.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  if (size == 0) return 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  switch (data[0] % 4) {
    case 0:
      (void)parse_view_policy(std::string(text), "fuzz_policy.json");
      break;
    case 1:
      (void)parse_relevance_style(text, "fuzz_relevance.json");
      break;
    case 2:
      (void)parse_map_style(text, "fuzz_map.json");
      break;
    default:
      (void)parse_label_style(std::string(text), "fuzz_labels.json");
      break;
  }
  return 0;
}
