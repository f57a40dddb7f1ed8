#version 300 es
// Every scene geometry: camera-relative position, bent, lit by its rotated normal (per
// vertex: a flat face's vertices share it, so the face is lit as evenly as per fragment, and a
// software rasterizer interpolates one value instead of normalising a normal per pixel);
// writes the feature id for picking and the metrics.
#include "attributes.glsl"
#include "bend.glsl"
#include "zones.glsl"
#include "landmark_scale.glsl"

layout(location = BERANN_ATTR_POSITION) in highp vec3 a_position;
layout(location = BERANN_ATTR_NORMAL) in highp vec3 a_normal;
layout(location = BERANN_ATTR_FEATURE_ID) in highp uint a_feature_id;
layout(location = BERANN_ATTR_FEATURE_CLASS) in highp uint a_feature_class;

uniform highp mat4 u_view_projection;  // camera-relative
uniform highp vec3 u_mesh_offset;      // mesh origin minus camera, computed in double
uniform mediump vec4 u_class_colors[BERANN_CLASS_COLORS];
// The map style's kind colours (index from the feature style's alpha; 0: the class colour).
uniform mediump vec4 u_style_colors[BERANN_STYLE_COLORS];
uniform bool u_zone_cull;  // the zoned program: drop features outside their LoA's zones
// Per feature id (relevance styles, row-major BERANN_FEATURE_STYLE_WIDTH wide): RGBA8
// (height scale, fade, zone override, -) and RGBA32F (the feature's base z, footprint centre
// x, y and radius, ENU). Ids at or above
// u_feature_count (the view's overlays, or no styles uploaded) are drawn as they are.
uniform mediump sampler2D u_feature_style;
uniform highp sampler2D u_feature_base;
uniform highp uint u_feature_count;
uniform highp float u_camera_z;   // ENU z of the camera (positions are camera-relative)
uniform highp vec2 u_camera_xy;  // ENU x, y of the camera
uniform mediump vec3 u_light_dir;  // unit, towards the light

out mediump float v_light;
// Constant over a feature, so over each of its triangles: flat, neither interpolated nor set up.
flat out mediump vec3 v_color;
flat out mediump float v_fade;
out highp vec2 v_ground;         // camera-relative ENU x, y, undeformed (map patterns)
out mediump vec3 v_up_normal;    // the undeformed normal (slope)
flat out mediump float v_zone_override;
flat out highp uint v_class;
flat out highp uint v_feature_id;
#ifdef BERANN_FACETS
// Of the triangle's last vertex: one per flat face. Terrain (smooth normals, whose facet would
// change at triangle edges, not along the slope) has none: its creases would be zig-zags, and
// the hachures draw its slopes.
flat out mediump float v_facet;
#include "facet.glsl"
#endif

void main() {
  highp vec3 normal = a_normal;
  highp vec3 p = a_position + u_mesh_offset;
  v_fade = 0.0;
  v_zone_override = 0.0;
  int style_index = 0;
#ifdef BERANN_STYLES  // relevance styles uploaded (render/geometry_pass.cpp)
  if (a_feature_id < u_feature_count) {
    ivec2 texel = ivec2(int(a_feature_id % uint(BERANN_FEATURE_STYLE_WIDTH)),
                        int(a_feature_id / uint(BERANN_FEATURE_STYLE_WIDTH)));
    mediump vec4 style = texelFetch(u_feature_style, texel, 0);
    highp vec4 footprint = texelFetch(u_feature_base, texel, 0);
    highp float base = footprint.r - u_camera_z;
    p.z = base + (p.z - base) * style.r;  // lowered towards its base
    v_fade = style.g;
    v_zone_override = style.b;
    style_index = int(style.a * 255.0 + 0.5);
    // The zones drop a feature whose footprint lies wholly outside its LoA's zones, and one
    // they hide, before it is rasterised: every vertex of it to one point outside the clip
    // volume, so its triangles vanish in primitive assembly.
    if (u_zone_cull && v_zone_override < 0.75) {
      highp float d = dot(footprint.yz - u_camera_xy, bend_axes.xy);
      highp float r = footprint.w + 1.0;
      if (v_zone_override > 0.25 || !zone_reaches(u_mesh_loa, d - r, d + r)) {
        gl_Position = vec4(0.0, 0.0, 2.0, 1.0);
        v_light = 0.0;
#ifdef BERANN_FACETS
        v_facet = 0.0;
#endif
        v_color = vec3(0.0);
        v_ground = vec2(0.0);
        v_up_normal = vec3(0.0, 0.0, 1.0);
        v_class = 0u;
        v_feature_id = 0u;
        return;
      }
    }
  }
#endif
  v_ground = p.xy;  // also where the zones are measured: the unscaled ground
  v_up_normal = a_normal;
  v_class = a_feature_class;
#ifdef BERANN_LANDMARKS  // some landmark has been scaled
  p = landmark_scaled(p, a_feature_id);
#endif
  highp vec3 bent = bend_position(p, normal);
  gl_Position = u_view_projection * vec4(bent, 1.0);
  mediump vec3 n = normalize(normal);
  mediump float diffuse = max(dot(n, u_light_dir), 0.0);
  mediump float sky = 0.5 + 0.5 * n.z;  // hemisphere ambient
  v_light = 0.30 + 0.25 * sky + 0.55 * diffuse;
#ifdef BERANN_FACETS
  v_facet = a_feature_class == 6u ? 0.0 : facet_code(n);  // 6: terrain (geometry_pass.cpp)
#endif
  v_color = style_index > 0 ? u_style_colors[min(style_index, BERANN_STYLE_COLORS - 1)].rgb
                            : u_class_colors[min(a_feature_class, uint(BERANN_CLASS_COLORS - 1))].rgb;
  v_feature_id = a_feature_id;
}
