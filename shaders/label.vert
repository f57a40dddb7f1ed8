#version 300 es
// Glyph quads of street labels and landmark names, placed on the CPU in pixels (top-left
// origin) with the depth of the street they name.
#include "attributes.glsl"

layout(location = BERANN_TEXT_ATTR_POSITION) in highp vec2 a_position_px;
layout(location = BERANN_TEXT_ATTR_UV) in highp vec2 a_uv;
layout(location = BERANN_TEXT_ATTR_DEPTH_ALPHA) in highp vec2 a_depth_alpha;

uniform highp vec2 u_viewport;

out highp vec2 v_uv;
out mediump float v_alpha;

void main() {
  highp vec2 ndc = vec2(2.0 * a_position_px.x / u_viewport.x - 1.0,
                        1.0 - 2.0 * a_position_px.y / u_viewport.y);
  gl_Position = vec4(ndc, 2.0 * a_depth_alpha.x - 1.0, 1.0);
  v_uv = a_uv;
  v_alpha = a_depth_alpha.y;
}
