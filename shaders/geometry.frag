#version 300 es
#include "attributes.glsl"
precision highp float;

in mediump vec3 v_normal;
in mediump vec3 v_color;
in mediump float v_fade;
flat in highp uint v_feature_id;

uniform mediump vec3 u_light_dir;  // unit, towards the light
uniform mediump vec3 u_fade_color;  // what a faded feature tends to (the palette's)

layout(location = BERANN_OUT_COLOR) out mediump vec4 o_color;
layout(location = BERANN_OUT_FEATURE_ID) out highp uint o_feature_id;

void main() {
  mediump vec3 n = normalize(v_normal);
  mediump float diffuse = max(dot(n, u_light_dir), 0.0);
  mediump float sky = 0.5 + 0.5 * n.z;  // hemisphere ambient
  mediump vec3 lit = v_color * (0.30 + 0.25 * sky + 0.55 * diffuse);
  o_color = vec4(mix(lit, u_fade_color, v_fade), 1.0);
  o_feature_id = v_feature_id;
}
