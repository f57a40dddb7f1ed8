#!/usr/bin/env bash
# The installed tree is what docs/embedding.md says: `cmake --install` into a temporary prefix,
# only the public headers under include/berann, then the page's CMakeLists.txt and main.cpp
# (extracted from the page, so the page is the example's one source) configured and built
# against find_package(Berann), and the same object linked through pkg-config. Both binaries
# render a frame of the procedural city to a PNG of the page's size.
# Usage: install_embed.sh BUILD_DIR SOURCE_DIR OUT_DIR
set -euo pipefail
build=$1 src=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
prefix=$out/prefix app=$out/app
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$out/install.log" || fail "cmake --install (see $out/install.log)"
# Headers: exactly runtime/include/berann, nothing private.
diff <(cd "$src/runtime/include" && find berann -type f | sort) \
     <(cd "$prefix/include" && find berann -type f | sort) ||
  fail "installed headers differ from runtime/include/berann"
for f in lib/libberann_core.a lib/libberann_view.a bin/berann-nav lib/cmake/Berann/BerannConfig.cmake \
         lib/pkgconfig/berann.pc share/berann/presets/view_angle_table.json \
         share/berann/styles/relevance.json; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done

# berann-nav --video's FFmpeg module lies where the installed berann-nav looks for it.
if [ -e "$build/tools/berann-nav-video.so" ]; then
  [ -e "$prefix/lib/berann/berann-nav-video.so" ] || fail "not installed: lib/berann/berann-nav-video.so"
  (cd "$src" && "$prefix/bin/berann-nav" --size 160x90 --frames 2 --png-every 0 --no-metrics \
     --out "$out/nav" --video "$out/nav/v.mp4" >"$out/nav.log" 2>&1) ||
    { cat "$out/nav.log"; fail "the installed berann-nav --video"; }
  grep -q "video $out/nav/v.mp4: 2 frames" "$out/nav.log" || { cat "$out/nav.log"; fail "installed --video wrote no video"; }
fi

# The page's two files, each the fenced block after its "`name`:" line.
mkdir -p "$app"
extract() {
  awk -v name="\`$1\`:" '$0 == name { want = 1; next }
       want && /^```/ { if (inside) exit; inside = 1; next }
       inside { print }' "$src/docs/embedding.md" >"$app/$1"
  [ -s "$app/$1" ] || fail "docs/embedding.md has no $1 block"
}
extract CMakeLists.txt
extract main.cpp

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$app" -B "$app/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" \
  >"$out/configure.log" 2>&1 || { cat "$out/configure.log"; fail "configuring the example"; }
cmake --build "$app/build" >"$out/build.log" 2>&1 || { cat "$out/build.log"; fail "building the example"; }

png_size() { od -An -j16 -N8 -tu1 "$1" | awk '{ print $1*16777216+$2*65536+$3*256+$4 "x" $5*16777216+$6*65536+$7*256+$8 }'; }
check_run() {  # binary label
  line=$("$1" "$out/$2.png") || fail "$2: the example exited $?"
  echo "$2: $line"
  [[ "$line" =~ ([0-9]+)\ meshes,\ ([0-9]+)\ triangles ]] || fail "$2: unexpected output: $line"
  [ "${BASH_REMATCH[2]}" -gt 1000 ] || fail "$2: only ${BASH_REMATCH[2]} triangles drawn"
  [ "$(png_size "$out/$2.png")" = 640x360 ] || fail "$2: frame is $(png_size "$out/$2.png"), not 640x360"
}
check_run "$app/build/embed_berann" cmake_package

# pkg-config: its flags find the headers, its libs link the same object.
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
cflags=$(pkg-config --cflags berann) libs=$(pkg-config --libs berann) || fail "pkg-config berann"
[[ "$cflags" == *"-I$prefix/lib/pkgconfig/../../include"* ]] || fail "pkg-config --cflags: $cflags"
obj=$(find "$app/build" -name 'main.cpp.o' | head -1)
# shellcheck disable=SC2086
c++ "$obj" $libs -lEGL -o "$app/embed_berann_pc" || fail "linking with pkg-config --libs: $libs"
check_run "$app/embed_berann_pc" pkg_config
echo "install and embed: ok"
