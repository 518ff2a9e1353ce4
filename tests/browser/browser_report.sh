#!/usr/bin/env bash
# The ctest Browser.* tests: a report made by the real binary, opened in Debian's chromium
# (report_test.mjs: no console error, the scene's triangles, boundary and non-manifold edges
# are the report's, a screenshot that is not blank). Exit 77 (ctest: skipped) without chromium.
#   tests/browser/browser_report.sh CRUST_BINARY BUILD_DIR demo|tileset|stream
#   demo:    the README's demo job (configs/demo.toml), its outputs redirected into the build folder
#   tileset: CGAL's bunny written as a 3D Tiles tileset of several tiles (output.tiles,
#            output.tile_max_faces = 10000) by `crust reconstruct --html`: the 3d-tiles-renderer
#            must load every tile for the triangles to be the report's, and the seams must weld
#   stream:  the same tileset, streamed by the replay (decimate.stream_replay = on), served over
#            http and loaded tile by tile (tileset_test.mjs, as for a tileset of any size)
set -euo pipefail
crust=$1
build=$2
kind=$3
root=$(cd "$(dirname "$0")/../.." && pwd)
if [[ ! -x /usr/bin/chromium ]]; then
  echo "SKIPPED: chromium not found at /usr/bin/chromium (tools/setup --browser installs it)"
  exit 77
fi
out="$build/testdata/browser-$kind"
rm -rf "$out"
mkdir -p "$out"
input=$("$root/tools/data" data/meshes/bunny00.off)
case "$kind" in
  demo)
    "$crust" run "$root/configs/demo.toml" --force --set "output.path=$out/{stem}.drc" \
      --set "report=$out/{stem}.report.json" --set "html=$out/report.html" ;;
  tileset)
    "$crust" reconstruct "$input" "$out/bunny.drc" --set output.tiles=true --set output.tile_max_faces=10000 \
      --html "$out/report.html"
    tiles=$(ls "$out/bunny/tiles/"*.glb | wc -l)
    echo "tileset of $tiles tiles"
    [[ $tiles -ge 4 ]] || { echo "FAILED: expected several tiles, got $tiles"; exit 1; } ;;
  stream)
    "$crust" reconstruct "$input" "$out/bunny.drc" --set output.tiles=true --set output.tile_max_faces=5000 \
      --set decimate.target_points=10000 --set decimate.stream_replay=on
    exec env CRUST_VIEWER_DIR="$build/viewer" node "$root/tests/browser/tileset_test.mjs" "$out/bunny" ;;
  *) echo "usage: $0 CRUST_BINARY BUILD_DIR demo|tileset|stream" >&2; exit 2 ;;
esac
CRUST_NODE_MODULES="$build/viewer/node_modules" node "$root/tests/browser/report_test.mjs" \
  "$out/report.html" "$build/$kind-report-screenshot.png"
