#version 300 es
// One pass over the G-buffer: the sky where nothing was drawn, and image-space edge
// enhancement (Nienhaus & Döllner): outlines at feature-id discontinuities, creases where
// the facet of one feature's normal changes (roof to wall), and shore lines where water
// meets land (the class in the colour's alpha, geometry_main.glsl). Creases and shore lines
// are compiled in only where the palette draws them (BERANN_CREASES, BERANN_SHORES;
// render/composite_pass.cpp).
precision highp float;
precision highp usampler2D;

in mediump vec2 v_uv;
uniform sampler2D u_color;
uniform usampler2D u_feature_id;
uniform mediump vec3 u_sky_top;
uniform mediump vec3 u_sky_horizon;
uniform mediump float u_edge_strength;
uniform mediump float u_crease_strength;
uniform mediump vec3 u_shore_color;
uniform int u_shore_px;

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
  vec4 c = texelFetch(u_color, p, 0);
  int code = int(c.a * 255.0 + 0.5);
#ifdef BERANN_CREASES
  if (edge == 0.0) {
    int facet_right = int(texelFetch(u_color, min(p + ivec2(1, 0), size), 0).a * 255.0 + 0.5);
    int facet_up = int(texelFetch(u_color, min(p + ivec2(0, 1), size), 0).a * 255.0 + 0.5);
    if ((facet_right & 15) != (code & 15) || (facet_up & 15) != (code & 15))
      edge = u_crease_strength;
  }
#endif
#ifdef BERANN_SHORES
  if ((code >> 4) == 4) {  // water: a shore where land is within u_shore_px
    bool shore = false;
    for (int k = 0; k < 4; ++k) {
      ivec2 q = clamp(p + u_shore_px * ivec2(k == 0 ? 1 : k == 1 ? -1 : 0, k == 2 ? 1 : k == 3 ? -1 : 0),
                      ivec2(0), size);
      int other = int(texelFetch(u_color, q, 0).a * 255.0 + 0.5) >> 4;
      uint other_id = texelFetch(u_feature_id, q, 0).r;
      shore = shore || (other != 4 && other_id != 0u && other < 9);
    }
    if (shore) {
      o_color = vec4(u_shore_color, 1.0);
      return;
    }
  }
#endif
  o_color = vec4(c.rgb * (1.0 - edge), 1.0);
}
