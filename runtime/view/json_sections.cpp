#include "view/json_sections.hpp"

#include <algorithm>
#include <string>

namespace berann::view_json {

void check_members(const JsonValue& v, std::initializer_list<std::string_view> known) {
  if (!v.is_object()) return;  // the reads report the kind
  for (const JsonMember& m : v.members()) {
    if (std::find(known.begin(), known.end(), m.key) != known.end()) continue;
    std::string text;
    for (const std::string_view k : known) text.append(text.empty() ? "" : ", ").append(k);
    m.value.fail("unknown member (expected one of " + text + ")");
    return;
  }
}

bool section(const JsonValue& v, std::initializer_list<std::string_view> known) {
  if (!v.present()) return false;
  if (!v.object()) return false;
  check_members(v, known);
  return true;
}

}  // namespace berann::view_json
