// StreetLabeler's state (private to the runtime): the labels densified at set_scene, the
// glyph metrics and the per-frame scratch of the placement, shared by street_labels.cpp (the
// scene, the glyph layout) and street_label_placement.cpp (one frame's placement).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include <glm/geometric.hpp>

#include <berann/core/utf8.hpp>
#include <berann/view/street_labels.hpp>

namespace berann {
namespace street_label_detail {

using Clock = std::chrono::steady_clock;
constexpr float kBlank = -1.0f;          // a glyph slot with no quad (a space, an unknown blank)
constexpr float kCellPx = 64.0f;         // the collision grid
constexpr int kMaxAnchors = 24;          // anchors tried along one label per frame
constexpr int kMaxFits = 6;              // of which tested against the boxes placed
constexpr double kBaselineShift = 0.36;  // the caps' middle on the centreline, of pixel_size

struct Box {
  glm::vec2 min, max;
  bool meets(const Box& o) const {
    return min.x < o.max.x && o.min.x < max.x && min.y < o.max.y && o.min.y < max.y;
  }
};

inline double angle_between(glm::dvec2 a, glm::dvec2 b) {
  return std::fabs(std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y));
}

}  // namespace street_label_detail
using namespace street_label_detail;  // the two sources above share these

struct StreetLabeler::Impl {
  struct Label {
    std::size_t label = 0;
    std::uint32_t feature_id = 0;
    std::size_t text_id = 0;  // equal texts share it (the repeat distance)
    int rank = 7;
    std::size_t first_glyph = 0, glyph_count = 0;  // into glyph_slots
    float width_atlas = 0.0f;                      // the advances' sum, atlas pixels
    std::size_t first_point = 0, point_count = 0;  // into points / arc_m
    double length_m = 0.0;
    glm::dvec2 bmin{0.0}, bmax{0.0};
    // History: what the last frame did with it.
    bool placed = false;
    float alpha = 0.0f;
    double anchor_m = 0.0;  // the text's middle, metres along the polyline
    bool reversed = false;
  };
  struct Window {                         // a candidate stretch of the projected polyline
    double start_px = 0.0, end_px = 0.0;  // screen arc
    double anchor_m = 0.0;
    double size_px = 0.0;
    double turn = 0.0;
    double score = 0.0;
    std::size_t segment = 0;  // where the anchor is
  };

  std::vector<Label> labels;
  std::vector<int> glyph_slots;  // atlas glyph index, or -1 for a blank
  std::vector<glm::dvec3> points;
  std::vector<double> arc_m;
  std::vector<GlyphInfo> glyphs;
  int atlas_w = 1, atlas_h = 1, pixel_size = 32;
  float blank_advance = 8.0f;
  std::unordered_map<std::uint32_t, int> glyph_of;
  int replacement = -1;  // U+FFFD, else '?', else none (a blank)
  int slot_of(std::uint32_t cp) const {
    const auto it = glyph_of.find(cp);
    return it != glyph_of.end() ? it->second : replacement;
  }

  // Per frame scratch.
  std::vector<std::uint32_t> order;
  std::vector<glm::dvec3> screen;  // px x, y, window depth
  std::vector<double> screen_arc;
  std::vector<int> run;  // contiguous projected runs; -1: not projected
  std::vector<Window> windows;
  std::vector<Box> boxes, candidate_boxes;
  std::vector<std::vector<std::uint32_t>> grid;
  int grid_w = 0, grid_h = 0;
  std::vector<std::pair<std::size_t, glm::vec2>> placed_texts;

