#version 300 es
// Lambert from a fixed sun over the ambient, in the landmark's colour; opaque.
precision mediump float;

in mediump vec3 v_normal;

uniform mediump vec3 u_rgb;
uniform mediump vec3 u_sun;

layout(location = 0) out mediump vec4 o_color;

void main() {
  mediump float l = max(dot(normalize(v_normal), u_sun), 0.0);
  o_color = vec4(u_rgb * (0.45 + 0.55 * l), 1.0);
}
