// The stylization zones of a frame (paper §3.3), shared by the geometry vertex and fragment
// shaders: zone k draws LoA u_zone_loa[k] between edges k - 1 and k, blended over
// u_zone_blend[k] metres either side of each edge. u_zone_count 0: no zones (the plain
// program). CPU twin: StylizationZones (runtime/panorama/preset.cpp).
#define BERANN_MAX_ZONES 6
uniform highp int u_mesh_loa;                                  // this mesh's LoA index
uniform highp int u_zone_count;                                // zones; 0: none
uniform highp int u_zone_loa[BERANN_MAX_ZONES];                // the LoA of each zone
uniform highp float u_zone_edge[BERANN_MAX_ZONES - 1];   // metres ahead
uniform highp float u_zone_blend[BERANN_MAX_ZONES - 1];  // half width, metres

highp float zone_coordinate(highp float d) {
  highp float z = 0.0;
  for (int k = 0; k + 1 < u_zone_count; ++k) {
    highp float w = u_zone_blend[k];
    z += w > 1e-3 ? clamp((d - (u_zone_edge[k] - w)) / (2.0 * w), 0.0, 1.0)
                  : step(u_zone_edge[k], d);
  }
  return z;
}

// Whether a zone of LoA `loa`, or the blend into one, reaches distances [d0, d1] ahead.
bool zone_reaches(int loa, highp float d0, highp float d1) {
  int k0 = max(int(floor(zone_coordinate(d0))), 0);
  int k1 = min(int(ceil(zone_coordinate(d1))), u_zone_count - 1);
  for (int k = k0; k <= k1; ++k)
    if (u_zone_loa[k] == loa) return true;
  return false;
}
