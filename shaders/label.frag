#version 300 es
// Alpha-tested signed distance text (Green 2007): the atlas holds 0.5 at the glyph edge,
// more inside; the letters in the text colour with a halo around them, faded by v_alpha.
precision highp float;

in highp vec2 v_uv;
in mediump float v_alpha;

uniform mediump sampler2D u_atlas;
uniform mediump vec3 u_text_rgb;
uniform mediump vec3 u_halo_rgb;
uniform mediump float u_halo;  // the halo's reach beyond the edge, in atlas distance units

layout(location = 0) out mediump vec4 o_color;

void main() {
  mediump float d = texture(u_atlas, v_uv).r;
  mediump float w = max(0.7 * fwidth(d), 1e-3);
  mediump float fill = smoothstep(0.5 - w, 0.5 + w, d);
  mediump float halo = smoothstep(0.5 - u_halo - w, 0.5 - u_halo + w, d);
  mediump float a = max(fill, halo) * v_alpha;
  if (a < 0.02) discard;
  o_color = vec4(mix(u_halo_rgb, u_text_rgb, fill / max(halo, 1e-3)), a);
}
