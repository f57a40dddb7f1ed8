#version 300 es
// LoA tiles that reach into a blend between zones, or hold features the zones override.
#define BERANN_ZONES 1
#include "geometry_main.glsl"
