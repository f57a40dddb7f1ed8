#include "bake/jobs/plan_strips.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <tuple>

#include <berann/core/check.hpp>
#include <berann/core/file_io.hpp>
#include "bake/cells/cell_batches.hpp"
#include "bake/jobs/plan_folder.hpp"
#include "bake/jobs/plan_table.hpp"
#include "bake/loa/block_cells.hpp"
#include "bake/osm/coastline.hpp"
#include "bake/osm/osm_extracts.hpp"
#include "bake/parallel.hpp"

namespace berann::bake {
namespace {

namespace fs = std::filesystem;
constexpr double kEndless = 1e300;

// The strips: strip s spans [borders[s - 1], borders[s]) of ENU y, the first reaching down
// and the last up without end.
struct Strips {
  std::vector<double> borders;  // ascending
  std::size_t n() const { return borders.size() + 1; }
  std::size_t of(double y) const {
    if (!(y == y)) return 0;  // not a number: the first
    return std::size_t(std::upper_bound(borders.begin(), borders.end(), y) - borders.begin());
  }
  Region region(std::size_t s) const {
    Bounds2 b;
    b.min = {-kEndless, s == 0 ? -kEndless : borders[s - 1]};
    b.max = {kEndless, s + 1 == n() ? kEndless : borders[s]};
    Region r;
    r.parts.push_back(b);
    return r;
  }
};

// Strips over [y0, y1] of the cut's height (at most kMaxStrips: taller where the span needs
// more), or each holding about cut.objects of the objects counted in `rows` (OsmImport::rows)
// within it, as few as that takes (at most kMaxStrips: more in each where it needs more).
Strips cut_strips(const StripCut& cut, double y0, double y1,
                  const std::map<std::int64_t, std::uint64_t>& rows) {
  Strips strips;
  if (!(y1 > y0)) return strips;
  if (cut.height_m > 0.0) {
    const std::size_t n =
        std::size_t(std::clamp(std::ceil((y1 - y0) / cut.height_m), 1.0, double(kMaxStrips)));
    const double h = std::max(cut.height_m, (y1 - y0) / double(n));
    for (std::size_t k = 1; k < n; ++k) strips.borders.push_back(y0 + double(k) * h);
    return strips;
  }
  const auto first = rows.lower_bound(std::int64_t(std::floor(y0 / kCountRowM)));
  const auto end = rows.upper_bound(std::int64_t(std::floor(y1 / kCountRowM)));
  // Rows into strips of `each` at most (a row holding more alone), more in each where that
  // gives more than kMaxStrips.
  for (std::uint64_t each = std::max<std::uint64_t>(cut.objects, 1);; each *= 2) {
    strips.borders.clear();
    std::uint64_t held = 0;
    for (auto it = first; it != end; ++it) {
      if (held > 0 && held + it->second > each) {  // this row begins the next strip
        strips.borders.push_back(double(it->first) * kCountRowM);
        held = 0;
      }
      held += it->second;
    }
    if (strips.n() <= kMaxStrips) return strips;
  }
}

// Strip s's own features, moved out of `model` (each list in its order).
CityModel take_owned(CityModel& model, const Strips& strips, std::size_t s) {
  CityModel owned;
  const auto take = [&](auto& from, auto& to) {
    for (auto& item : from)
      if (strips.of(feature_extent(item).min.y) == s) to.push_back(std::move(item));
    from = {};
  };
  take(model.buildings, owned.buildings);
  take(model.streets, owned.streets);
  take(model.areas, owned.areas);
  take(model.waterways, owned.waterways);
  take(model.landmarks, owned.landmarks);
  return owned;
}

// A building that may be built of other parts in another strip, as this strip's import holds
// it: each part's hash (building_part_shape), whether the strip owns it, and whether its
// parts are its outline here (bare: no building:part attached). Each strip sees the parts
// within its halo; the one owning the building must hold them all, and no other own it.
struct PartsView {
  Ordinal ordinal;
  std::size_t strip = 0;
  bool owned = false, bare = false;
  std::string source;
  std::vector<std::uint64_t> parts;  // sorted
};

// The views of strip s (its extract grown by halo_m): the buildings whose parts replaced their
// outline where the outline or the parts cross the strip's borders; and those whose outline
// alone it holds reaching past its halo, where parts the extract left out may lie. A few a
// strip: the buildings along its borders that have parts, and those longer than the halo.
std::vector<PartsView> parts_views(const CityModel& model, const Strips& strips, std::size_t s,
                                   double halo_m) {
  const Bounds2 own = strips.region(s).parts.front();
  const auto within = [](double lo, double hi, double from, double to) {
    return lo >= from && hi < to;
  };
  std::vector<PartsView> views;
  for (const Building& b : model.buildings) {
    const Bounds2 e = feature_extent(b);
    if (b.outline_y ? within(b.outline_y->first, b.outline_y->second, own.min.y, own.max.y) &&
                          within(e.min.y, e.max.y, own.min.y, own.max.y)
                    : within(e.min.y, e.max.y, own.min.y - halo_m, own.max.y + halo_m))
      continue;
    PartsView& v = views.emplace_back();
    v.ordinal = b.ordinal;
    v.strip = s;
    v.owned = strips.of(e.min.y) == s;
    v.bare = !b.outline_y;
    v.source = b.source_id;
    for (const BuildingPart& part : b.parts) v.parts.push_back(building_part_shape(part));
    std::sort(v.parts.begin(), v.parts.end());
  }
  return views;
}

// Every building across strips is built, by one strip, of all the parts any strip holds: else
// an error naming it, the strips and the halo (what the import at once would have built).
Status check_parts_views(std::vector<PartsView> views, double halo_m) {
  std::sort(views.begin(), views.end(), [](const PartsView& a, const PartsView& b) {
    return std::tie(a.ordinal, a.strip) < std::tie(b.ordinal, b.strip);
  });
  const auto refused = [&](const PartsView& v, const std::string& strips) {
    return Error{"plan by strips: building " + v.source + " reaches farther than a strip's halo (" +
                 std::to_string(std::llround(halo_m)) + " m): " + strips +
                 " (plan with a larger --halo-m, or import at once: --strip-m 0)"};
  };
  for (std::size_t i = 0; i < views.size();) {
    std::size_t end = i;
    while (end < views.size() && views[end].ordinal == views[i].ordinal) ++end;
    const PartsView* owner = nullptr;
    for (std::size_t k = i; k < end; ++k) {
      if (!views[k].owned) continue;
      if (owner != nullptr)
        return refused(views[k], "strips " + std::to_string(owner->strip) + " and " +
                                     std::to_string(views[k].strip) +
                                     " each build it of the parts they hold");
      owner = &views[k];
    }
    for (std::size_t k = i; k < end && owner != nullptr; ++k)
      if (!views[k].bare && !std::includes(owner->parts.begin(), owner->parts.end(),
                                           views[k].parts.begin(), views[k].parts.end()))
        return refused(*owner, "strip " + std::to_string(owner->strip) + " builds it of " +
                                   std::to_string(owner->parts.size()) +
                                   (owner->parts.size() == 1 ? " part" : " parts") + ", strip " +
                                   std::to_string(views[k].strip) + " holds one it lacks");
    i = end;
  }
  return ok_status();
}

void add_bounds(Bounds2& to, const Bounds2& b) {
  if (!b.empty()) to.add(b.min), to.add(b.max);
}

// What the first pass fixes of the whole input, and the strips' extracts.
struct FirstPass {
  SceneTerms terms;  // osm_bounds, city_model_extents
  std::vector<Polygon> sea;
  OsmRelationReach relations;
  Strips strips;
  std::vector<std::string> extracts;
  double halo_m = 0.0;
  std::vector<Region> osm_regions;  // the corridor's reach (none: everything)
};

Result<FirstPass> first_pass(const BakeInputs& in, const BakeSetup& setup, const StripCut& cut,
                             const std::string& work_dir, ImportReport& report) {
  FirstPass first;
  if (setup.corridor) first.osm_regions = {setup.corridor->reach(in.halo_m)};
  const LocalFrame frame(setup.origin);
  if (in.progress) in.progress("first pass", 0.0);
  OsmImportOptions nowhere = in.osm;
  nowhere.regions.clear();
  nowhere.regions.emplace_back();
  nowhere.regions.back().parts.push_back(Bounds2{glm::dvec2(kEndless), glm::dvec2(kEndless)});
  nowhere.record_relations = true;
  if (cut.height_m <= 0.0) {  // the strips cut by the objects' count: those the import keeps
    Region everywhere;
    everywhere.parts.push_back(Bounds2{glm::dvec2(-kEndless), glm::dvec2(kEndless)});
    nowhere.count_rows_within = first.osm_regions.empty() ? everywhere : first.osm_regions[0];
  }
  ImportReport survey_report;  // the strips count the objects
  auto survey = import_osm(in.osm_path, frame, survey_report, nowhere);
  if (!survey.ok()) return survey.error();
  if (!survey->unsorted.empty())
    return Error{in.osm_path + ": " + survey->unsorted +
                 ": the plan by strips merges the features in the order of their ids (sort the "
                 "input with osmium sort, or plan with --strip-m 0: at once)"};
  first.terms.osm_bounds = survey->considered_bounds;
  first.sea = sea_polygons(survey->coastlines, first.terms.osm_bounds, report);
  first.relations = std::move(survey->relations);
  survey->coastlines = {};
  ImportReport extents_report;
  auto extents = city_model_extents(in, frame, extents_report);
  if (!extents.ok()) return extents.error();
  first.terms.city_model_extents = std::move(extents).value();
  // The strips over what the import considered (and the city models' extents), within the
  // corridor's bounds.
  Bounds2 span = first.terms.osm_bounds;
  for (const Bounds2& e : first.terms.city_model_extents)
    if (!e.empty()) span.add(e.min), span.add(e.max);
  if (setup.corridor && !span.empty()) {
    const Bounds2& c = setup.corridor->bounds();
    span.min.y = std::max(span.min.y, c.min.y);
    span.max.y = std::min(span.max.y, c.max.y);
  }
  Strips& strips = first.strips;
  if (!span.empty()) strips = cut_strips(cut, span.min.y, span.max.y, survey->rows);
  if (in.progress) in.progress("first pass", 1.0);
  // Each strip's extract: what reaches into it grown by the halo; a band of block squares
  // (kBlockBandRows) whose middle lies in the strip reaches at most half a band beyond it.
  first.halo_m = std::max(in.halo_m, kImportHaloM) + 0.5 * kBlockSquareM * kBlockBandRows;
  std::vector<OsmExtract> extracts(strips.n());
  for (std::size_t s = 0; s < strips.n(); ++s) {
    extracts[s].region = strips.region(s).grown(first.halo_m);
    extracts[s].path = work_dir + "/strip_" + std::to_string(s) + ".osm.pbf";
    first.extracts.push_back(extracts[s].path);
  }
  OsmImportOptions osm = in.osm;
  if (!first.osm_regions.empty()) osm.regions = first.osm_regions;
  if (in.progress) in.progress("strips", 0.0);
  if (Status s = write_osm_extracts(in.osm_path, frame, first.relations, extracts, osm,
                                    /*coastlines=*/false);
      !s.ok())
    return s.error();
  return first;
}

// Strip s's import: its extract, with the sea and the city models reaching into it, clipped.
Result<CityModel> import_strip(const BakeInputs& in, const BakeSetup& setup, const FirstPass& first,
                               std::size_t s, ImportReport& report) {
  BakeInputs strip = in;
  strip.origin = setup.origin;
  strip.osm_path = first.extracts[s];
  strip.osm.locations_on_ways = true;
  strip.osm.record_relations = false;
  strip.region = first.strips.region(s).grown(first.halo_m);
  strip.terms = first.terms;
  strip.progress = nullptr;
  std::vector<SeaPolygon> sea;
  for (std::size_t i = 0; i < first.sea.size(); ++i)
    if (strip.region->overlaps(ring_bounds(first.sea[i].outer)))
      sea.push_back({std::uint32_t(i), first.sea[i]});
  strip.sea = std::move(sea);
  auto imported = import_clipped_model(strip, setup, report);
  if (!imported.ok()) return imported.error();
  return std::move(imported->model);
}

// A strip's rows, spilled to a file of its own until the table is assembled: per list its
// item count, then each item's ordinal, row count and rows (the row's numbers, kind, name,
// source, bounds, shape and labels).
constexpr char kRowsMagic[8] = {'B', 'E', 'R', 'A', 'N', 'N', 'F', 'R'};

void put_row(plan_folder::Bytes& out, const FeatureRow& row) {
  const SceneFeature& f = row.feature;
  out.put(static_cast<std::uint8_t>(f.feature_class));
  out.put(std::uint8_t{f.landmark});
  out.put(f.height_m);
  out.put(f.centroid_enu.x), out.put(f.centroid_enu.y), out.put(f.centroid_enu.z);
  out.put(f.area_m2);
  out.put_text(row.kind), out.put_text(row.name), out.put_text(row.source);
  out.put(row.bounds.min.x), out.put(row.bounds.min.y);
  out.put(row.bounds.max.x), out.put(row.bounds.max.y);
  out.put(row.shape);
  out.put(std::uint64_t(row.labels.size()));
  for (const SceneLabel& l : row.labels) out.put_text(l.text), out.put_ring(l.polyline_enu);
}

Status spill_rows(const FeatureRows& rows, const std::string& path) {
  plan_folder::Bytes out;
  out.str().append(kRowsMagic, 8);
  for (const std::vector<FeatureRows::Item>& items : rows.lists) {
    out.put(std::uint64_t(items.size()));
    for (const FeatureRows::Item& item : items) {
      const Ordinal& o = item.ordinal;
      out.put(o.major), out.put(o.minor), out.put(o.polygon), out.put(o.piece);
      out.put(std::uint64_t(item.end - item.first));
      for (std::uint32_t id = item.first; id < item.end; ++id)
        put_row(out, feature_row(rows.rows, id));
    }
  }
  return write_text_file(path, out.str());
}

// A spilled strip's items read back list by list (NextFeatureItem).
class SpilledRows {
 public:
  explicit SpilledRows(const std::string& path) : file_(path), in_(file_.in()) {
    in_.magic(kRowsMagic);
  }
  Result<bool> next(std::size_t list, FeatureItem& item) {
    // The least each takes.
    constexpr std::size_t kItemBytes = 32, kRowBytes = 94, kLabelBytes = 16;
    while (list_ != list) {
      if (list_ != kNone && left_ != 0) in_.fail("items left in a list");
      left_ = in_.count(kItemBytes, "items");
      list_ = list_ == kNone ? 0 : list_ + 1;
      if (list_ > list) in_.fail("lists out of order");
      if (!in_.error().empty()) return Error{in_.error()};
    }
    if (left_ == 0) {
      if (list + 1 == FeatureRows::kLists && !in_.done()) in_.fail("bytes after the last list");
      if (!in_.error().empty()) return Error{in_.error()};
      return false;
    }
    --left_;
    Ordinal& o = item.ordinal;
    o.major = in_.get<std::uint64_t>(), o.minor = in_.get<std::uint64_t>();
    o.polygon = in_.get<std::uint32_t>(), o.piece = in_.get<std::uint32_t>();
    item.rows.resize(in_.count(kRowBytes, "rows"));
    for (FeatureRow& row : item.rows) {
      if (!in_.error().empty()) break;
      SceneFeature& f = row.feature;
      f.feature_class = static_cast<FeatureClass>(in_.get<std::uint8_t>());
      f.landmark = in_.get<std::uint8_t>() != 0;
      f.height_m = in_.get<float>();
      f.centroid_enu.x = in_.get<float>(), f.centroid_enu.y = in_.get<float>();
      f.centroid_enu.z = in_.get<float>();
      f.area_m2 = in_.get<float>();
      row.kind = in_.text(), row.name = in_.text(), row.source = in_.text();
      row.bounds.min.x = in_.get<double>(), row.bounds.min.y = in_.get<double>();
      row.bounds.max.x = in_.get<double>(), row.bounds.max.y = in_.get<double>();
      row.shape = in_.get<std::uint64_t>();
      row.labels.resize(in_.count(kLabelBytes, "labels"));
      for (SceneLabel& l : row.labels) l.text = in_.text(), l.polyline_enu = in_.ring();
    }
    if (!in_.error().empty()) return Error{in_.error()};
    return true;
  }

