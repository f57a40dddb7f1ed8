#include <berann/view/street_labels.hpp>

#include "view/street_labels_impl.hpp"

namespace berann {

int road_class_rank(std::string_view kind) {
  const std::string_view base = kind.substr(0, kind.find(':'));
  struct Rank {
    std::string_view prefix;
    int rank;
  };
  static constexpr Rank kRanks[] = {
      {"motorway", 0}, {"trunk", 0},       {"primary", 1},      {"secondary", 2},
      {"tertiary", 3}, {"residential", 4}, {"unclassified", 4}, {"living_street", 5},
      {"service", 5},  {"pedestrian", 6},  {"footway", 6},      {"path", 6},
      {"cycleway", 6}, {"steps", 6},       {"track", 6},
  };
  for (const Rank& r : kRanks)
    if (base.substr(0, r.prefix.size()) == r.prefix) return r.rank;  // "primary_link" too
  return 7;
}

StreetLabeler::StreetLabeler(StreetLabelStyle style)
    : style_(style), impl_(std::make_unique<Impl>()) {}
StreetLabeler::~StreetLabeler() = default;
StreetLabeler::StreetLabeler(StreetLabeler&&) noexcept = default;
StreetLabeler& StreetLabeler::operator=(StreetLabeler&&) noexcept = default;

void StreetLabeler::set_style(const StreetLabelStyle& style) {
  style_ = style;
}
int StreetLabeler::atlas_pixel_size() const {
  return impl_->pixel_size;
}
void StreetLabeler::reset_history() {
  for (Impl::Label& l : impl_->labels) {
    l.placed = false;
    l.alpha = 0.0f;
  }
}

void StreetLabeler::update_heights(const Aabb& box, const HeightFn& street_height) {
  if (!street_height) return;
  for (Impl::Label& l : impl_->labels) {
    if (l.bmax.x < box.min.x || l.bmin.x > box.max.x || l.bmax.y < box.min.y ||
        l.bmin.y > box.max.y)
      continue;
    for (std::size_t i = l.first_point; i < l.first_point + l.point_count; ++i) {
      glm::dvec3& p = impl_->points[i];
      if (p.x >= box.min.x && p.x <= box.max.x && p.y >= box.min.y && p.y <= box.max.y)
        p.z = street_height(glm::dvec2(p));
    }
  }
}

StreetLabelReport StreetLabeler::set_scene(const Scene& scene, const HeightFn& street_height) {
  Impl& m = *impl_;
  m = Impl{};
  report_ = {};
  const GlyphAtlas& atlas = scene.atlas;
  m.glyphs = atlas.glyphs;
  m.atlas_w = std::max(1, atlas.width);
  m.atlas_h = std::max(1, atlas.height);
  m.pixel_size = std::max(1, atlas.pixel_size);
  for (std::size_t i = 0; i < m.glyphs.size(); ++i)
    m.glyph_of.emplace(m.glyphs[i].codepoint, int(i));
  for (const std::uint32_t cp : {kReplacementCodepoint, std::uint32_t('?')}) {
    if (const auto it = m.glyph_of.find(cp); m.replacement < 0 && it != m.glyph_of.end())
      m.replacement = it->second;
  }
  const int replacement = m.replacement;
  if (const auto it = m.glyph_of.find(' '); it != m.glyph_of.end())
    m.blank_advance = m.glyphs[std::size_t(it->second)].advance;
  if (m.glyphs.empty()) return report_;
  std::unordered_map<std::string, std::size_t> text_ids;
  const auto problem = [this](const std::string& what) {
    if (report_.first_problem.empty()) report_.first_problem = what;
  };
  for (std::size_t i = 0; i < scene.labels.size(); ++i) {
    const SceneLabel& src = scene.labels[i];
    Impl::Label l;
    l.label = i;
    l.feature_id = src.feature_id;
    l.first_point = m.points.size();
    bool finite = true;
    for (const glm::dvec2& p : src.polyline_enu) finite = finite && std::isfinite(p.x + p.y);
    double length = 0.0;
    for (std::size_t k = 0; finite && k + 1 < src.polyline_enu.size(); ++k)
      length += glm::length(src.polyline_enu[k + 1] - src.polyline_enu[k]);
    if (src.text.empty() || !finite || src.polyline_enu.size() < 2 || !(length > 1.0)) {
      ++report_.skipped_labels;
      problem("label " + std::to_string(i) + " (\"" + src.text.substr(0, 40) +
              "\"): no text, no length or a non-finite point; skipped");
      continue;
    }
    // The polyline, densified so its bent, projected copy follows the bend.
    double arc = 0.0;
    l.bmin = l.bmax = src.polyline_enu.front();
    for (std::size_t k = 0; k + 1 < src.polyline_enu.size(); ++k) {
      const glm::dvec2 a = src.polyline_enu[k], b = src.polyline_enu[k + 1];
      const double seg = glm::length(b - a);
      const int n = std::max(1, int(std::ceil(seg / style_.densify_m)));
      for (int s = 0; s < n; ++s) {
        const glm::dvec2 p = glm::mix(a, b, double(s) / n);
        m.points.emplace_back(p, street_height(p));
        m.arc_m.push_back(arc + seg * s / n);
      }
      arc += seg;
      l.bmin = glm::min(l.bmin, b);
      l.bmax = glm::max(l.bmax, b);
    }
    const glm::dvec2 last = src.polyline_enu.back();
    m.points.emplace_back(last, street_height(last));
    m.arc_m.push_back(arc);
    l.point_count = m.points.size() - l.first_point;
    l.length_m = arc;
    l.text_id = text_ids.emplace(src.text, text_ids.size()).first->second;
    if (src.feature_id < scene.features.size())
      l.rank = road_class_rank(scene.kind(scene.features[src.feature_id]));
    l.first_glyph = m.glyph_slots.size();
    for (const std::uint32_t cp : decode_utf8(src.text)) {
      int slot = -1;
      if (const auto it = m.glyph_of.find(cp); it != m.glyph_of.end()) {
        slot = it->second;
      } else {
        ++report_.missing_glyphs;
        slot = replacement;
        problem("label " + std::to_string(i) + " (\"" + src.text.substr(0, 40) + "\"): U+" +
                std::to_string(cp) + " is not in the glyph atlas; drawn as " +
                (replacement >= 0 ? "the replacement glyph" : "a blank"));
      }
      m.glyph_slots.push_back(slot);
      l.width_atlas += m.advance_of(slot);
    }
    l.glyph_count = m.glyph_slots.size() - l.first_glyph;
    m.labels.push_back(l);
  }
  // The landmarks' names (lay_straight draws them above the landmarks): counted the same way.
  for (const SceneFeature& f : scene.features) {
    const std::string_view name = scene.name(f);
    if (!f.landmark || name.empty()) continue;
    for (const std::uint32_t cp : decode_utf8(name)) {
      if (m.glyph_of.count(cp) != 0) continue;
      ++report_.missing_glyphs;
      problem("landmark " + std::to_string(f.id) + " (\"" + std::string(name.substr(0, 40)) +
              "\"): U+" + std::to_string(cp) + " is not in the glyph atlas; drawn as " +
              (replacement >= 0 ? "the replacement glyph" : "a blank"));
    }
  }
  report_.labels = m.labels.size();
  return report_;
}

std::size_t StreetLabeler::lay_straight(std::string_view text, glm::vec2 centre_px, float angle_rad,
                                        float size_px, float depth, float alpha,
                                        std::vector<TextQuad>& quads) const {
  const Impl& m = *impl_;
  if (m.glyphs.empty()) return 0;
  const std::vector<std::uint32_t> cps = decode_utf8(text);
  const auto slot_of = [&m](std::uint32_t cp) { return m.slot_of(cp); };
  double width = 0.0;
  for (const std::uint32_t cp : cps) width += double(m.advance_of(slot_of(cp)));
  const double k = double(size_px) / m.pixel_size;
  const glm::dvec2 t(std::cos(angle_rad), std::sin(angle_rad));
  double pen = -0.5 * width;
  std::size_t n = 0;
  for (const std::uint32_t cp : cps) {
    const int slot = slot_of(cp);
    const double adv = m.advance_of(slot);
    pen += adv;
    if (!m.inked(slot)) continue;
    TextQuad q = m.glyph_quad(m.glyphs[std::size_t(slot)], pen - adv, glm::dvec2(centre_px), t, k);
    q.depth = depth;
    q.alpha = alpha;
    quads.push_back(q);
    ++n;
  }
  return n;
}

}  // namespace berann
