// The panorama deformation (DESIGN §3), the GPU copy of runtime/panorama/deformation.cpp.
// Positions are relative to the camera. A vertex with ground distance d ahead, lateral l and
// height h above the reference plane keeps d < s; for s <= d <= e it moves to the curve
// point at arc length d - s plus h along the curve normal; beyond e it continues along the
// end tangent. The curve comes from a LUT texture (mode 1) or circular-arc pieces (mode 2).
#define BERANN_BEND_ARCS 16

layout(std140) uniform BendBlock {
  highp vec4 bend_zone;    // x: s, y: e, z: curve length (e - s), w: mode (0 off, 1 LUT, 2 arcs)
  highp vec4 bend_axes;    // xy: forward, zw: right (horizontal unit vectors)
  highp vec4 bend_ground;  // x: reference plane z relative to the camera, y: LUT texels
  highp vec4 bend_end;     // xy: curve end point, zw: curve end normal
  highp vec4 bend_arcs[BERANN_BEND_ARCS];  // (f, u, angle, curvature) at each piece start
};
uniform highp sampler2D u_bend_lut;  // RGBA32F, 1 row: (c_f, c_u, n_f, n_u)

void bend_curve(highp float a, out highp vec2 c, out highp vec2 n) {
  highp float len = bend_zone.z;
  if (bend_zone.w > 1.5) {
    highp float piece = len / float(BERANN_BEND_ARCS);
    int k = clamp(int(a / piece), 0, BERANN_BEND_ARCS - 1);
    highp vec4 arc = bend_arcs[k];
    highp float delta = a - piece * float(k);
    highp float half_turn = 0.5 * arc.w * delta;
    highp float sinc = abs(half_turn) < 1e-3 ? 1.0 - half_turn * half_turn / 6.0
                                             : sin(half_turn) / half_turn;
    highp float mid = arc.z + half_turn;
    c = arc.xy + delta * sinc * vec2(cos(mid), sin(mid));
    highp float theta = arc.z + arc.w * delta;
    n = vec2(-sin(theta), cos(theta));
  } else {
    highp float texels = bend_ground.y;
    highp float x = clamp(a / len, 0.0, 1.0) * (texels - 1.0);
    int i = min(int(x), int(texels) - 2);
    highp vec4 v = mix(texelFetch(u_bend_lut, ivec2(i, 0), 0),
                       texelFetch(u_bend_lut, ivec2(i + 1, 0), 0), x - float(i));
    c = v.xy;
    n = normalize(v.zw);
  }
}

// Bends a camera-relative position; rotates `normal` with the curve.
highp vec3 bend_position(highp vec3 rel, inout highp vec3 normal) {
  if (bend_zone.w < 0.5) return rel;
  highp vec2 fwd = bend_axes.xy;
  highp vec2 right = bend_axes.zw;
  highp float d = dot(rel.xy, fwd);
  highp float s = bend_zone.x;
  if (d < s) return rel;
  highp float l = dot(rel.xy, right);
  highp float h = rel.z - bend_ground.x;
  highp float a = d - s;
  highp vec2 c;
  highp vec2 n;
  if (a <= bend_zone.z) {
    bend_curve(a, c, n);
  } else {
    n = bend_end.zw;
    c = bend_end.xy + (a - bend_zone.z) * vec2(n.y, -n.x);
  }
  highp vec2 t = vec2(n.y, -n.x);
  highp float nf = dot(normal.xy, fwd);
  highp float nl = dot(normal.xy, right);
  highp float new_f = nf * t.x + normal.z * n.x;
  highp float new_u = nf * t.y + normal.z * n.y;
  normal = vec3(nl * right + new_f * fwd, new_u);
  highp vec2 fu = vec2(s, 0.0) + c + h * n;
  return vec3(l * right + fu.x * fwd, bend_ground.x + fu.y);
}
