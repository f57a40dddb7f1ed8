/// @file
/// NavigationView: the one facade a host (a car HMI, a phone app, berann-nav, the benchmarks,
/// the GL tests) embeds. The host owns the loop, the clock and the surface:
/// @code
///   auto view = NavigationView::create(device, options);      // on a current GpuDevice
///   view->load_scene_pack("pack");                             // or load_procedural_city(seed)
///   view->set_route(route);                                    // optional
///   each frame:  view->set_pose(session.advance_to(t));        // replay or live PoseSession
///                auto stats = view->render_frame(t);           // pose -> camera -> policy ->
///                view->present();                              //  presets -> draw list -> passes
///   on a tap:    view->pick(x, y);
/// @endcode
/// Inside render_frame: follow camera (look-ahead, damping) from the displayed pose, the
/// view-angle policy (speed, next manoeuvre, view button; or the host's override), the preset
/// interpolated at that angle, the route overlay (ribbon, manoeuvre, vehicle) built with the
/// CPU twin of the bend, then the renderer's passes; optionally the frame metrics read from
/// the G-buffer (route pixels visible, sky share, landmarks visible). Nothing sleeps, nothing
/// reads devices or files after loading. No GL, EGL or platform type in this header.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <berann/core/angle.hpp>
#include <berann/core/result.hpp>
#include <berann/geo/local_frame.hpp>
#include <berann/geo/route_file.hpp>
#include <berann/panorama/preset.hpp>
#include <berann/pose/pose_session.hpp>
#include <berann/render/bend_mode.hpp>
#include <berann/render/camera.hpp>
#include <berann/render/gpu_device.hpp>
#include <berann/render/image.hpp>
#include <berann/render/renderer.hpp>
#include <berann/scene/feature_class.hpp>
#include <berann/scene/scene_pack.hpp>
#include <berann/view/day_night.hpp>
#include <berann/view/follow_camera.hpp>
#include <berann/view/label_style.hpp>
#include <berann/view/landmark_scaling.hpp>
#include <berann/view/map_style.hpp>
#include <berann/view/relevance.hpp>
#include <berann/view/route_overlay.hpp>
#include <berann/view/street_labels.hpp>
#include <berann/view/tile_streamer.hpp>
#include <berann/view/view_policy.hpp>

