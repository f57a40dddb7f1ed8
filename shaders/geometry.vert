#version 300 es
// Every scene geometry: camera-relative position, bent, lit by its rotated normal; writes
// the feature id for picking and the metrics.
#include "attributes.glsl"
#include "bend.glsl"

layout(location = BERANN_ATTR_POSITION) in highp vec3 a_position;
layout(location = BERANN_ATTR_NORMAL) in highp vec3 a_normal;
layout(location = BERANN_ATTR_FEATURE_ID) in highp uint a_feature_id;
layout(location = BERANN_ATTR_FEATURE_CLASS) in highp uint a_feature_class;

uniform highp mat4 u_view_projection;  // camera-relative
uniform highp vec3 u_mesh_offset;      // mesh origin minus camera, computed in double
uniform mediump vec4 u_class_colors[BERANN_CLASS_COLORS];

out mediump vec3 v_normal;
out mediump vec3 v_color;
flat out highp uint v_feature_id;

void main() {
  highp vec3 normal = a_normal;
  highp vec3 bent = bend_position(a_position + u_mesh_offset, normal);
  gl_Position = u_view_projection * vec4(bent, 1.0);
  v_normal = normal;
  v_color = u_class_colors[min(a_feature_class, uint(BERANN_CLASS_COLORS - 1))].rgb;
  v_feature_id = a_feature_id;
}
