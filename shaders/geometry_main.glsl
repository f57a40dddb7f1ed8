// The body of the geometry fragment shaders (geometry.frag, geometry_zoned.frag): lit class
// or kind colour with the map style's patterns (tree signatures on green, slope hachures on
// terrain), lit fully in the near zone and flatter in the far ones (iconic near, symbolic
// far), faded by relevance; the feature id; and in the colour's alpha the class (high 4 bits)
// and a facet code of the normal (low 4 bits) for the composite's shore lines and creases. With BERANN_ZONES (stylization zones, paper
// §3.3) a mesh of one level of abstraction keeps a fragment only where its zone covers it:
// across the blend between two zones a stable 4x4 screen-door pattern gives each LoA its share
// of the pixels, complementary, so depth and feature ids stay those of one real surface.
// The map style's features are compiled in only where the palette turns them on
// (render/geometry_pass.cpp: BERANN_TREES, BERANN_HACHURES, BERANN_FLATTEN, BERANN_FACETS):
// llvmpipe runs both sides of a branch, so a feature a uniform switched off still cost every
// fragment its work.
#include "attributes.glsl"
precision highp float;

in mediump float v_light;  // lit per vertex (geometry.vert)
flat in mediump vec3 v_color;
flat in mediump float v_fade;
in highp vec2 v_ground;  // camera-relative, undeformed
in mediump vec3 v_up_normal;
flat in mediump float v_zone_override;  // 0: the zones decide; 0.5: hidden; 1: always drawn
flat in highp uint v_class;
flat in highp uint v_feature_id;
#ifdef BERANN_FACETS
flat in mediump float v_facet;
#endif

uniform mediump vec3 u_fade_color;  // what a faded feature tends to (the palette's)
uniform highp vec2 u_camera_xy;     // ENU x, y of the camera
uniform mediump float u_flatten;    // lighting contrast the farthest zone loses (0: none)
uniform mediump vec3 u_tree_color;
uniform highp float u_tree_spacing;     // metres; 0: no tree signatures
uniform mediump vec3 u_hachure_color;
uniform highp float u_hachure_spacing;  // metres; 0: no hachures

#include "bend.glsl"  // the bend frame's forward axis (bend_axes.xy)
#include "zones.glsl"

// Ground distance ahead of the camera, undeformed: what the zones are measured in.
highp float ahead() {
  return dot(v_ground, bend_axes.xy);
}

// A tree signature: a disc on a jittered grid anchored in the world, so it stays put.
bool tree_at(highp vec2 world) {
  highp vec2 cell = floor(world / u_tree_spacing);
  highp vec2 jitter = fract(sin(vec2(dot(cell, vec2(127.1, 311.7)), dot(cell, vec2(269.5, 183.3)))) *
                            43758.5453);
  highp vec2 centre = (cell + 0.25 + 0.5 * jitter) * u_tree_spacing;
  return distance(world, centre) < 0.22 * u_tree_spacing;
}

// Slope hachures: strokes along the fall line, wider where the slope is steeper; the coverage
// of this pixel, antialiased over the pattern's screen rate and faded out where the strokes
// come closer than ~4-10 px (far and grazing slopes), so they never alias into moire.
mediump float hachure_cover(highp vec2 world, mediump vec3 up) {
  mediump float slope = clamp(1.0 - up.z, 0.0, 1.0);
  mediump vec2 down = length(up.xy) > 1e-4 ? normalize(up.xy) : vec2(0.0, 1.0);
  highp float u = dot(world, vec2(-down.y, down.x)) / u_hachure_spacing;
  highp float w = max(fwidth(u), 1e-4);  // strokes per pixel
  if (slope < 0.01) return 0.0;
  highp float d = fract(u);
  mediump float duty = clamp(slope * 3.0, 0.08, 0.6);
  mediump float stroke = clamp((duty - d) / w + 0.5, 0.0, 1.0) * clamp(d / w + 0.5, 0.0, 1.0);
  return stroke * (1.0 - smoothstep(0.1, 0.25, w));
}

#ifdef BERANN_ZONES

// Ordered-dither threshold of this pixel in (0, 1): a fixed 4x4 Bayer matrix.
mediump float screen_door() {
  ivec2 p = ivec2(gl_FragCoord.xy) & 3;
  int b = ((p.x ^ p.y) & 1) * 8 + (p.y & 1) * 4 + ((p.x ^ p.y) & 2) + ((p.y >> 1) & 1);
  return (float(b) + 0.5) / 16.0;
}

bool zone_keeps() {
  if (v_zone_override > 0.75) return true;
  if (v_zone_override > 0.25) return false;
  highp float z = zone_coordinate(ahead());
  int i = min(int(z), u_zone_count - 1);
  mediump float f = z - float(i);
  mediump float h = screen_door();
  if (u_zone_loa[i] == u_mesh_loa && h >= f) return true;
  return i + 1 < u_zone_count && u_zone_loa[i + 1] == u_mesh_loa && h < f;
}
#endif

layout(location = BERANN_OUT_COLOR) out mediump vec4 o_color;
layout(location = BERANN_OUT_FEATURE_ID) out highp uint o_feature_id;

void main() {
#ifdef BERANN_ZONES
  if (!zone_keeps()) discard;
#endif
  mediump float light = v_light;
#ifdef BERANN_FLATTEN
  if (u_zone_count > 1) {
    mediump float symbolic = zone_coordinate(ahead()) / float(u_zone_count - 1);
    light = mix(light, 0.86, u_flatten * symbolic);
  }
#endif
  mediump vec3 base = v_color;
#if defined(BERANN_TREES) || defined(BERANN_HACHURES)
  highp vec2 world = v_ground + u_camera_xy;
#endif
#ifdef BERANN_TREES
  if (v_class == 5u && tree_at(world)) base = u_tree_color;
#endif
#ifdef BERANN_HACHURES
  // Derivatives outside the branch (fwidth needs every pixel of the quad).
  mediump float hachure = hachure_cover(world, v_up_normal);
  if (v_class == 6u) base = mix(base, u_hachure_color, 0.5 * hachure);
#endif
  mediump vec3 lit = base * light;
#ifdef BERANN_FACETS
  mediump float facet = v_facet;
#else
  const mediump float facet = 0.0;
#endif
  o_color = vec4(mix(lit, u_fade_color, v_fade), (float(min(v_class, 15u)) * 16.0 + facet) / 255.0);
  o_feature_id = v_feature_id;
}
