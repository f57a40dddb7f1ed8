// The bend-aware tessellation budget. A chord of length a on a bend of radius R = 1/kappa
// sags by about a^2 kappa / 8. At arc length u along a preset's bend the curve has curvature
// kappa(u) and lies at least d = s + u ahead of the camera, where one pixel covers
// vfov_rad / height_px radians, so a sag under sag_px pixels there allows
//   tolerance(u) = sag_px * vfov_rad / height_px * d,   edge(u) = sqrt(8 tolerance(u) / kappa(u)).
// max_edge_m is the smallest edge(u) over every shipped preset (0.5 px at 1280x720 with the
// default camera's 50 deg vfov); tolerance_m is the sag allowed where that minimum is reached.
// Edges are split only where they are longer than max_edge_m (ring densification, Steiner
// points, ribbon steps). Derivation and numbers: docs/scene_pack.md, "Tessellation tolerance".
// A level of abstraction the stylization zones draw only from some distance on (G1, G2) needs
// the budget only there: the same minimum over the bend beyond the nearest distance any
// shipped preset's zone (with its blend) starts it at, where the allowed sag is larger.
#pragma once

#include <string>
#include <vector>

#include <berann/core/result.hpp>

namespace berann::bake {

struct ViewBudget {
  double vertical_fov_deg = 50.0;  // render/camera.hpp default
  int height_px = 720;
  double max_sag_px = 0.5;
};

struct TessellationBudget {
  double curvature_per_m = 0.0;     // tightest shipped bend
  double nearest_bend_m = 0.0;      // smallest preset start distance s
  double tolerance_m = 0.0;         // allowed chord sag where max_edge_m is decided
  double binding_distance_m = 0.0;  // distance ahead where that is
  double max_edge_m = 0.0;          // longest edge the bend allows (0: no splitting needed)
  double quantization_m = 0.0;      // position quantization step budget: the sag allowed at s
  // The zoned LoAs past the first: drawn nowhere nearer than nearest_m ahead, so their edges
  // may grow to max_edge_m (>= the global one; 0: no bend beyond nearest_m, no splitting).
  struct LoaEdge {
    std::string loa;
    double nearest_m = 0.0;
    double max_edge_m = 0.0;
  };
  std::vector<LoaEdge> loa_edges;
  // The budget of one LoA: its entry above, else the global max_edge_m.
  double max_edge_for(const std::string& loa) const;
};

double sag_m(double chord_m, double curvature_per_m);
// From preset files (routes/presets/*.json); an unreadable file is an error naming it.
Result<TessellationBudget> tessellation_budget_from_presets(const std::vector<std::string>& files,
                                                            const ViewBudget& view = {});

}  // namespace berann::bake
