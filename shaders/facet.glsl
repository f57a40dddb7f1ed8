// The facet code of a unit normal, for the composite's creases (geometry.vert, per vertex): 0
// facing up, 1..8 the compass octant of a steep face (octant k + 1 centred on k * 45 degrees
// from west, counter-clockwise), found by comparisons instead of atan.
mediump float facet_code(mediump vec3 n) {
  if (n.z > 0.7) return 0.0;
  const mediump float tan_22_5 = 0.41421356;
  mediump vec2 a = abs(n.xy);
  // The nearest multiple of 45 degrees from east, in -4..4.
  mediump float octant = a.y <= tan_22_5 * a.x   ? (n.x >= 0.0 ? 0.0 : 4.0)
                         : a.x <= tan_22_5 * a.y ? (n.y >= 0.0 ? 2.0 : -2.0)
                                                 : (n.x >= 0.0 ? 1.0 : 3.0) * sign(n.y);
  return 1.0 + mod(octant + 4.0, 8.0);
}
