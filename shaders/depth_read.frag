#version 300 es
// Picking: copies one texel of the G-buffer's depth into an integer target the CPU can read
// back (GLES 3.0 cannot read a depth buffer with glReadPixels). Drawn scissored to 1x1.
precision highp float;
precision highp int;

uniform highp sampler2D u_depth;
uniform highp ivec2 u_pixel;  // GL pixel (origin bottom-left)

layout(location = 0) out highp uint o_bits;

void main() {
  o_bits = floatBitsToUint(texelFetch(u_depth, u_pixel, 0).r);
}
