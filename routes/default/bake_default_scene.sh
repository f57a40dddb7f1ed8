#!/usr/bin/env bash
# The recipe of the shipped default scene: the deterministic synthetic city (OSM + route GPX +
# SRTM-format DEM) written by `berann-bake synth`, baked through the same importers as real
# data into a scene pack. Nothing generated is committed: everything goes under out/.
# Usage: routes/default/bake_default_scene.sh [BERANN_BAKE_BINARY] [OUT_DIR]
#   defaults: build-release/tools/berann-bake, out/default
# Prints the pack folder on the last line (what `berann-nav --scene` takes).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bake="${1:-$root/build-release/tools/berann-bake}"
out="${2:-$root/out/default}"

seed=1
buildings=3000
corridor_m=2000   # the whole synthetic city lies within 2 km of its route

"$bake" synth --out "$out/sources" --seed "$seed" --buildings "$buildings"
cd "$root"  # the shipped presets (routes/presets) decide the tessellation budget
"$bake" --osm "$out/sources/city.osm" --dem "$out/sources/N43E006.hgt" \
  --route "$out/sources/route.gpx" --corridor-m "$corridor_m" --out "$out/pack"
echo "$out/pack"
