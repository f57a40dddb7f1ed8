#version 300 es
// Meshes drawn whole: the base layer, overlays, and LoA tiles that lie inside one zone.
#include "geometry_main.glsl"
