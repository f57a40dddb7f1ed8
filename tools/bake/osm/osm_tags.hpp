// The OSM tag rules of the bake, in one place so the importer, the tests and the docs agree:
// what is a building, a street of which class and width, water, green of which kind, a
// landmark; and how heights are read (height, else building:levels x 3 m, else a default by
// building kind; min_height else building:min_level x 3 m). Pure functions of a tag lookup.
// Does not read files (osm_import.hpp does).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "bake/model.hpp"

namespace berann::bake::osm {

// Returns the tag's value or nullptr.
using TagLookup = std::function<const char*(const char* key)>;

inline constexpr double kMetresPerLevel = 3.0;

// "12", "12.5 m", "12,5", "40'", "40 ft", "4 m" -> metres; nullopt when unreadable.
std::optional<double> parse_length_m(const std::string& text);

struct HeightRule {
  double height_m = 0.0;
  double min_height_m = 0.0;
  HeightSource source = HeightSource::default_value;
  std::string problem;  // non-empty when a tag was present but unreadable
};
// height > building:levels (+ roof:levels) x 3 m > default by kind; min_height >
// building:min_level x 3 m > 0.
HeightRule building_height(const TagLookup& tags);
double default_building_height_m(const char* building_value);

bool is_building(const TagLookup& tags);       // building=* other than "no"
bool is_building_part(const TagLookup& tags);  // building:part=* other than "no"
// A landmark: places of worship, towers, castles, monuments, attractions, museums, a
// wikidata tag on a building, or a building at least 60 m tall.
bool is_landmark(const TagLookup& tags, double height_m);
std::string landmark_kind(const TagLookup& tags);  // "place_of_worship", "tower", ... or ""

// highway=* values drawn as streets; nullopt for those skipped (proposed, construction,
// platforms, ...). railway=rail/tram/light_rail/subway/narrow_gauge/monorail map to rail.
std::optional<StreetClass> street_class(const TagLookup& tags);
bool is_highway(const TagLookup& tags);
bool is_railway(const TagLookup& tags);
double street_width_m(StreetClass street_class, const TagLookup& tags);
std::string street_class_name(StreetClass street_class);
bool is_major_street(StreetClass street_class);  // tertiary and above: the G2 network

// natural=water, waterway=riverbank, landuse=reservoir/basin, water=*; kind in `kind`.
bool is_water_area(const TagLookup& tags, std::string* kind = nullptr);
// waterway=river/stream/canal/drain/ditch as lines; width default by kind.
bool is_waterway_line(const TagLookup& tags, double* width_m = nullptr);
// leisure=park/garden/golf_course/pitch, landuse=grass/forest/meadow/recreation_ground/
// village_green/cemetery, natural=wood/scrub/grassland/heath; kind "park", "grass", "wood",
// "forest", ... and leaf_type where tagged.
bool is_green_area(const TagLookup& tags, std::string* kind = nullptr);
bool is_coastline(const TagLookup& tags);

}  // namespace berann::bake::osm
