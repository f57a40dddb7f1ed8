// One frame of street label placement (street_labels.hpp): culling, priority, anchors along
// the bent, projected streets, collisions, fades.
#include <berann/view/street_labels.hpp>

#include "view/street_labels_impl.hpp"

namespace berann {

void StreetLabeler::place(const Camera& camera, const panorama::Deformation& bend,
                          std::span<const FeatureAppearance> relevance, StreetLabelFrame& out,
                          std::span<const LabelKeepOut> keep_out) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  const StreetLabelStyle& st = style_;
  out.labels.clear();
  out.glyphs.clear();
  out.quads.clear();
  out.candidates = 0;
  const glm::dvec2 viewport(camera.viewport);
  m.grid_w = std::max(1, int(std::ceil(viewport.x / double(kCellPx))));
  m.grid_h = std::max(1, int(std::ceil(viewport.y / double(kCellPx))));
  m.grid.resize(std::size_t(m.grid_w) * m.grid_h);
  for (auto& cell : m.grid) cell.clear();
  m.boxes.clear();
  m.placed_texts.clear();
  m.candidate_boxes.clear();
  for (const LabelKeepOut& k : keep_out) m.candidate_boxes.push_back({k.min_px, k.max_px});
  m.claim();  // claimed before any label: nothing is placed over them
  // Culling: within max_distance_m on the ground, and not wholly behind the camera.
  const glm::dvec2 eye(camera.position_enu);
  const glm::dvec2 fwd = camera.forward();
  m.order.clear();
  for (std::size_t i = 0; i < m.labels.size(); ++i) {
    Impl::Label& l = m.labels[i];
    const glm::dvec2 nearest = glm::clamp(eye, l.bmin, l.bmax);
    const double ahead = std::max(glm::dot(l.bmin - eye, fwd), glm::dot(l.bmax - eye, fwd));
    const double ahead2 = std::max(glm::dot(glm::dvec2(l.bmin.x, l.bmax.y) - eye, fwd),
                                   glm::dot(glm::dvec2(l.bmax.x, l.bmin.y) - eye, fwd));
    if (!st.enabled || glm::length(nearest - eye) > st.max_distance_m ||
        std::max(ahead, ahead2) <= 0.0) {
      l.placed = false;
      l.alpha = 0.0f;
      continue;
    }
    m.order.push_back(static_cast<std::uint32_t>(i));
  }
  out.candidates = m.order.size();
  const auto rel = [&](const Impl::Label& l) {
    return l.feature_id < relevance.size() ? relevance[l.feature_id].relevance : 0.0f;
  };
  std::sort(m.order.begin(), m.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const Impl::Label& la = m.labels[a];
    const Impl::Label& lb = m.labels[b];
    if (la.placed != lb.placed) return la.placed;
    if (la.rank != lb.rank) return la.rank < lb.rank;
    if (rel(la) != rel(lb)) return rel(la) > rel(lb);
    if (la.length_m != lb.length_m) return la.length_m > lb.length_m;
    return a < b;
  });
  const Projector proj(camera);
  const double max_turn = st.max_turn_deg * M_PI / 180.0;
  const double keep_turn = st.keep_turn_deg * M_PI / 180.0;
  const float step = 1.0f / float(std::max(1, st.fade_frames));
  std::size_t placed = 0;
  for (const std::uint32_t index : m.order) {
    Impl::Label& l = m.labels[index];
    if (placed >= st.max_labels && l.alpha <= 0.0f) {
      l.placed = false;
      continue;
    }
    m.project(l, proj, bend, st.lift_m);
    std::optional<Impl::Window> chosen;
    bool reversed = l.reversed;
    const auto try_window = [&](const Impl::Window& w, std::size_t j) {
      const std::size_t first = m.run_first(j);
      const bool rev = m.reading_reversed(first, l.point_count, w, l.placed && l.reversed);
      m.lay_along(l, w, rev, first, l.point_count, 0.0f, st, nullptr);
      if (m.candidate_boxes.empty()) return false;
      const glm::vec2 centre(m.point_at(j, 0.5 * (w.start_px + w.end_px)));
      if (m.collides(centre, l.text_id, st)) return false;
      chosen = w;
      chosen->segment = j;
      reversed = rev;
      return true;
    };
    if (placed < st.max_labels) {
      // Hysteresis: the anchor of the last frame, while it still fits.
      if (l.placed) {
        if (const auto at = m.screen_at(l, l.anchor_m)) {
          if (auto w = m.window_at(l, at->first, at->second, keep_turn, viewport, st))
            try_window(*w, at->first);
        }
      }
      if (!chosen) {
        // Anchors spread along each projected run, the straightest first, then the nearest
        // to the run's middle.
        m.windows.clear();
        for (std::size_t a = 0; a + 1 < l.point_count; ++a) {
          if (m.run[a] < 0 || (a > 0 && m.run[a - 1] == m.run[a])) continue;
          const double s0 = m.screen_arc[a], s1 = m.run_end_arc(a, l.point_count);
          const double length = s1 - s0;
          const double need = m.text_px(l, st.min_px, st);
          if (length < need) continue;
          const int n = std::clamp(int(length / std::max(need / 3.0, 8.0)), 1, kMaxAnchors);
          for (int k = 0; k < n; ++k) {
            const double s = s0 + (k + 0.5) / n * length;
            const std::size_t j = m.segment_at(a, l.point_count, s);
            if (auto w = m.window_at(l, j, s, max_turn, viewport, st)) {
              w->segment = j;
              w->score = w->turn + 0.25 * std::fabs(s - 0.5 * (s0 + s1)) / length;
              m.windows.push_back(*w);
            }
          }
        }
        std::sort(m.windows.begin(), m.windows.end(),
                  [](const Impl::Window& x, const Impl::Window& y) { return x.score < y.score; });
        for (std::size_t k = 0; k < m.windows.size() && k < std::size_t(kMaxFits) && !chosen; ++k)
          try_window(m.windows[k], m.windows[k].segment);
      }
    }
    PlacedLabel pl;
    pl.label = l.label;
    pl.feature_id = l.feature_id;
    pl.first_glyph = out.glyphs.size();
    if (chosen) {
      l.alpha = std::min(1.0f, l.alpha + step);
      l.placed = true;
      l.anchor_m = chosen->anchor_m;
      l.reversed = reversed;
      const std::size_t first = m.run_first(chosen->segment);
      m.lay_along(l, *chosen, reversed, first, l.point_count, l.alpha, st, &out);
      m.claim();
      m.placed_texts.emplace_back(
          l.text_id,
          glm::vec2(m.point_at(chosen->segment, 0.5 * (chosen->start_px + chosen->end_px))));
      ++placed;
    } else {
      // Fading out where it was, without claiming its boxes; gone once off screen.
      l.placed = false;
      l.alpha = std::max(0.0f, l.alpha - step);
      std::optional<Impl::Window> w;
      if (l.alpha > 0.0f) {
        if (const auto at = m.screen_at(l, l.anchor_m)) {
          w = m.window_at(l, at->first, at->second, M_PI * 64.0, viewport, st);
          if (w) w->segment = at->first;
        }
      }
      if (!w) {
        l.alpha = 0.0f;
        continue;
      }
      m.lay_along(l, *w, l.reversed, m.run_first(w->segment), l.point_count, l.alpha, st, &out);
      pl.placed = false;
    }
    pl.alpha = l.alpha;
    pl.glyph_count = out.glyphs.size() - pl.first_glyph;
    pl.box_min = glm::vec2(1e30f);
    pl.box_max = glm::vec2(-1e30f);
    for (const Box& b : m.candidate_boxes) {
      pl.box_min = glm::min(pl.box_min, b.min + float(st.padding_px));
      pl.box_max = glm::max(pl.box_max, b.max - float(st.padding_px));
    }
    out.labels.push_back(pl);
  }
  out.placement_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace berann