namespace berann {

struct ViewOptions {
  glm::ivec2 size{1280, 720};
  int lut_resolution = 256;
  BendMode mode = BendMode::lut;   ///< off: plain perspective at the same camera
  bool measure_gpu_time = false;   ///< glFinish per frame for FrameStats::gpu_ms
  float route_xray_alpha = 0.45f;  ///< the route and vehicle through what hides them (0: off)
  bool metrics = true;             ///< read the G-buffer's ids back for ViewMetrics (~1 ms)
  panorama::PresetSet presets;     ///< required: load_preset_set(...)
  ViewAnglePolicyConfig policy;    ///< the view-angle policy (routes/presets/view_policy.json)
  FollowParams camera;
  RouteOverlayStyle route_style;
  /// Relevance styles (routes/styles/relevance.json): absent, every feature is drawn as baked.
  std::optional<RelevanceStyle> relevance;
  DayNightConfig day_night;  ///< the palette fade and the sun's thresholds
  /// The map style (routes/styles/map.json): kind colours, edges, patterns, the far zones'
  /// flattening. Absent: the feature-class colours and outlines only.
  std::optional<MapStyle> map_style;
  /// Street labels and adaptive landmarks (routes/styles/labels.json): absent, neither.
  std::optional<LabelStyle> labels;
  /// A tap picks the nearest building, landmark or marker within this many pixels
  /// (touch_pick.hpp; the phone profile: 7 mm at its density); 0: the tapped pixel only.
  double pick_radius_px = 0.0;
  /// Battery: render_frame draws nothing when nothing it would show changed since the last
  /// frame drawn (frame_change.hpp: camera, vehicle, route progress, palette blend, a label
  /// fading, a scene/route/region/override change); the frame is counted as skipped.
  bool skip_unchanged_frames = false;
  /// Scene packs stream their tiles (tile_streamer.hpp): memory budgets, the near radius, the
  /// look-ahead, the LoA choice (the stylization zones' where they are on), synchronous for
  /// stills.
  TileStreamingOptions tiles;
};

/// What the panorama gains, per frame, read from the final G-buffer.
struct ViewMetrics {
  std::size_t route_visible_px = 0;  ///< pixels of the route ribbon of the next 2 km, unoccluded
  double sky_share = 0.0;            ///< share of pixels where nothing was drawn
  std::size_t landmarks_visible = 0;
  std::size_t features_visible = 0;
};

/// What the view refused or rebased since it was created (docs/stability.md has the table).
struct ViewFaultCounts {
  std::uint64_t non_finite = 0;  ///< a NaN/inf given to a setter or render_frame: refused,
                                 ///< the last good value kept
  std::uint64_t route_points_dropped = 0;  ///< set_route points with non-finite or out-of-range
                                           ///< coordinates: dropped, the rest kept
  std::uint64_t clock_back = 0;   ///< render_frame earlier than the frame before: the camera snaps
  std::uint64_t clock_jumps = 0;  ///< later by more than kClockJumpS: the camera snaps
  std::uint64_t present_failed = 0;  ///< present() errors (a lost surface): the next frame draws
  static constexpr double kClockJumpS = 5.0;
};

/// Frames drawn and skipped (ViewOptions::skip_unchanged_frames) since the view was created.
struct ViewFrameCounts {
  std::uint64_t drawn = 0;
  std::uint64_t skipped = 0;
};

struct ViewFrameStats {
  FrameStats render;  ///< the renderer's passes
  /// camera, policy, relevance, overlay, labels: the view's own CPU work; the tile
  /// streamer's (its reads and uploads, the ground under the car's included) is
  /// tiles.update_ms, not counted here
  double view_cpu_ms = 0.0;
  double relevance_ms = 0.0;  ///< of which relevance
  double bend_ms = 0.0;       ///< ... the preset interpolation and the curve rebuild
  double overlay_ms = 0.0;    ///< ... the route overlay
  double labels_ms = 0.0;     ///< ... street label placement and landmark scaling
  std::size_t labels_placed = 0;
  std::size_t label_glyphs = 0;  ///< glyph quads of labels and landmark names
  std::size_t occluders = 0;     ///< features with an occluder weight > 0
  Degrees view_angle{0.0};       ///< alpha used for this frame
  ViewMode view_mode = ViewMode::automatic;
  Camera camera;
  std::string_view pose_status;  ///< "no_fix", "tracking", ... "+matched"; valid until the next
                                 ///< render_frame (no allocation per frame)
  double speed_mps = 0.0;
  double route_progress_m = 0.0;
  ViewMetrics metrics;             ///< zero unless ViewOptions::metrics
  int zones = 0;                   ///< stylization zones this frame (0: one LoA everywhere)
  std::size_t tiles_uploaded = 0;  ///< scene tiles on the GPU (LoA tiles arrive with their zone)
  double night = 0.0;              ///< the palette's blend, 0 day .. 1 night
  DayNightSource night_source = DayNightSource::none;
  ViewFaultCounts faults;  ///< cumulative
  /// False: nothing visible changed, the frame was not drawn (the renderer's stats are zero,
  /// present() shows nothing new, pick() answers for the last frame drawn).
  bool drawn = true;
  ViewFrameCounts frames;  ///< cumulative
  TileStats tiles;         ///< the scene pack's streaming (zero for the procedural city)
};

struct PickResult {
  bool hit = false;              ///< false: sky or outside the viewport
  std::uint32_t feature_id = 0;  ///< a scene feature id, or an overlay id (route_overlay.hpp)
  FeatureClass feature_class = FeatureClass::none;
  std::string kind;
  std::string name;
  glm::dvec3 position_enu{0.0};            ///< the undeformed surface point drawn at the pixel
  std::optional<GeoPoint> position_wgs84;  ///< where the scene has a geographic origin
};

class NavigationView {
 public:
  static Result<std::unique_ptr<NavigationView>> create(GpuDevice& device,
                                                        const ViewOptions& options);
  ~NavigationView();
  NavigationView(const NavigationView&) = delete;
  NavigationView& operator=(const NavigationView&) = delete;

