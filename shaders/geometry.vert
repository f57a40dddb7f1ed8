#version 300 es
// Every scene geometry: camera-relative position, bent, lit by its rotated normal; writes
// the feature id for picking and the metrics.
#include "attributes.glsl"
#include "bend.glsl"
#include "landmark_scale.glsl"

layout(location = BERANN_ATTR_POSITION) in highp vec3 a_position;
layout(location = BERANN_ATTR_NORMAL) in highp vec3 a_normal;
layout(location = BERANN_ATTR_FEATURE_ID) in highp uint a_feature_id;
layout(location = BERANN_ATTR_FEATURE_CLASS) in highp uint a_feature_class;

uniform highp mat4 u_view_projection;  // camera-relative
uniform highp vec3 u_mesh_offset;      // mesh origin minus camera, computed in double
uniform mediump vec4 u_class_colors[BERANN_CLASS_COLORS];
// Per feature id (relevance styles, row-major BERANN_FEATURE_STYLE_WIDTH wide): RGBA8
// (height scale, fade, -, -) and R32F (the feature's base z, ENU). Ids at or above
// u_feature_count (the view's overlays, or no styles uploaded) are drawn as they are.
uniform mediump sampler2D u_feature_style;
uniform highp sampler2D u_feature_base;
uniform highp uint u_feature_count;
uniform highp float u_camera_z;  // ENU z of the camera (positions are camera-relative)

out mediump vec3 v_normal;
out mediump vec3 v_color;
out mediump float v_fade;
flat out highp uint v_feature_id;

void main() {
  highp vec3 normal = a_normal;
  highp vec3 p = a_position + u_mesh_offset;
  v_fade = 0.0;
  if (a_feature_id < u_feature_count) {
    ivec2 texel = ivec2(int(a_feature_id % uint(BERANN_FEATURE_STYLE_WIDTH)),
                        int(a_feature_id / uint(BERANN_FEATURE_STYLE_WIDTH)));
    mediump vec4 style = texelFetch(u_feature_style, texel, 0);
    highp float base = texelFetch(u_feature_base, texel, 0).r - u_camera_z;
    p.z = base + (p.z - base) * style.r;  // lowered towards its base
    v_fade = style.g;
  }
  p = landmark_scaled(p, a_feature_id);
  highp vec3 bent = bend_position(p, normal);
  gl_Position = u_view_projection * vec4(bent, 1.0);
  v_normal = normal;
  v_color = u_class_colors[min(a_feature_class, uint(BERANN_CLASS_COLORS - 1))].rgb;
  v_feature_id = a_feature_id;
}
