#version 300 es
// Landmark imposters: the atlas picture (straight RGBA) over the frame, outlined, faded by
// v_alpha. A probe (u_probe = 1) writes nothing and discards nothing: only its depth test
// counts, in an occlusion query.
precision highp float;

in highp vec2 v_uv;
in mediump float v_alpha;

uniform mediump sampler2D u_atlas;
uniform int u_probe;

layout(location = 0) out mediump vec4 o_color;

void main() {
  if (u_probe == 1) {
    o_color = vec4(0.0);
    return;
  }
  mediump vec4 c = texture(u_atlas, v_uv);
  // A dark outline where the picture's alpha falls off, so it reads over any background.
  mediump float edge = clamp(2.0 * fwidth(c.a) / max(c.a, 0.05), 0.0, 1.0);
  mediump float a = max(c.a, 0.85 * edge) * v_alpha;
  if (a < 0.02) discard;
  o_color = vec4(mix(c.rgb, vec3(0.22, 0.18, 0.16), edge), a);
}
