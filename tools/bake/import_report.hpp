// ImportReport: what an importer read, kept and dropped. Counts per kind ("building",
// "street", "rejected:building:invalid_ring", ...) and warnings that each name the file and
// the element ("monaco.osm.pbf: way/123: building ring not closed, dropped"). Bad input is
// counted here and reported by berann-bake's summary; it never stops an import.
// Not a log: nothing is printed until the caller asks for summary().
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace berann::bake {

struct ImportReport {
  std::map<std::string, std::size_t> counts;
  std::vector<std::string> warnings;
  // Warnings beyond this many are counted ("warnings_dropped") but not stored.
  std::size_t max_warnings = 1000;

  void count(const std::string& key, std::size_t n = 1) { counts[key] += n; }
  std::size_t get(const std::string& key) const {
    const auto it = counts.find(key);
    return it == counts.end() ? 0 : it->second;
  }
  void warn(std::string message) {
    if (warnings.size() < max_warnings) {
      warnings.push_back(std::move(message));
    } else {
      count("warnings_dropped");
    }
  }
  // Adds another report's counts and warnings to this one.
  void merge(const ImportReport& other) {
    for (const auto& [key, n] : other.counts) counts[key] += n;
    for (const auto& w : other.warnings) warn(w);
  }
  // "building: 1286, street: 2832, ..." and the first `max_lines` warnings, one per line.
  std::string summary(std::size_t max_lines = 10) const {
    std::string out;
    for (const auto& [key, n] : counts) {
      out += "  " + key + ": " + std::to_string(n) + "\n";
    }
    for (std::size_t i = 0; i < warnings.size() && i < max_lines; ++i) {
      out += "  warning: " + warnings[i] + "\n";
    }
    if (warnings.size() > max_lines) {
      out += "  (" + std::to_string(warnings.size() - max_lines) + " more warnings)\n";
    }
    return out;
  }
};

}  // namespace berann::bake
