target_sources(${BERANN_MODULE_TARGET} PRIVATE
  view/route_overlay.cpp
  view/navigation_view.cpp
  view/view_metrics.cpp
  view/follow_camera.cpp
  view/view_policy.cpp
  view/relevance.cpp
  view/relevance_occluders.cpp
  view/relevance_style.cpp
  view/day_night.cpp
  view/zone_cells.cpp
  view/scene_tiles.cpp
  view/map_style.cpp
  view/json_sections.cpp
  view/label_style.cpp
  view/street_labels.cpp
  view/landmark_scaling.cpp
)