  /// Opens a scene pack: reads its index (features, labels, the tile list) and from then on
  /// streams its tiles (ViewOptions::tiles): the base layer everywhere the view reaches and
  /// the buildings' LoAs. `loa` empty: the presets' stylization zones choose the LoA by
  /// distance; presets without zones, the pack's first LoA near the car and its coarsest far
  /// away. A LoA name: that LoA near, the coarsest far. The tiles near the car are read before
  /// the first frame draws. Tiles that fail are warned about, counted in ViewFrameStats::tiles
  /// and drawn without (`report` stays empty: nothing is decoded at load). Replaces any scene.
  Status load_scene_pack(const std::string& dir, const std::string& loa = "",
                         LoadReport* report = nullptr);
  /// The same with the pack's index already read by load_scene_index(dir) — CPU work and
  /// file reads only, so a host can read it on another thread while the display and the view
  /// come up (berann-nav does).
  /// `prefetched`: its near tiles decoded already (prefetch_near_tiles with this index, at
  /// where the car will start; tile_streamer.hpp), so that the first frame reads nothing.
  Status load_scene_pack(const std::string& dir, Scene index, const std::string& loa = "",
                         PrefetchedTiles prefetched = {});
  /// The procedural test city (seeded); it has no geographic origin.
  void load_procedural_city(std::uint64_t seed);
  const Scene& scene() const;
  std::optional<GeoPoint> origin() const;  ///< the scene's ENU origin (none: procedural)
  /// The camera start where the scene's features are (not the middle of its bounds, which a
  /// real extract may put far into water): the building centroid nearest to the median of
  /// them all (so a few buildings spread over kilometres still start at one), else the median
  /// of all features, else the bounds' centre; looking north. Its height is the ground's where
  /// the base tiles there are resident, else the scene's lowest (nothing is read for it).
  glm::dvec3 suggested_start_enu() const;
  /// The ground (terrain, else the scene's lowest height) at a point; reads the base tiles
  /// within TileChoiceOptions::near_radius_m of it when they are not resident.
  double ground_height_at(const glm::dvec2& xy_enu) const;

  /// The route to highlight, in WGS84. Errors: fewer than 2 distinct points, no scene origin
  /// to place it, or no point of it within the scene's bounds (a route for another city).
  Status set_route(const Route& route);
  void clear_route();
  const RoutePolyline* route() const;
  /// Regions of interest (destination, POIs) that raise the relevance of what lies in them.
  void set_regions_of_interest(std::vector<RegionOfInterest> regions);
  /// The relevance values of the last frame, by feature id (empty without a style).
  const std::vector<FeatureAppearance>& relevance() const;

  /// The displayed pose of this frame (DriveReplay::pose() or PoseSession::advance_to).
  /// Every setter refuses a non-finite value (counted in ViewFaultCounts, the last good value
  /// kept); set_route drops such points and keeps the rest.
  void set_pose(const PoseEstimate& pose);
  /// A pose without a fix: the camera target on the ground at `target_enu`, heading
  /// `compass_rad` (the straight demo paths).
  void set_target(const glm::dvec3& target_enu, double compass_rad, double speed_mps);
  /// A fixed view angle (command line --view-angle / --sweep) instead of the policy.
  void set_view_angle_override(std::optional<Degrees> alpha);

  /// Day and night (day_night.hpp): the host's setting (none: automatic), the light sensor
  /// (GPIO day_night line; PoseEstimate::night), the UTC time at the next frame (the sun, where
  /// the scene has a geographic origin). The palette fades over DayNightConfig::fade_s.
  void set_night_override(std::optional<bool> night);
  void set_light_sensor(bool night);
  void set_utc_time(double utc_s);

  Result<ViewFrameStats> render_frame(double t_s);
  /// The feature and the undeformed position under pixel (x, y) (top-left origin) of the last
  /// frame drawn; with ViewOptions::pick_radius_px, of the nearest pick target within reach
  /// of it (a building, landmark, railway, the vehicle, a marker), else of the pixel itself.
  /// Outside the viewport or on the sky: hit = false.
  PickResult pick(int x, int y) const;
  /// Shows the last frame drawn on the device's surface; after a skipped frame, nothing.
  Status present();
  Image read_color() const;
  std::vector<std::uint32_t> read_feature_ids() const;
  Renderer& renderer();
  const panorama::Deformation& deformation() const;
  /// The street labels and landmark scales of the last frame (empty without ViewOptions::labels).
  const StreetLabelFrame& street_labels() const;
  const std::vector<LandmarkScale>& landmarks() const;

 private:
  struct Impl;
  explicit NavigationView(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Where suggested_start_enu() will put the camera in a scene (its ground point), from the
/// index alone: a host can prefetch the tiles there before the view exists.
glm::dvec2 suggested_start_of(const Scene& scene);

}  // namespace berann
