// What the parts of the view suite share. The scenes and drives (bench_view_scenes.cpp): scene
// packs baked in-process from the synthetic default city and from the shared real data,
// drives along their real streets (chains of the baked street-label centrelines, in WGS84 for
// NavigationView::set_route), and the vehicle placed on a drive (a tracking, route-matched
// PoseEstimate). The measurements: what the panorama gains (bench_view.cpp), the frame cost
// and the view-angle policy over the default drive (bench_view_speed.cpp).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include <berann/core/result.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/pose/pose_session.hpp>
#include <berann/render/gpu_device.hpp>
#include <berann/scene/scene.hpp>
#include <berann/view/navigation_view.hpp>
#include <berann/view/relevance.hpp>
#include <berann/view/view_policy.hpp>
#include "bench_output.hpp"

namespace berann::bench {

// A real file of ../shared/data (BERANN_SHARED_DATA overrides the folder); empty when absent.
std::string shared_data_file(const std::string& relative);

struct ViewDrive {
  std::string name;  // the streets driven, "Avenue A / Rue B"
  Route route;       // WGS84, in travel order
  double length_m = 0.0;
};

// A WGS84 box a town's drives must lie in.
struct GeoBox {
  double lat_min = -90.0, lat_max = 90.0, lon_min = -180.0, lon_max = 180.0;
};

struct ViewCity {
  std::string name;  // "default", "monaco_2023", "beausoleil_2016", ...
  std::string pack_dir;
  std::vector<ViewDrive> drives;  // empty: street_drives() in `box` once the pack is loaded
  GeoBox box;
  std::size_t features = 0;  // filled once loaded
};

// The synthetic default city (routes/default: 3000 buildings, its DEM, its route, a 2 km
// corridor) baked under work_dir; its one drive is the city's route.
// `glyphs`: with the SDF glyph atlas (the labels suite draws street names).
Result<ViewCity> bake_default_city(const std::string& work_dir, bool glyphs = false);

// What the frame-loop suites (soak, pacing) start from: an EGL surfaceless device, the default
// city baked under work_dir (emptied first) (with its glyphs when `labels`), and view options with
// the shipped presets, view-angle policy and relevance style (and label style when `labels`).
struct FrameLoopSetup {
  std::unique_ptr<GpuDevice> device;
  ViewCity city;
  ViewOptions options;
};
Result<FrameLoopSetup> frame_loop_setup(const std::string& work_dir, bool labels);

// An OSM extract (with the DEM when given) baked whole into out_dir.
Result<std::string> bake_osm_pack(const std::string& osm_path, const std::string& dem_path,
                                  const std::string& out_dir, bool glyphs = false);

// Up to `count` drives along the drivable named streets of `scene` inside `box`: the street
// label polylines of one name chained end to end (no turn sharper than 75 degrees), the
// longest first, continued into crossing streets (the straightest way on) until
// `min_length_m`; disjoint, and one per street name (not both carriageways of an avenue).
// Tunnels, service roads, paths and rail are left out.
std::vector<ViewDrive> street_drives(const Scene& scene, const GeoBox& box, std::size_t count,
                                     double min_length_m);

// The vehicle at `s_m` along `line` (clamped): tracking, route-matched, heading along the
// route (its direction over +-10 m), at `speed_mps`.
PoseEstimate pose_on_route(const RoutePolyline& line, double s_m, double speed_mps, double t_s);

// The shipped presets and policy the suite runs with, and the device it renders on.
struct ViewSuite {
  const BenchContext* context = nullptr;
  GpuDevice* device = nullptr;
  std::vector<panorama::PresetSet> preset_sets;  // degressive, progressive, view_angle_table
  const panorama::PresetSet* table = nullptr;    // view_angle_table
  // The view-angle table once more with the shipped relevance style (routes/styles/):
  // what lowering and fading the buildings in the way does to the route's visibility.
  std::size_t relevance_set = static_cast<std::size_t>(-1);
  std::optional<RelevanceStyle> relevance;
  ViewAnglePolicyConfig policy;
  std::string work_dir;
};

// The view's own CPU time per frame, on one city, with the policy (from the gain part).
struct ViewCpuSamples {
  std::string city;
  std::size_t features = 0;
  std::vector<double> view_cpu_ms;
};

// view_speed.csv/.png: (a) full view (metrics off, and on) vs the bare renderer on the
// default city, interleaved; (b) view_cpu_ms per city from `cpu`.
int view_speed(const ViewSuite& suite, const ViewCity& default_city,
               const std::vector<ViewCpuSamples>& cpu);
// view_policy.csv/.png: the default drive (berann-sim's synthesis) replayed through the view
// with the policy: alpha, mode and speed over time.
int view_policy(const ViewSuite& suite, const ViewCity& default_city);
// view_bound.csv/.png: what a bend alone can give the route at the same camera, on the CPU
// (bench_view_bound.cpp).
int view_bound(const ViewSuite& suite);

}  // namespace berann::bench
