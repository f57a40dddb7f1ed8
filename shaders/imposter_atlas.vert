#version 300 es
// A landmark drawn once into its imposter atlas cell: orthographic along its best-view
// direction (u_basis rows: right, up, towards the viewer), fitted into the cell's viewport;
// the face normals come from the caller (one per triangle, repeated on its vertices).
layout(location = 0) in highp vec3 a_position;
layout(location = 1) in mediump vec3 a_normal;

uniform highp mat3 u_basis;    // rows: right, up, towards the viewer
uniform highp vec4 u_fit;      // x, y offset and x, y scale into NDC
uniform highp vec2 u_depth;    // depth offset and scale into NDC z

out mediump vec3 v_normal;

void main() {
  highp vec3 p = u_basis * a_position;
  gl_Position = vec4((p.xy + u_fit.xy) * u_fit.zw, (p.z + u_depth.x) * u_depth.y, 1.0);
  v_normal = a_normal;
}
