// Checked object sections of the view's style files (relevance.json, labels.json): members
// not in a known list are errors, optional sections may be absent. Private to berann_view.
#pragma once

#include <initializer_list>
#include <string_view>

#include <berann/core/json_reader.hpp>

namespace berann::view_json {

// Fails at the first member of `v` (an object) whose name is not in `known`.
void check_members(const JsonValue& v, std::initializer_list<std::string_view> known);
// An optional section: absent is fine (false), present must be an object with known members.
bool section(const JsonValue& v, std::initializer_list<std::string_view> known);

}  // namespace berann::view_json
