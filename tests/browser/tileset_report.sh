#!/usr/bin/env bash
# ctest Browser.TilesetReport: CGAL's bunny written as a 3D Tiles tileset of several tiles
# (output.tiles, output.tile_max_faces = 10000) with `crust reconstruct --html`, the page
# opened in Debian's chromium (report_test.mjs): the 3d-tiles-renderer loads every tile (the
# scene's triangles are the report's), seams weld (boundary and non-manifold edges are the
# report's), no console error. Exit 77 (ctest: skipped) without chromium.
#   tests/browser/tileset_report.sh CRUST_BINARY BUILD_DIR
set -euo pipefail
crust=$1
build=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
if [[ ! -x /usr/bin/chromium ]]; then
  echo "SKIPPED: chromium not found at /usr/bin/chromium (tools/setup --browser installs it)"
  exit 77
fi
out="$build/testdata/browser-tiles"
rm -rf "$out"
mkdir -p "$out"
input=$("$root/tools/data" data/meshes/bunny00.off)
"$crust" reconstruct "$input" "$out/bunny.drc" --set output.tiles=true --set output.tile_max_faces=10000 \
  --html "$out/report.html"
tiles=$(ls "$out/bunny/tiles/"*.glb | wc -l)
echo "tileset of $tiles tiles"
[[ $tiles -ge 4 ]] || { echo "FAILED: expected several tiles, got $tiles"; exit 1; }
CRUST_NODE_MODULES="$build/viewer/node_modules" node "$root/tests/browser/report_test.mjs" \
  "$out/report.html" "$build/tileset-screenshot.png"
