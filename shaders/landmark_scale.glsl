// Adaptive landmark scaling (Glander et al. 2007; the CPU side is
// runtime/view/landmark_scaling.cpp): a landmark is scaled about its base pivot before the
// bend, its height by s and its footprint by sqrt(s) (it stays slender and does not bury its
// neighbours), so it keeps its screen height where the bent sheet would shrink it and its axis
// stays the sheet's normal at the pivot (upright in the bent frame). Per feature id an RGBA32F
// texel (s, pivot relative to the camera); s = 0 (every other feature): as is.
uniform highp sampler2D u_landmark_scale;

// `p` camera-relative, before the bend.
highp vec3 landmark_scaled(highp vec3 p, highp uint feature_id) {
  highp uint width = uint(BERANN_FEATURE_STYLE_WIDTH);
  ivec2 texel = ivec2(int(feature_id % width), int(feature_id / width));
  if (texel.y >= textureSize(u_landmark_scale, 0).y) return p;
  highp vec4 s = texelFetch(u_landmark_scale, texel, 0);
  if (s.x <= 0.0) return p;
  highp float wide = sqrt(s.x);
  return s.yzw + (p - s.yzw) * vec3(wide, wide, s.x);
}