  // The quad of glyph `gi` whose pen position is `pen_x` (atlas pixels along the baseline from
  // `origin`), the baseline along unit `t` on screen, scaled by `k` screen px per atlas px.
  TextQuad glyph_quad(const GlyphInfo& gi, double pen_x, glm::dvec2 origin, glm::dvec2 t,
                      double k) const {
    const glm::dvec2 up(t.y, -t.x);  // screen y runs down
    const double x0 = pen_x + double(gi.bearing_x), x1 = x0 + gi.width;
    const double y1 = double(gi.bearing_y) - kBaselineShift * pixel_size, y0 = y1 - gi.height;
    const glm::dvec2 local[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    TextQuad q;
    for (int i = 0; i < 4; ++i)
      q.corner_px[i] = glm::vec2(origin + k * (local[i].x * t + local[i].y * up));
    q.uv_min = {float(gi.x) / atlas_w, float(gi.y) / atlas_h};
    q.uv_max = {float(gi.x + gi.width) / atlas_w, float(gi.y + gi.height) / atlas_h};
    return q;
  }

  // Whether the slot draws anything (a space has no bitmap).
  bool inked(int slot) const {
    return slot >= 0 && glyphs[std::size_t(slot)].width > 0 && glyphs[std::size_t(slot)].height > 0;
  }
  float advance_of(int slot) const {
    return slot >= 0 ? glyphs[std::size_t(slot)].advance : blank_advance;
  }

  // Projects the label's points; screen_arc accumulates only within a run.
  void project(const Label& l, const Projector& proj, const panorama::Deformation& bend,
               double lift_m) {
    screen.resize(l.point_count);
    screen_arc.resize(l.point_count);
    run.resize(l.point_count);
    int current = -1, runs = 0;
    for (std::size_t i = 0; i < l.point_count; ++i) {
      const glm::dvec3& at = points[l.first_point + i];
      // A point whose ground is not read yet (NaN) breaks the run, as one behind the eye does.
      const glm::dvec3 bent = std::isfinite(at.z) ? bend.point(at) : at;
      const std::optional<glm::dvec3> p = std::isfinite(at.z) ? proj.project(bent) : std::nullopt;
      if (!p) {
        run[i] = current = -1;
        continue;
      }
      // The depth is taken lift_m nearer the eye than the street, so the street itself
      // never hides its name while what stands in front does.
      const glm::dvec3 to_eye = proj.eye_enu - bent;
      const double dist = glm::length(to_eye);
      const glm::dvec3 lifted = dist > lift_m ? bent + to_eye * (lift_m / dist) : bent;
      const std::optional<glm::dvec3> q = proj.project(lifted);
      screen[i] = {p->x, p->y, q ? q->z : p->z};
      if (current < 0) {
        current = runs++;
        screen_arc[i] = 0.0;
      } else {
        screen_arc[i] =
            screen_arc[i - 1] + glm::length(glm::dvec2(screen[i]) - glm::dvec2(screen[i - 1]));
      }
      run[i] = current;
    }
  }

  // The segment of the projected polyline at screen arc s within the run of point `from`.
  std::size_t segment_at(std::size_t from, std::size_t count, double s) const {
    std::size_t j = from;
    while (j + 2 < count && run[j + 2] == run[from] && screen_arc[j + 1] < s) ++j;
    return j;
  }
  glm::dvec2 point_at(std::size_t j, double s) const {
    const double len = screen_arc[j + 1] - screen_arc[j];
    const double t = len > 0.0 ? std::clamp((s - screen_arc[j]) / len, 0.0, 1.0) : 0.0;
    return glm::mix(glm::dvec2(screen[j]), glm::dvec2(screen[j + 1]), t);
  }

  // Whether the window [s0, s1] of the run starting at `first` fits on screen, and how much
  // its baseline turns.
  bool measure(std::size_t first, std::size_t count, double s0, double s1, glm::dvec2 viewport,
               double margin, double& turn) const {
    turn = 0.0;
    glm::dvec2 prev_dir{0.0};
    for (std::size_t j = segment_at(first, count, s0); j + 1 < count && run[j + 1] == run[first];
         ++j) {
      if (screen_arc[j] > s1) break;
      const glm::dvec2 a = screen[j], b = screen[j + 1];
      for (const glm::dvec2& p : {a, b})
        if (p.x < margin || p.y < margin || p.x > viewport.x - margin || p.y > viewport.y - margin)
          return false;
      const glm::dvec2 d = b - a;
      if (glm::dot(d, d) < 1e-6) continue;
      if (prev_dir != glm::dvec2(0.0)) turn += angle_between(prev_dir, d);
      prev_dir = d;
    }
    return true;
  }

  // World metres along the polyline at screen arc s.
  double metres_at(const Label& l, std::size_t j, double s) const {
    const double len = screen_arc[j + 1] - screen_arc[j];
    const double t = len > 0.0 ? std::clamp((s - screen_arc[j]) / len, 0.0, 1.0) : 0.0;
    const std::size_t p = l.first_point + j;
    return arc_m[p] + t * (arc_m[p + 1] - arc_m[p]);
  }
  // Screen arc at world metres m (the anchor kept from the last frame); nullopt where that
  // part is not projected.
  std::optional<std::pair<std::size_t, double>> screen_at(const Label& l, double m) const {
    for (std::size_t j = 0; j + 1 < l.point_count; ++j) {
      const std::size_t p = l.first_point + j;
      if (m > arc_m[p + 1] && j + 2 < l.point_count) continue;
      if (run[j] < 0 || run[j + 1] != run[j]) return std::nullopt;
      const double seg = arc_m[p + 1] - arc_m[p];
      const double t = seg > 0.0 ? std::clamp((m - arc_m[p]) / seg, 0.0, 1.0) : 0.0;
      return std::pair{j, screen_arc[j] + t * (screen_arc[j + 1] - screen_arc[j])};
    }
    return std::nullopt;
  }
  std::size_t run_first(std::size_t j) const {
    while (j > 0 && run[j - 1] == run[j]) --j;
    return j;
  }
  double run_end_arc(std::size_t j, std::size_t count) const {
    while (j + 1 < count && run[j + 1] == run[j]) ++j;
    return screen_arc[j];
  }

  // The text size where the label's anchor is: text_height_m on the street, clamped.
  double size_at(const Label& l, std::size_t j, const StreetLabelStyle& st) const {
    const std::size_t p = l.first_point + j;
    const double m = arc_m[p + 1] - arc_m[p];
    const double px = screen_arc[j + 1] - screen_arc[j];
    const double px_per_m = m > 0.0 ? px / m : 0.0;
    return std::clamp(st.text_height_m * px_per_m, st.min_px, st.max_px);
  }
  double text_px(const Label& l, double size_px, const StreetLabelStyle& st) const {
    return double(l.width_atlas) * size_px / pixel_size + 2.0 * st.padding_px;
  }

  // The glyph quads of `l` laid along [w.start_px, w.end_px]; appends boxes to
  // candidate_boxes and glyphs/quads to `out` (only when `emit`).
  void lay_along(const Label& l, const Window& w, bool reversed, std::size_t first,
                 std::size_t count, float alpha, const StreetLabelStyle& st,
                 StreetLabelFrame* out) {
    candidate_boxes.clear();
    const double k = w.size_px / pixel_size;
    double pen = 0.0;
    for (std::size_t g = 0; g < l.glyph_count; ++g) {
      const int slot = glyph_slots[l.first_glyph + g];
      const double adv = advance_of(slot);
      const double c = pen + 0.5 * adv;
      pen += adv;
      if (!inked(slot)) continue;
      const double s =
          reversed ? w.end_px - st.padding_px - c * k : w.start_px + st.padding_px + c * k;
      const std::size_t j = segment_at(first, count, s);
      const glm::dvec2 at = point_at(j, s);
      glm::dvec2 t = glm::dvec2(screen[j + 1]) - glm::dvec2(screen[j]);
      const double tl = glm::length(t);
      t = tl > 0.0 ? t / tl : glm::dvec2(1.0, 0.0);
      if (reversed) t = -t;
      TextQuad q = glyph_quad(glyphs[std::size_t(slot)], -0.5 * adv, at, t, k);
      Box b{glm::vec2(1e30f), glm::vec2(-1e30f)};
      for (const glm::vec2& corner : q.corner_px) {
        b.min = glm::min(b.min, corner);
        b.max = glm::max(b.max, corner);
      }
      const float pad = float(st.padding_px);
      candidate_boxes.push_back({b.min - pad, b.max + pad});
      if (out == nullptr) continue;
      const double seg = screen_arc[j + 1] - screen_arc[j];
      const double f = seg > 0.0 ? std::clamp((s - screen_arc[j]) / seg, 0.0, 1.0) : 0.0;
      q.depth = float(screen[j].z + f * (screen[j + 1].z - screen[j].z));
      q.alpha = alpha;
      out->quads.push_back(q);
      out->glyphs.push_back({glm::vec2(at), float(std::atan2(t.y, t.x)), float(w.size_px)});
    }
  }

  bool collides(const glm::vec2& centre, std::size_t text_id, const StreetLabelStyle& st) const {
    for (const auto& [id, c] : placed_texts)
      if (id == text_id && double(glm::length(c - centre)) < st.repeat_px) return true;
    for (const Box& b : candidate_boxes) {
      bool hit = false;
      for_cells(grid, grid_w, grid_h, b, [&](const std::vector<std::uint32_t>& cell) {
        for (std::uint32_t i : cell) hit = hit || boxes[i].meets(b);
      });
      if (hit) return true;
    }
    return false;
  }
  // Calls f(cell) for every grid cell the box touches.
  template <typename Grid, typename F>
  static void for_cells(Grid& grid, int grid_w, int grid_h, const Box& b, F f) {
    const int x0 = std::clamp(int(b.min.x / kCellPx), 0, grid_w - 1);
    const int x1 = std::clamp(int(b.max.x / kCellPx), 0, grid_w - 1);
    const int y0 = std::clamp(int(b.min.y / kCellPx), 0, grid_h - 1);
    const int y1 = std::clamp(int(b.max.y / kCellPx), 0, grid_h - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) f(grid[std::size_t(y) * grid_w + x]);
  }
  void claim() {
    for (const Box& b : candidate_boxes) {
      const auto index = static_cast<std::uint32_t>(boxes.size());
      boxes.push_back(b);
      for_cells(grid, grid_w, grid_h, b,
                [&](std::vector<std::uint32_t>& cell) { cell.push_back(index); });
    }
  }

  // The reading direction: left to right, with a 15 degree hysteresis around vertical.
  bool reading_reversed(std::size_t first, std::size_t count, const Window& w,
                        bool was_reversed) const {
    const glm::dvec2 a = point_at(segment_at(first, count, w.start_px), w.start_px);
    const glm::dvec2 b = point_at(segment_at(first, count, w.end_px), w.end_px);
    const glm::dvec2 d = b - a;
    const double len = glm::length(d);
    const double keep = 0.26 * len;  // sin 15 degrees
    return was_reversed ? d.x < keep : d.x < -keep;
  }

  // The window of text length around screen arc s in the run of segment j.
  std::optional<Window> window_at(const Label& l, std::size_t j, double s, double max_turn,
                                  glm::dvec2 viewport, const StreetLabelStyle& st) const {
    Window w;
    w.size_px = size_at(l, j, st);
    const double len = text_px(l, w.size_px, st);
    const std::size_t first = run_first(j);
    w.start_px = s - 0.5 * len;
    w.end_px = s + 0.5 * len;
    if (w.start_px < screen_arc[first] || w.end_px > run_end_arc(j, l.point_count))
      return std::nullopt;
    if (!measure(first, l.point_count, w.start_px, w.end_px, viewport, 0.5 * w.size_px, w.turn))
      return std::nullopt;
    if (w.turn > max_turn) return std::nullopt;
    w.anchor_m = metres_at(l, j, s);
    return w;
  }
};

}  // namespace berann
