#version 300 es
// One pass over the G-buffer: the sky where nothing was drawn, and image-space edge
// enhancement at feature-id discontinuities (outlines of buildings and streets).
precision highp float;
precision highp usampler2D;

in mediump vec2 v_uv;
uniform sampler2D u_color;
uniform usampler2D u_feature_id;
uniform mediump vec3 u_sky_top;
uniform mediump vec3 u_sky_horizon;
uniform mediump float u_edge_strength;

layout(location = 0) out mediump vec4 o_color;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  uint id = texelFetch(u_feature_id, p, 0).r;
  if (id == 0u) {
    o_color = vec4(mix(u_sky_horizon, u_sky_top, clamp(v_uv.y, 0.0, 1.0)), 1.0);
    return;
  }
  ivec2 size = textureSize(u_feature_id, 0) - 1;
  uint right = texelFetch(u_feature_id, min(p + ivec2(1, 0), size), 0).r;
  uint up = texelFetch(u_feature_id, min(p + ivec2(0, 1), size), 0).r;
  float edge = (right != id || up != id) ? u_edge_strength : 0.0;
  vec3 c = texelFetch(u_color, p, 0).rgb;
  o_color = vec4(c * (1.0 - edge), 1.0);
}