 private:
  static constexpr std::size_t kNone = ~std::size_t{0};
  plan_folder::RecordFile file_;
  plan_folder::Cursor& in_;
  std::size_t list_ = kNone, left_ = 0;
};

}  // namespace

std::size_t strip_objects_for_budget(double memory_budget_mb) {
  const double mb = memory_budget_mb > 0.0 ? memory_budget_mb : 2048.0;
  return std::size_t(std::max(1000.0, mb * kStripObjectsPerMiB));
}

Result<BuiltScene> build_table_by_strips(const BakeInputs& in, const StripCut& cut,
                                         const std::string& work_dir, PlanTable& table) {
  if (in.osm_path.empty()) return Error{"plan by strips: no OSM input"};
  BERANN_CHECK(cut.height_m > 0.0 || cut.objects > 0, "strips of a height or of a count");
  if (cut.height_m > 0.0 && !(cut.height_m >= 100.0 && cut.height_m <= 1e7))
    return Error{"--strip-m " + std::to_string(std::llround(cut.height_m)) +
                 ": 100 m to 10,000 km"};
  BuiltScene built;
  BakeResult& result = built.result;
  ImportReport& report = result.report;
  auto setup = bake_setup(in);
  if (!setup.ok()) return setup.error();
  result.origin = setup->origin;
  // The strips' extracts and rows lie in work_dir until the table is assembled: removed on
  // every way out.
  if (Status s = make_directories(work_dir); !s.ok()) return s.error();
  const plan_folder::RemovedOnExit remove(work_dir);
  auto first = first_pass(in, *setup, cut, work_dir, report);
  if (!first.ok()) return first.error();
  const Strips& strips = first->strips;
  const auto progress = [&](const char* step, std::size_t s) {
    if (in.progress) in.progress(step, double(s) / double(strips.n()));
  };

  // The whole input's terms from what each strip owns: two strips at a time, as the rows pass
  // holds them (one where city models are read: their importers' libraries are not known to
  // be thread-safe), each its own share, joined in strip order.
  struct StripTerms {
    Bounds2 bounds, block_extent;
    FlatGroundTerms flat;
    std::vector<PartsView> views;
    std::optional<Error> error;
  };
  std::vector<StripTerms> shares(strips.n());
  progress("strip terms", 0);
  const int at_once = in.city_model_paths.empty() ? std::min(bake_threads(in.threads), 2) : 1;
  parallel_for(strips.n(), at_once, [&](std::size_t s) {
    StripTerms& share = shares[s];
    ImportReport terms_report;  // counted in the second pass
    auto model = import_strip(in, *setup, *first, s, terms_report);
    if (!model.ok()) {
      share.error = model.error();
      return;
    }
    share.views = parts_views(*model, strips, s, first->halo_m);
    const CityModel owned = take_owned(*model, strips, s);
    add_bounds(share.bounds, model_bounds(owned));
    add_bounds(share.block_extent, block_cell_extent(owned.buildings));
    share.flat.add(owned);
  });
  return_freed_memory();
  Bounds2 bounds, block_extent;
  FlatGroundTerms flat;
  std::vector<PartsView> views;
  for (StripTerms& share : shares) {
    if (share.error) return *share.error;
    add_bounds(bounds, share.bounds);
    add_bounds(block_extent, share.block_extent);
    flat.add(share.flat);
    for (PartsView& v : share.views) views.push_back(std::move(v));
  }
  if (Status s = check_parts_views(std::move(views), first->halo_m); !s.ok()) return s.error();
  SceneTerms& terms = built.terms;
  terms = first->terms;
  terms.model_bounds = bounds;
  terms.flat = flat.ground();

  auto ground = scene_ground(in, *setup, built);
  if (!ground.ok()) return ground.error();
  SceneBuildOptions& options = (*ground)->options;  // rows and table: nothing meshed

  // The rows and the block cells, strip by strip (the cells into the table's records as the
  // bands close their blocks).
  std::unique_ptr<BlockCellBands> cells;
  if (options.build_loas && !block_extent.empty())
    cells = std::make_unique<BlockCellBands>(
        block_extent, in.threads, kBlockSquareM, kBlockBandRows, std::vector<bool>{false, true},
        [&table](std::size_t level, BlockCell&& cell) { return table.add_cell(level, cell); });
  std::size_t band = 0;
  std::vector<std::string> spilled;
  // Each strip is imported while the one before is built (one import at a time: the next
  // strip's model is held besides this one's).
  struct Imported {
    std::optional<Result<CityModel>> model;
    ImportReport report;
  };
  const auto start = [&](std::size_t s) {
    return std::async(std::launch::async, [&, s] {
      Imported out;
      out.model = import_strip(in, *setup, *first, s, out.report);
      return out;
    });
  };
  std::future<Imported> next = start(0);
  for (std::size_t s = 0; s < strips.n(); ++s) {
    progress("strip rows", s);
    return_freed_memory();  // the strip before's model and rows
    Imported imported = next.get();
    if (s + 1 < strips.n()) next = start(s + 1);
    report.merge(imported.report);
    Result<CityModel>& model = *imported.model;
    if (!model.ok()) return model.error();
    std::error_code gone;
    fs::remove(first->extracts[s], gone);  // read for the last time
    if (cells) {
      std::vector<const Street*> streets;
      std::vector<const Area*> areas;
      std::vector<BlockCellBuilding> buildings;
      for (const Street& x : model->streets) streets.push_back(&x);
      for (const Area& x : model->areas) areas.push_back(&x);
      for (const Building& x : model->buildings) buildings.push_back({x.ordinal, &x});
      for (; band < cells->bands(); ++band) {
        const Bounds2 r = cells->rows(band);
        if (strips.of(0.5 * (r.min.y + r.max.y)) != s) break;
        if (Status st = cells->add(band, streets, areas, buildings); !st.ok()) return st.error();
      }
    }
    auto strip_rows = build_feature_rows(take_owned(*model, strips, s), options, report);
    if (!strip_rows.ok()) return strip_rows.error();
    spilled.push_back(work_dir + "/rows_" + std::to_string(s) + ".bin");
    if (Status st = spill_rows(*strip_rows, spilled.back()); !st.ok()) return st.error();
  }
  // The last strip reaches up without end: it holds the middle of every band left.
  BERANN_CHECK(!cells || band == cells->bands(), "every band of block squares handed over");
  cells.reset();
  if (options.build_loas) {
    auto kept = table.read_cells();
    if (!kept.ok()) return kept.error();
    options.next_block_cell = std::move(kept).value();
  }
  progress("table", 0);
  return_freed_memory();
  std::vector<std::unique_ptr<SpilledRows>> readers;
  std::vector<NextFeatureItem> regions;
  for (const std::string& path : spilled) {
    readers.push_back(std::make_unique<SpilledRows>(path));
    regions.push_back([r = readers.back().get()](std::size_t list, FeatureItem& item) {
      return r->next(list, item);
    });
  }
  auto rest = stream_feature_table(regions, options, report,
                                   [&table](const FeatureRow& row) { return table.add(row); });
  readers.clear();
  if (!rest.ok()) return rest.error();
  built.osm_regions = std::move(first->osm_regions);
  built.osm_relations = std::move(first->relations);
  built.sea = std::move(first->sea);
  built.strips = strips.n();
  finish_built_scene(built, std::move(rest).value(), (*ground)->far);
  return built;
}

}  // namespace berann::bake
